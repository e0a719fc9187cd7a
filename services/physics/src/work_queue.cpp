#include "imp/physics/work_queue.hpp"

#include <algorithm>

namespace imp::physics {

bool WorkQueue::push(WorkItem item, bool ready, Clock::time_point now,
                     std::vector<WorkItem>* evicted) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (limits_.max_per_learner == 0 || limits_.max_per_source == 0 || limits_.max_learners == 0 ||
      limits_.max_items == 0) {
    return false;
  }
  auto s = sources_.find(item.source);
  const std::size_t held = s == sources_.end() ? 0 : s->second.held;
  if (s == sources_.end()) {
    if (sources_.size() >= limits_.max_sources) return false;
  } else {
    const Source& src = s->second;
    if (src.held >= limits_.max_per_source) return false;
    const auto l = src.held_by.find(item.learner_id);
    if (l == src.held_by.end() ? src.held_by.size() >= limits_.max_learners
                               : l->second >= limits_.max_per_learner) {
      return false;
    }
  }
  if (queued_ + parked_.size() >= limits_.max_items) {
    // Full: room only by evicting from a source that holds more than this one would.
    const std::string largest = largest_source(item.source);
    if (largest.empty() || sources_.at(largest).held <= held + 1) return false;
    if (!evict_newest(largest, evicted)) return false;
  }
  Source& src = sources_[item.source];
  ++src.held;
  ++src.held_by[item.learner_id];
  if (!ready) {
    parked_.push_back({now, std::move(item)});
    return true;
  }
  enqueue(std::move(item));
  return true;
}

bool WorkQueue::admits(const std::string& source, const std::string& learner_id,
                       std::size_t n) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (limits_.max_per_learner == 0 || limits_.max_per_source == 0 || limits_.max_learners == 0 ||
      limits_.max_items == 0) {
    return false;
  }
  std::size_t held = 0;
  auto s = sources_.find(source);
  if (s == sources_.end()) {
    if (sources_.size() >= limits_.max_sources) return false;
    if (n > limits_.max_per_learner) return false;
  } else {
    const Source& src = s->second;
    held = src.held;
    const auto l = src.held_by.find(learner_id);
    if (l == src.held_by.end() ? src.held_by.size() >= limits_.max_learners
                               : l->second + n > limits_.max_per_learner) {
      return false;
    }
  }
  if (held + n > limits_.max_per_source) return false;
  if (queued_ + parked_.size() + n <= limits_.max_items) return true;
  const std::string largest = largest_source(source);
  return !largest.empty() && sources_.at(largest).held > held + n;
}

std::string WorkQueue::largest_source(const std::string& except) const {
  std::string best;
  std::size_t most = 0;
  for (const auto& [id, src] : sources_) {
    if (id != except && src.held > most) {
      most = src.held;
      best = id;
    }
  }
  return best;
}

bool WorkQueue::evict_newest(const std::string& source, std::vector<WorkItem>* evicted) {
  auto s = sources_.find(source);
  if (s == sources_.end()) return false;
  Source& src = s->second;
  // The longest of its learners' queues gives up its newest item.
  auto longest = src.queues.end();
  for (auto q = src.queues.begin(); q != src.queues.end(); ++q) {
    if (longest == src.queues.end() || q->second.size() > longest->second.size()) longest = q;
  }
  WorkItem out;
  if (longest != src.queues.end()) {
    out = std::move(longest->second.back());
    longest->second.pop_back();
    --queued_;
    if (longest->second.empty()) src.queues.erase(longest);
  } else {
    auto p = std::find_if(parked_.rbegin(), parked_.rend(),
                          [&](const Parked& x) { return x.item.source == source; });
    if (p == parked_.rend()) return false;
    out = std::move(p->item);
    parked_.erase(std::next(p).base());
  }
  const std::string learner = out.learner_id;
  if (evicted) evicted->push_back(std::move(out));
  release(source, learner);  // may free `src`
  return true;
}

void WorkQueue::enqueue(WorkItem item) {
  Source& src = sources_[item.source];
  src.queues[item.learner_id].push_back(std::move(item));
  ++queued_;
  cv_.notify_all();  // a slot may be waiting for a light source's item (pop)
}

void WorkQueue::release(const std::string& source, const std::string& learner, std::size_t n) {
  auto s = sources_.find(source);
  if (s == sources_.end() || n == 0) return;
  Source& src = s->second;
  auto l = src.held_by.find(learner);
  if (l != src.held_by.end()) {
    l->second -= std::min(n, l->second);
    if (l->second == 0) src.held_by.erase(l);
  }
  src.held -= std::min(n, src.held);
  if (src.held == 0) sources_.erase(s);  // freed: a source that left costs nothing
}

std::vector<WorkItem> WorkQueue::recheck(const std::function<bool(const WorkItem&)>& ready,
                                         Clock::time_point now) {
  std::vector<WorkItem> expired;
  std::lock_guard<std::mutex> lock(mutex_);
  std::deque<Parked> still;
  for (Parked& p : parked_) {
    if (ready(p.item)) {
      enqueue(std::move(p.item));
    } else if (now - p.since >= limits_.not_ready_grace) {
      release(p.item.source, p.item.learner_id);
      expired.push_back(std::move(p.item));
    } else {
      still.push_back(std::move(p));
    }
  }
  parked_.swap(still);
  return expired;
}

namespace {

std::size_t queued_items(const std::map<std::string, std::deque<WorkItem>>& queues) {
  std::size_t n = 0;
  for (const auto& [learner, items] : queues) n += items.size();
  return n;
}

}  // namespace

std::map<std::string, WorkQueue::Source>::iterator WorkQueue::pick(bool backlog_turn) {
  // Round-robin turns start after the source the last round-robin turn served (a cursor of
  // their own: sharing one with the fewest-first turns let two sources that alternate take
  // every round-robin turn); fewest-first turns break ties in round-robin order after the
  // source served last. A source may hold parked items only; queued_ > 0 guarantees one with
  // a queued item.
  // A round-robin turn passes over over-asking sources (all but one of their turns in
  // over_asking_turn_every) to the next source that is not; if there is none, the first one.
  auto best = sources_.end();
  std::size_t fewest = 0;
  const bool over_asking_turn = over_askings_turn();
  auto c = sources_.upper_bound(backlog_turn ? last_source_ : round_robin_source_);
  for (std::size_t looked = 0; looked < sources_.size(); ++looked, ++c) {
    if (c == sources_.end()) c = sources_.begin();
    if (c->second.queues.empty()) continue;
    const std::size_t queued = queued_items(c->second.queues);
    if (!backlog_turn) {
      if (best == sources_.end()) best = c;  // the first in turn, in case all over-ask
      if (over_asking_turn || queued <= limits_.over_asking) return c;
      continue;
    }
    if (best == sources_.end() || queued < fewest) {
      best = c;
      fewest = queued;
    }
  }
  return best;
}

bool WorkQueue::light_source_awaited(Clock::time_point now) {
  bool awaited = false;
  for (auto l = light_served_.begin(); l != light_served_.end();) {
    if (now - l->second > limits_.light_window) {
      l = light_served_.erase(l);  // gone quiet (or left): no longer waited for
      continue;
    }
    const auto s = sources_.find(l->first);
    if (s == sources_.end() || s->second.queues.empty()) awaited = true;
    ++l;
  }
  return awaited;
}

bool WorkQueue::light_source_back() const {
  for (const auto& [source, when] : light_served_) {
    const auto s = sources_.find(source);
    if (s != sources_.end() && !s->second.queues.empty()) return true;
  }
  return false;
}

namespace {
inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield");
#endif
}
}  // namespace

void WorkQueue::poll_for_item() {
  if (limits_.idle_spin.count() <= 0 || queued_.load(std::memory_order_relaxed) > 0) return;
  bool expected = false;
  if (!polling_.compare_exchange_strong(expected, true, std::memory_order_acquire)) return;
  const bool pays = idle_spin_success_ >= limits_.idle_spin_useful ||
                    limits_.idle_spin_probe_every <= 1 || ++idle_pops_ % limits_.idle_spin_probe_every == 0;
  bool found = false;
  if (pays) {
    const auto until = Clock::now() + limits_.idle_spin;
    while (!(found = queued_.load(std::memory_order_relaxed) > 0) && Clock::now() < until) cpu_relax();
    idle_spin_success_ = 0.9 * idle_spin_success_ + (found ? 0.1 : 0.0);
    polls_.fetch_add(1, std::memory_order_relaxed);
    if (found) polls_found_.fetch_add(1, std::memory_order_relaxed);
  }
  polling_.store(false, std::memory_order_release);
}

IdleSpinCounts WorkQueue::idle_spin_counts() const {
  return IdleSpinCounts{polls_.load(std::memory_order_relaxed), polls_found_.load(std::memory_order_relaxed)};
}

bool WorkQueue::pop(WorkItem& out, std::chrono::milliseconds wait) {
  // The lock is taken after the poll: the receive thread must be able to push meanwhile.
  if (wait.count() > 0) poll_for_item();
  std::unique_lock<std::mutex> lock(mutex_);
  if (!cv_.wait_for(lock, wait, [&] { return queued_ > 0; })) return false;
  const bool backlog_turn = ++turns_ % kRoundRobinEvery != 0;
  auto s = pick(backlog_turn);
  std::size_t queued = queued_items(s->second.queues);
  // A round-robin turn that fell to an over-asking source only because no one else has an
  // item queued waits for a light source like a fewest-first turn does.
  const bool over_asking = queued > limits_.over_asking;
  const bool may_hold = backlog_turn || (over_asking && !over_askings_turn());
  const auto hold = over_asking ? std::max(limits_.light_hold, limits_.over_asking_hold)
                                : limits_.light_hold;
  // Waits that keep seeing nobody come back (light sources far away) are made only as probes.
  const bool holds_pay = light_hold_success_ >= limits_.light_hold_useful ||
                         limits_.light_hold_probe_every <= 1 ||
                         turns_ % limits_.light_hold_probe_every == 0;
  if (may_hold && holds_pay && limits_.light_hold.count() > 0 && queued >= limits_.heavy_backlog &&
      light_source_awaited(Clock::now())) {
    // At most once per pop, and only in front of a backlog: a light source's next item is
    // probably a round trip away.
    const bool back = cv_.wait_for(lock, hold, [&] { return light_source_back(); });
    light_hold_success_ = 0.9 * light_hold_success_ + (back ? 0.1 : 0.0);
    if (queued_ == 0) return false;  // another slot took what there was meanwhile
    s = pick(backlog_turn);  // the light source's item if it came; `s` may have been freed
    queued = queued_items(s->second.queues);
  }
  // Beside a light source active within light_window, an over-asking source runs only on its
  // own turns, not in the slots the light source leaves idle: a sequential learner holds
  // fewer items than the worker has slots, and a flood episode in the idle slot takes the core
  // the learner's next episode needs wherever the worker shares its cores (measured here, 2
  // slots on 2 cores: 1.96x the learner's time alone with the idle slots given to the flood).
  if (queued > limits_.over_asking && !over_askings_turn() && light_source_awaited(Clock::now())) {
    return false;
  }
  const bool light = queued < limits_.heavy_backlog;
  Source& src = s->second;
  auto q = src.queues.upper_bound(src.last);
  if (q == src.queues.end()) q = src.queues.begin();
  out = std::move(q->second.front());
  q->second.pop_front();
  --queued_;
  src.last = q->first;
  last_source_ = s->first;
  if (!backlog_turn) round_robin_source_ = s->first;
  if (light && (light_served_.count(s->first) || light_served_.size() < kMaxLight)) {
    light_served_[s->first] = Clock::now();
  } else if (!light) {
    light_served_.erase(s->first);
  }
  if (q->second.empty()) src.queues.erase(q);  // a learner's queue is freed when it empties
  release(out.source, out.learner_id);
  return true;
}

std::size_t WorkQueue::drop_learner(const std::string& source, const std::string& learner_id,
                                    std::uint64_t below_incarnation) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto s = sources_.find(source);
  if (s == sources_.end()) return 0;
  std::size_t dropped = 0;
  auto q = s->second.queues.find(learner_id);
  if (q != s->second.queues.end()) {
    auto& d = q->second;
    const auto before = d.size();
    d.erase(std::remove_if(d.begin(), d.end(),
                           [&](const WorkItem& i) { return i.incarnation < below_incarnation; }),
            d.end());
    dropped += before - d.size();
    queued_ -= before - d.size();
    if (d.empty()) s->second.queues.erase(q);
  }
  const auto before = parked_.size();
  parked_.erase(std::remove_if(parked_.begin(), parked_.end(),
                               [&](const Parked& p) {
                                 return p.item.source == source &&
                                        p.item.learner_id == learner_id &&
                                        p.item.incarnation < below_incarnation;
                               }),
                parked_.end());
  dropped += before - parked_.size();
  release(source, learner_id, dropped);
  return dropped;
}

std::vector<std::string> WorkQueue::drop_absent(
    const std::function<bool(const std::string&)>& present) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::string> gone;
  for (const auto& [id, src] : sources_) {
    if (!present(id)) gone.push_back(id);
  }
  for (const std::string& id : gone) {
    auto s = sources_.find(id);
    for (const auto& [learner, d] : s->second.queues) queued_ -= d.size();
    sources_.erase(s);
  }
  if (!gone.empty()) {
    parked_.erase(std::remove_if(parked_.begin(), parked_.end(),
                                 [&](const Parked& p) {
                                   return std::find(gone.begin(), gone.end(), p.item.source) !=
                                          gone.end();
                                 }),
                  parked_.end());
  }
  return gone;
}

std::size_t WorkQueue::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return queued_ + parked_.size();
}

std::size_t WorkQueue::learners() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::size_t n = 0;
  for (const auto& [id, src] : sources_) n += src.held_by.size();
  return n;
}

std::size_t WorkQueue::sources() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return sources_.size();
}

}  // namespace imp::physics
