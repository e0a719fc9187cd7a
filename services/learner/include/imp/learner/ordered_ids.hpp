#pragma once
// A set of candidate ids, kept sorted in a deque. Ids arrive almost in increasing order (the
// optimizer numbers its asks) and mostly leave in the order they came (results come back
// oldest first), so an insert is a push at the back and an erase one at the front, both
// O(1) and without an allocation per id; a lookup is a binary search. std::set allocated and
// rebalanced a node per id: its inserts and erases were a fifth of the dispatcher's CPU per
// candidate (CMA-ES against the stub worker).

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <deque>

namespace imp::learn {

class OrderedIds {
 public:
  using const_iterator = std::deque<std::uint64_t>::const_iterator;
  using const_reverse_iterator = std::deque<std::uint64_t>::const_reverse_iterator;

  /// False when `id` was already there.
  bool insert(std::uint64_t id) {
    if (ids_.empty() || id > ids_.back()) {
      ids_.push_back(id);
      return true;
    }
    const auto at = std::lower_bound(ids_.begin(), ids_.end(), id);
    if (at != ids_.end() && *at == id) return false;
    ids_.insert(at, id);
    return true;
  }
  /// False when `id` was not there.
  bool erase(std::uint64_t id) {
    if (ids_.empty()) return false;
    if (ids_.front() == id) {
      ids_.pop_front();
      return true;
    }
    const auto at = std::lower_bound(ids_.begin(), ids_.end(), id);
    if (at == ids_.end() || *at != id) return false;
    ids_.erase(at);
    return true;
  }
  std::size_t count(std::uint64_t id) const {
    return std::binary_search(ids_.begin(), ids_.end(), id) ? 1 : 0;
  }
  std::size_t size() const { return ids_.size(); }
  bool empty() const { return ids_.empty(); }
  /// The smallest id (the set must not be empty).
  std::uint64_t front() const { return ids_.front(); }
  void pop_front() { ids_.pop_front(); }

  const_iterator begin() const { return ids_.begin(); }
  const_iterator end() const { return ids_.end(); }
  const_reverse_iterator rbegin() const { return ids_.rbegin(); }
  const_reverse_iterator rend() const { return ids_.rend(); }

 private:
  std::deque<std::uint64_t> ids_;  ///< sorted, no duplicates
};

}  // namespace imp::learn
