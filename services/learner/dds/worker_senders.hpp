#pragma once
// Which participant may speak for which worker id (issue 10: one worker must not answer as
// another, a learner certificate must not pass for a worker). The learner binds a worker id
// to the participant (GUID prefix) whose ServiceStatus announced it, and accepts a result
// naming that worker only from that participant.
//   Under DDS-Security the id must be the CN of the participant's certificate: Fast DDS's
//   PKI-DH binds the GUID prefix and the identity token to the certificate the participant
//   proved it holds, so neither can be claimed. Re-binding to a new participant (a restarted
//   worker) is then allowed: its certificate says who it is.
//   Without security nothing is authenticated: the first participant to announce an id keeps
//   it while it is discovered and heard (the caller's `bound_present`; a rogue that announces
//   first wins; docs/security.md).
// No DDS here: the caller says who sent what (Node::participant_identity, participant_present).

#include <cstdint>
#include <map>
#include <string>

namespace imp::learn {

class WorkerSenders {
 public:
  explicit WorkerSenders(bool secured) : secured_(secured) {}

  enum class Status { accepted, wrong_identity, id_taken };

  /// A status for `id` from participant `prefix`, whose certificate's CN is `cn` ("" unsecured
  /// or unknown); `bound_present`: whether the participant `id` is bound to now is still
  /// discovered.
  template <class Present>
  Status on_status(const std::string& id, const std::string& prefix, const std::string& cn,
                   Present bound_present) {
    if (secured_ && cn != id) {
      ++refused_statuses_;
      return Status::wrong_identity;
    }
    auto it = bound_.find(id);
    if (it != bound_.end() && it->second != prefix && !secured_ && bound_present(it->second)) {
      ++refused_statuses_;
      return Status::id_taken;
    }
    bound_[id] = prefix;
    return Status::accepted;
  }

  /// Whether a result naming `worker` may come from participant `prefix`; counts refusals.
  bool result_from(const std::string& worker, const std::string& prefix) {
    auto it = bound_.find(worker);
    if (it != bound_.end() && it->second == prefix) return true;
    ++refused_results_;
    return false;
  }

  bool secured() const { return secured_; }
  std::uint64_t refused_statuses() const { return refused_statuses_; }
  std::uint64_t refused_results() const { return refused_results_; }

 private:
  bool secured_;
  std::map<std::string, std::string> bound_;  ///< worker id -> participant GUID prefix
  std::uint64_t refused_statuses_ = 0;
  std::uint64_t refused_results_ = 0;
};

}  // namespace imp::learn
