#pragma once
// Which candidate goes to which episode worker, and when it is sent again: the learner's
// distributed evaluator without DDS (dds/dds_evaluator.cpp only moves messages), so that
// every rule here has a unit test.
//
// - Handshake: a worker is used only once it is confirmed (WorkerAnnouncement::confirmed:
//   its reader and our request writer have matched each other; a request written before that
//   would be lost).
// - Pipelining: a worker holds up to slots + ahead candidates, `ahead` following the
//   measured round trip and episode time (the bandwidth-delay product, times
//   `pipeline_margin`, divided by the share of places that moot answers held), at least
//   `min_ahead`; with a population optimizer (set_generation), deep enough that a whole
//   generation leaves at once, shared among the workers (a share deeper than
//   max_generation_ahead in requests of half that, each answered whole, the next one sent
//   when a half comes back). Candidates for one worker leave in one batch. With short
//   episodes a worker that still has queued work is refilled only once `refill_batch`
//   candidates fit (fewer, larger requests and result samples).
// - Nothing is lost: a candidate whose worker is lost (no status for lost_after) or passes
//   its deadline is sent again to another worker, never to one that holds a copy while
//   another can take it. The deadline is deadline_s plus the episodes queued before it at
//   its worker (its whole batch when answered whole; other learners' as the worker's status
//   counts them) times the measured episode time: long episodes in a deep queue are a queue,
//   not a loss (88 ms episodes, a population of 96 on 2 workers: half the candidates were
//   sent twice, and the run went no faster than on one process). Past its deadline it stays
//   where it is (its deadline starts again) while that worker's status says it holds work
//   and either it finished episodes since the deadline started, fewer since the candidate
//   was sent than twice those queued before it plus its slots (it works through its queue;
//   before the first episode time is measured a share of a generation may take many
//   deadlines; after, max_deadline_keeps at most), or no other worker is usable (at most
//   max_deadline_keeps times): the request was delivered (reliable, after the handshake),
//   and a second copy behind the first only doubled the worker's queue under a stall. A
//   worker that says it holds nothing has lost it, and after the keeps a copy goes anyway (a
//   slot of the worker may be stuck while another is free): it is sent again, to that worker
//   if need be. A worker announcing "stopping" hands its candidates back at once (a
//   hand-over, not a loss); a worker that lets requests pass their deadline without ever
//   answering or finishing an episode is demoted (not used for a while); a "not ready" answer
//   (the worker lacks the scene, policy or trajectory yet) is retried without counting as an
//   attempt until not_ready_limit; a late duplicate, a result for an id this learner does
//   not have, and a result from a worker the candidate was never sent to are dropped and
//   counted.
// - Speculation depth: past a chain's success every later candidate of it is moot, asked and
//   answered for nothing; the chain's candidates in flight are capped by the chain lengths
//   measured so far (DispatcherOptions::speculation_depth_factor), per stream (each of an
//   optimizer's independent runs has a chain of its own at a time). With instant episodes
//   (a stub worker, then 33 places) 7.4 moot answers per committed episode became 2.7, and the
//   committed rate 18.5k/s became 21.5-21.9k/s.
// - Deterministic where it matters: the committed run does not depend on which worker
//   answers (workers of one build give bit-identical values); ties go to the first id.

#include "imp/learner/ordered_ids.hpp"
#include "imp/learner/speculation.hpp"

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace imp::learn {

struct DispatcherOptions {
  double lost_after_s = 2.0;        ///< a worker without status for this long is lost
  double deadline_s = 3.0;          ///< unanswered this long: sent again elsewhere
  /// Deadlines a candidate may wait through on the only usable worker, which still holds
  /// work, before a copy is sent to it anyway.
  std::uint32_t max_deadline_keeps = 2;
  double hardware_extra_s = 0.0;    ///< added to hardware workers' deadline (2 x episode)
  std::uint32_t min_ahead = 1;      ///< candidates queued at a worker beyond its slots
  /// Candidates queued at a worker cover this many times the round trip's worth of episodes
  /// (slots x rtt / episode): exactly one round trip's worth left the worker idle whenever a
  /// result waited in a batch or a packet was late (one learner with 32 independent DHC runs
  /// over 20 ms + 2 %: 0.66 of the clean rate at 1, 0.88 at 2).
  double pipeline_margin = 2.0;
  /// At most this many queued beyond its slots (2 x the 22 episodes of a 40 ms round trip
  /// with 1.8 ms episodes, with room).
  std::uint32_t max_ahead = 64;
  /// The deepest queue for a population's share (it is evaluated whole anyway). A share
  /// deeper than this leaves in requests of half the queue, each answered whole.
  std::uint32_t max_generation_ahead = 255;
  /// Candidates per request at most (the contract's bound, idl/imp.idl: a worker refuses the
  /// rest): a worker's batch larger than this leaves in several requests.
  std::uint32_t max_batch = 256;
  std::uint32_t max_slots = 64;     ///< announced slots above this are capped
  double not_ready_limit_s = 60.0;  ///< "not ready" answers retried this long, then failed
  double not_ready_backoff_s = 0.1; ///< a worker that answered "not ready" rests this long
  std::uint32_t demote_after = 2;   ///< deadlines missed in a row by a worker that never answered
  double demotion_s = 30.0;
  /// Before the first request, wait this long at most for discovery to settle and every known
  /// recorder (logger) to confirm the handshake, so that recordings hold a run from its first
  /// request: a recorder this learner has not discovered yet cannot be waited for by name.
  double recorder_wait_s = 3.0;
  /// Discovery has settled once nothing new (participant, writer, service) was seen this long.
  double discovery_quiet_s = 0.5;
  /// Speculation depth: a chain's candidates outstanding at once (DHC's asks that assume
  /// failure) at most this many times the measured length of the chains that ended (the
  /// candidates that ran before a success ended them), but never fewer than the workers'
  /// slots plus min_ahead (at least one) queued each. 0: no limit (as deep as the pipelines).
  double speculation_depth_factor = 2.0;
  /// Refill in batches: a worker that still has work queued beyond its slots gets a new
  /// request only once this many candidates fit (its queue is deepened by refill_batch - 1
  /// for that, so it never holds less than slots + ahead). Every request and every result
  /// sample wakes a thread at each end; refilling one candidate at a time sent a request and
  /// got a result per episode. 1: refill at every free place. Only for simulation workers
  /// whose measured episodes are shorter than refill_below_episode_s.
  std::uint32_t refill_batch = 4;
  /// With independent runs (Speculation::stream) the batch is each worker's share of the
  /// runs, from refill_batch up to this.
  std::uint32_t max_refill_batch = 32;
  double refill_below_episode_s = 0.01;
};

/// One service's status, as far as dispatching is concerned.
struct WorkerAnnouncement {
  std::string id;
  std::string kind;   ///< "physics" | "hardware" | "logger" | ...
  std::string state;  ///< "stopping" hands work back at once
  std::uint32_t slots = 0;
  /// Its status lists this learner's request writer, and that writer has matched a reader of
  /// its participant (matching is one-sided; dds_evaluator.cpp checks both).
  bool confirmed = false;
  /// Episodes it holds now, queued or running, for every learner (ServiceStatus.in_flight).
  std::uint32_t in_flight = 0;
  /// Episodes it finished since it started, for every learner (ServiceStatus.completed): a
  /// count that rises while it works through its queue.
  std::uint64_t completed = 0;
};

struct Send {
  std::uint64_t candidate = 0;
  std::uint32_t attempt = 0;
  const std::vector<double>* weights = nullptr;  ///< valid until the next call
  const Speculation* speculation = nullptr;      ///< likewise; never null in a Batch
};

struct Batch {
  std::string worker;
  std::vector<Send> sends;
  /// The worker holds its whole share of a population's generation: the learner will send it
  /// nothing more until these are answered, so it may answer them in one sample
  /// (EpisodeRequest.answer_whole). A share deeper than the worker's queue may be leaves in
  /// halves of the queue, each answered whole (the next half is sent while the other runs).
  bool whole_share = false;
};

enum class ResultAction {
  deliver,  ///< the candidate's result: commit it
  retry,    ///< "not ready": it was queued again
  give_up,  ///< "not ready" past the limit: deliver as a failed evaluation
  drop      ///< duplicate, unknown id, or not from a worker it was sent to
};

struct DispatcherCounters {
  std::size_t resent_lost = 0;      ///< worker lost
  std::size_t resent_deadline = 0;  ///< deadline passed
  /// Deadline passed on the only usable worker, which still held work: kept there.
  std::size_t deadline_kept = 0;
  std::size_t handed_over = 0;      ///< worker stopped gracefully
  std::size_t not_ready = 0;
  std::size_t dropped_duplicate = 0;
  std::size_t dropped_unknown = 0;
  std::size_t dropped_unaddressed = 0;
  std::size_t demotions = 0;
  std::size_t distrusted_results = 0;  ///< results from a worker no longer trusted
};

class Dispatcher {
 public:
  using Clock = std::chrono::steady_clock;
  Dispatcher(DispatcherOptions options, Clock::time_point start);

  /// Returns log lines for what changed (worker joined, lost, stopped).
  std::vector<std::string> on_status(const WorkerAnnouncement& a, Clock::time_point now);
  /// Something new was discovered on the bus (a participant, a writer): the first request
  /// waits for a quiet spell of `discovery_quiet_s` after the last one.
  void on_discovery(Clock::time_point now);
  void submit(std::uint64_t candidate, std::vector<double> weights);
  /// A speculative ask: it travels with its chain, so that the worker may skip it once an
  /// earlier candidate of the chain did better (answered "moot": speculation.hpp).
  void submit(std::uint64_t candidate, std::vector<double> weights, const Speculation& speculation);
  /// The same, never to the workers in `avoid` (a check of another worker's result).
  void submit(std::uint64_t candidate, std::vector<double> weights, std::set<std::string> avoid);
  /// Stops using a worker for the rest of the run (its results were outvoted); what it
  /// holds is sent again elsewhere. Its later statuses and results are ignored.
  void distrust(const std::string& worker);
  /// Whether a simulation worker outside `avoid` is known (usable now or not). Checks
  /// (submitted with an `avoid` set) go to simulation workers only: a hardware episode runs
  /// in real time and is never bit-identical to another.
  bool has_worker_outside(const std::set<std::string>& avoid) const;
  bool is_hardware(const std::string& worker) const;
  /// Whether `worker` is known now (announced, and not lost or stopping since).
  bool has_worker(const std::string& worker) const { return workers_.count(worker) > 0; }
  /// Candidates that have waited `after_s` with no usable worker outside their `avoid`
  /// (e.g. a check's only other worker left): removed and returned, for the caller to settle.
  std::vector<std::uint64_t> take_unplaceable(Clock::time_point now, double after_s);
  /// Lost workers and passed deadlines; returns log lines (warnings).
  std::vector<std::string> check(Clock::time_point now);
  /// Lines of the checks since the last call about what is normal operation, not a warning:
  /// candidates past their deadline kept at a worker that works through its queue.
  std::vector<std::string> take_notes() { return std::exchange(notes_, {}); }
  /// What to send now, one batch per worker.
  std::vector<Batch> dispatch(Clock::time_point now);
  /// `worker_s`: the time the candidate spent at the worker (queued + running), so that the
  /// rest is the network's round trip. On deliver and give_up, `weights` (if given) receives
  /// the candidate's weights.
  ResultAction on_result(const std::string& worker, std::uint64_t candidate, bool not_ready,
                         double run_time_s, Clock::time_point now,
                         std::vector<double>* weights = nullptr, double queue_s = 0.0);

  std::size_t free_slots() const;
  /// The optimizer asks `candidates` at a time and needs every value before it asks again (a
  /// population; 1 for a sequential method). Each usable worker then holds its share of a
  /// generation (up to max_generation_ahead beyond its slots): the generation leaves in one
  /// request per worker (max_batch each) and comes back in one result per request, instead of
  /// a round trip per candidate or two.
  void set_generation(std::size_t candidates) { generation_ = candidates; }
  std::size_t live_workers() const;
  std::size_t in_flight() const { return pending_.size(); }
  const DispatcherCounters& counters() const { return counters_; }
  /// The per-worker pipeline depth in use now (slots + ahead), for reports.
  std::uint32_t capacity(const std::string& worker) const;
  /// The speculation a pending candidate was submitted with (nullptr: not pending).
  const Speculation* speculation_of(std::uint64_t candidate) const;
  /// Workers other than `except` holding a candidate of speculation chain `chain` with an id
  /// above `after`: those to tell that `after` did better (their copies are moot).
  std::set<std::string> chain_holders(std::uint64_t chain, std::uint64_t after,
                                      const std::string& except) const;
  /// Delivered ids kept one by one to recognise late duplicates (bounded; for tests).
  std::size_t remembered_deliveries() const { return delivered_.size(); }
  /// Workers a candidate was sent to (for tests and logs).
  const std::set<std::string>* sent_to(std::uint64_t candidate) const;

 private:
  struct Worker {
    std::uint32_t slots = 0;
    bool hardware = false;
    bool confirmed = false;
    bool answered = false;
    std::uint32_t missed = 0;  ///< deadlines passed in a row while never having answered
    std::uint32_t in_flight = 0;  ///< as its last status said
    std::uint64_t completed = 0;  ///< episodes finished, as its last status said
    /// A best check waited for it and was given back: it never became usable. Checks do not
    /// wait for it again until it is (a worker that announces itself but never confirms the
    /// handshake otherwise held every new best for the whole wait).
    bool waited_in_vain = false;
    Clock::time_point last_seen, resting_until, demoted_until;
    OrderedIds outstanding;
  };
  struct Pending {
    std::vector<double> weights;
    std::string worker;  ///< empty: waiting to be sent
    std::uint32_t attempt = 0;
    Clock::time_point sent;
    Clock::time_point deadline_from;  ///< sent, or when its deadline passed and it was kept
    std::uint32_t kept = 0;           ///< deadlines it waited through since it was sent
    /// Episodes its worker held once it was sent, itself included: this learner's (its whole
    /// batch when answered whole), or all learners' as the worker's last status said plus
    /// those sent since, whichever is more: the episodes it may wait behind.
    std::uint32_t queued_at_send = 0;
    /// The worker's `completed` when the deadline started: a higher count since means it
    /// works through its queue.
    std::uint64_t completed_mark = 0;
    std::uint64_t completed_at_send = 0;  ///< the worker's `completed` when it was sent
    /// Sent again past its deadline: not to a worker in sent_to while another can take it.
    bool elsewhere = false;
    Clock::time_point first_not_ready;
    bool not_ready_seen = false;
    std::set<std::string> sent_to;
    std::set<std::string> avoid;  ///< never send it there
    Speculation speculation{};
    Clock::time_point unplaceable_since{};  ///< no worker outside `avoid` since then
  };
  bool usable(const Worker& w, Clock::time_point now) const;
  /// Whether a usable worker other than those in `except` could take `p` (checks: no hardware).
  bool usable_outside(const Pending& p, const std::set<std::string>& except, Clock::time_point now) const;
  /// How many candidates `w` may hold; `request`: when a population's share is deeper than
  /// that (max_generation_ahead), the size of each of the requests it leaves in (half the
  /// places), else 0.
  struct Depth {
    std::uint32_t places = 0;
    std::uint32_t request = 0;
  };
  Depth depth(const Worker& w, std::uint32_t share) const;
  std::uint32_t capacity(const Worker& w, std::uint32_t share) const;
  /// Candidates per request to a worker of that depth (max_batch, or a capped share's half).
  std::size_t request_size(const Depth& d) const;
  /// Whether `w` (of depth `d`) may get a candidate now (DispatcherOptions::refill_batch);
  /// `filling`: a request to it opened in this dispatch still has room.
  bool has_room(const Worker& w, const Depth& d, bool filling) const;
  /// Candidates a refill of `w` waits for (1 unless its episodes are short; more with many
  /// independent runs).
  std::uint32_t refill_batch(const Worker& w) const;
  /// A usable worker's share of a generation (0 without one): computed once per dispatch.
  std::uint32_t generation_share() const;
  void requeue(std::uint64_t id, Pending& p, bool front);
  /// Erases a pending candidate, keeping unsent_ and its chain's count true.
  std::map<std::uint64_t, Pending>::iterator forget(std::map<std::uint64_t, Pending>::iterator p);
  /// The most candidates of a stream's current chain that may be outstanding, or none (no
  /// limit).
  std::size_t speculation_limit(Clock::time_point now) const;

  // Speculation depth: per stream (an independent run of the optimizer; one for a plain
  // method), the chain asked last and how many of its candidates ran (answered, not moot);
  // and the mean length of the chains that ended (EWMA over all streams; 0 until one ended).
  struct ChainState {
    std::uint64_t chain = 0;
    std::size_t ran = 0;
    std::size_t pending = 0;  ///< candidates of `chain` in pending_
  };
  std::map<std::uint32_t, ChainState> chains_;
  double chain_length_ = 0.0;

  DispatcherOptions options_;
  Clock::time_point start_;
  bool started_ = false;  ///< the first request has gone out
  Clock::time_point last_discovery_;  ///< the last time something new was discovered
  std::set<std::string> services_seen_;
  std::map<std::string, Worker> workers_;
  std::map<std::string, bool> recorders_;  ///< logger id -> confirmed
  std::set<std::string> distrusted_;
  std::map<std::uint64_t, Pending> pending_;
  std::deque<std::uint64_t> unassigned_;
  std::size_t unsent_ = 0;  ///< pending_ entries with no worker (each is in unassigned_)
  // Delivered ids, to tell a late duplicate from an id never sent (only counters differ):
  // the latest kDeliveredKept of them; below those, an id at most the highest one forgotten
  // counts as a duplicate too. Unbounded, the set grew by a node per episode for the whole
  // run (~50 MB per million episodes).
  static constexpr std::size_t kDeliveredKept = 1u << 16;
  OrderedIds delivered_;
  std::uint64_t forgotten_delivered_ = 0;  ///< highest id dropped from delivered_ (0: none)
  double rtt_s_ = 0.0;      ///< EWMA of (result time - send time - queue time - run time)
  double episode_s_ = 0.0;  ///< EWMA of the workers' run time per episode
  /// EWMA of the share of answers that were moot (skipped, no episode): those places at a
  /// worker hold no work, so the pipeline is deepened by 1 / (1 - share), at most 4x.
  double moot_share_ = 0.0;
  std::size_t generation_ = 1;
  std::vector<std::string> notes_;  ///< see take_notes()
  DispatcherCounters counters_;
};

}  // namespace imp::learn
