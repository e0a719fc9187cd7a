#include "imp/learner/dispatcher.hpp"

#include <algorithm>
#include <cmath>

namespace imp::learn {
namespace {

using Clock = Dispatcher::Clock;

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

double seconds_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

bool is_episode_worker(const std::string& kind) { return kind == "physics" || kind == "hardware"; }

}  // namespace

Dispatcher::Dispatcher(DispatcherOptions options, Clock::time_point start)
    : options_(options), start_(start), last_discovery_(start) {}

void Dispatcher::on_discovery(Clock::time_point now) { last_discovery_ = std::max(last_discovery_, now); }

std::vector<std::string> Dispatcher::on_status(const WorkerAnnouncement& a, Clock::time_point now) {
  std::vector<std::string> log;
  // Bounded: only before the first request does anyone ask whether a service is new.
  if (!started_ && services_seen_.size() < 4096 && services_seen_.insert(a.id).second) on_discovery(now);
  if (a.kind == "logger") {
    recorders_[a.id] = a.confirmed;
    return log;
  }
  if (!is_episode_worker(a.kind) || distrusted_.count(a.id)) return log;
  auto it = workers_.find(a.id);
  if (a.state == "stopping") {
    if (it == workers_.end()) return log;
    std::size_t n = 0;
    const OrderedIds held = it->second.outstanding;  // requeue() edits it
    for (auto id = held.rbegin(); id != held.rend(); ++id) {  // front-pushed: keep the order
      auto p = pending_.find(*id);
      if (p == pending_.end() || p->second.worker != a.id) continue;
      requeue(*id, p->second, true);
      ++counters_.handed_over;
      ++n;
    }
    workers_.erase(it);
    log.push_back("worker " + a.id + " stopping: " + std::to_string(n) +
                  " candidate(s) handed over to other workers");
    return log;
  }
  if (a.slots == 0) return log;
  if (it == workers_.end()) {
    it = workers_.emplace(a.id, Worker{}).first;
    log.push_back("worker " + a.id + " (" + std::to_string(a.slots) + " slots)");
  }
  Worker& w = it->second;
  w.slots = std::min(a.slots, options_.max_slots);
  w.hardware = a.kind == "hardware";
  if (a.confirmed && !w.confirmed) log.push_back("worker " + a.id + " confirmed the handshake");
  w.confirmed = a.confirmed;
  w.in_flight = a.in_flight;
  w.completed = a.completed;
  w.last_seen = now;
  if (usable(w, now)) w.waited_in_vain = false;  // checks may wait for it again
  return log;
}

void Dispatcher::submit(std::uint64_t candidate, std::vector<double> weights) {
  submit(candidate, std::move(weights), std::set<std::string>{});
}

void Dispatcher::submit(std::uint64_t candidate, std::vector<double> weights,
                        const Speculation& speculation) {
  submit(candidate, std::move(weights), std::set<std::string>{});
  pending_[candidate].speculation = speculation;
  if (speculation.chain == 0) return;
  ChainState& c = chains_[speculation.stream];
  if (speculation.chain != c.chain) {
    if (c.chain != 0) {  // the stream's chain asked before ended (a success, or the run moved on)
      const double ran = static_cast<double>(std::max<std::size_t>(c.ran, 1));
      chain_length_ = chain_length_ == 0.0 ? ran : 0.8 * chain_length_ + 0.2 * ran;
    }
    c.chain = speculation.chain;
    c.ran = 0;
    c.pending = 0;  // the older chain's candidates still out no longer count against it
  }
  ++c.pending;
}

void Dispatcher::submit(std::uint64_t candidate, std::vector<double> weights,
                        std::set<std::string> avoid) {
  if (auto old = pending_.find(candidate); old != pending_.end()) forget(old);
  Pending p;
  p.weights = std::move(weights);
  p.avoid = std::move(avoid);
  pending_.emplace(candidate, std::move(p));
  unassigned_.push_back(candidate);
  ++unsent_;
}

std::map<std::uint64_t, Dispatcher::Pending>::iterator Dispatcher::forget(
    std::map<std::uint64_t, Pending>::iterator p) {
  const Pending& gone = p->second;
  if (gone.worker.empty()) --unsent_;
  if (gone.speculation.chain != 0) {
    auto c = chains_.find(gone.speculation.stream);
    if (c != chains_.end() && c->second.chain == gone.speculation.chain && c->second.pending > 0) {
      --c->second.pending;
    }
  }
  return pending_.erase(p);
}

const Speculation* Dispatcher::speculation_of(std::uint64_t candidate) const {
  const auto p = pending_.find(candidate);
  return p == pending_.end() ? nullptr : &p->second.speculation;
}

std::set<std::string> Dispatcher::chain_holders(std::uint64_t chain, std::uint64_t after,
                                                const std::string& except) const {
  std::set<std::string> out;
  if (chain == 0) return out;
  for (auto p = pending_.upper_bound(after); p != pending_.end(); ++p) {
    const Pending& c = p->second;
    if (c.speculation.chain == chain && !c.worker.empty() && c.worker != except) out.insert(c.worker);
  }
  return out;
}

void Dispatcher::distrust(const std::string& worker) {
  distrusted_.insert(worker);
  auto it = workers_.find(worker);
  if (it == workers_.end()) return;
  const OrderedIds held = it->second.outstanding;
  for (auto id = held.rbegin(); id != held.rend(); ++id) {
    auto p = pending_.find(*id);
    if (p != pending_.end() && p->second.worker == worker) requeue(*id, p->second, true);
  }
  workers_.erase(worker);
}

bool Dispatcher::has_worker_outside(const std::set<std::string>& avoid) const {
  // Known is enough (not yet confirmed, resting, demoted): a check waits for it, and is
  // given back by take_unplaceable() if it never becomes usable; a worker that let a check
  // wait in vain is not waited for again until it has been usable.
  for (const auto& [id, w] : workers_) {
    if (!w.hardware && !avoid.count(id) && !w.waited_in_vain) return true;
  }
  return false;
}

bool Dispatcher::is_hardware(const std::string& worker) const {
  auto it = workers_.find(worker);
  return it != workers_.end() && it->second.hardware;
}

void Dispatcher::requeue(std::uint64_t id, Pending& p, bool front) {
  auto w = workers_.find(p.worker);
  if (w != workers_.end()) w->second.outstanding.erase(id);
  if (!p.worker.empty()) ++unsent_;
  p.worker.clear();
  if (front) {
    unassigned_.push_front(id);
  } else {
    unassigned_.push_back(id);
  }
}

std::vector<std::uint64_t> Dispatcher::take_unplaceable(Clock::time_point now, double after_s) {
  std::vector<std::uint64_t> out;
  for (auto it = pending_.begin(); it != pending_.end();) {
    Pending& p = it->second;
    // Only a candidate that must avoid some worker (a best's check) and sits unsent can be
    // unplaceable: the others are passed without looking at the workers.
    auto placeable = [&] {
      for (const auto& [id, w] : workers_) {
        if (usable(w, now) && !w.hardware && !p.avoid.count(id)) return true;
      }
      return false;
    };
    if (p.avoid.empty() || !p.worker.empty() || placeable()) {
      p.unplaceable_since = {};
      ++it;
      continue;
    }
    if (p.unplaceable_since == Clock::time_point{}) p.unplaceable_since = now;
    if (now - p.unplaceable_since < seconds(after_s)) {
      ++it;
      continue;
    }
    for (auto& [id, w] : workers_) {
      if (!w.hardware && !p.avoid.count(id) && !usable(w, now)) w.waited_in_vain = true;
    }
    out.push_back(it->first);
    it = forget(it);  // its id left in unassigned_ is skipped by dispatch()
  }
  return out;
}

std::vector<std::string> Dispatcher::check(Clock::time_point now) {
  std::vector<std::string> log;
  for (auto it = workers_.begin(); it != workers_.end();) {
    if (now - it->second.last_seen > seconds(options_.lost_after_s)) {
      const std::string lost = it->first;
      std::size_t n = 0;
      const OrderedIds& held = it->second.outstanding;
      for (auto id = held.rbegin(); id != held.rend(); ++id) {  // front-pushed: keep the order
        auto p = pending_.find(*id);
        if (p == pending_.end() || p->second.worker != lost) continue;
        p->second.worker.clear();
        ++unsent_;
        unassigned_.push_front(*id);
        ++counters_.resent_lost;
        ++n;
      }
      it = workers_.erase(it);
      log.push_back("worker " + lost + " lost (no status for " +
                    std::to_string(options_.lost_after_s) + " s): " + std::to_string(n) +
                    " candidate(s) sent again");
    } else {
      ++it;
    }
  }
  std::vector<std::uint64_t> expired;
  // By worker, logged once per check: how many, and whether it was making progress.
  std::map<std::string, std::pair<std::size_t, bool>> kept;
  for (auto& [id, p] : pending_) {
    if (p.worker.empty()) continue;
    auto w = workers_.find(p.worker);
    double deadline = options_.deadline_s +
                      (w != workers_.end() && w->second.hardware ? options_.hardware_extra_s : 0.0);
    // Waiting behind the episodes queued before it is no sign of a loss.
    if (w != workers_.end() && w->second.slots > 0 && episode_s_ > 0.0) {
      deadline += std::ceil(static_cast<double>(p.queued_at_send) / w->second.slots) * episode_s_;
    }
    if (now - p.deadline_from <= seconds(deadline)) continue;
    // This worker said after the request left that it holds work, and either it finished
    // episodes since the deadline started, but fewer since the candidate left than could
    // have run ahead of it (its queue then, twice over for other learners' work, and its
    // slots: a stuck slot, or a rogue's rising count, is found out), or there is no other
    // worker to try: the copy there is the one to wait for. Once episode times are measured
    // the deadline holds the queue's wait already, and progress keeps it max_deadline_keeps
    // times at most (a rogue that counts slowly and never answers); before, as long as that.
    bool holds_work = w != workers_.end() && usable(w->second, now) &&
                      w->second.last_seen > p.sent && w->second.in_flight > 0;
    const bool finished_some = w != workers_.end() && w->second.completed > p.completed_mark;
    const bool progressing =
        holds_work && finished_some &&
        w->second.completed - p.completed_at_send < 2ull * p.queued_at_send + w->second.slots &&
        (episode_s_ <= 0.0 || p.kept < options_.max_deadline_keeps);
    // One that finishes episodes is not mute, though it answered nothing yet (its share of a
    // generation may come whole).
    if (!finished_some && w != workers_.end() && !w->second.answered &&
        ++w->second.missed >= options_.demote_after) {
      w->second.demoted_until = now + seconds(options_.demotion_s);
      w->second.missed = 0;
      ++counters_.demotions;
      holds_work = false;
      log.push_back("worker " + w->first + " demoted for " + std::to_string(options_.demotion_s) +
                    " s: it never answered");
    }
    if (progressing ||
        (holds_work && p.kept < options_.max_deadline_keeps && !usable_outside(p, {w->first}, now))) {
      p.deadline_from = now;
      p.completed_mark = w->second.completed;
      ++p.kept;
      ++counters_.deadline_kept;
      auto& k = kept[w->first];
      ++k.first;
      k.second = k.second || progressing;
      continue;
    }
    log.push_back("candidate " + std::to_string(id) + " sent again (deadline passed on " +
                  p.worker + ")");
    expired.push_back(id);
  }
  for (const auto& [worker, k] : kept) {
    const std::string holds = std::to_string(workers_.at(worker).in_flight) + " episode(s)";
    const std::string n = std::to_string(k.first) + " candidate(s) past the deadline kept on " + worker;
    if (k.second) {
      notes_.push_back(n + ": it holds " + holds + " and finished episodes since (a queue, not a loss)");
    } else {
      log.push_back(n + ": no other worker, and it holds " + holds);
    }
  }
  for (auto id = expired.rbegin(); id != expired.rend(); ++id) {  // oldest first, at the front
    Pending& p = pending_.at(*id);
    requeue(*id, p, true);
    p.elsewhere = true;
    ++counters_.resent_deadline;
  }
  return log;
}

bool Dispatcher::usable_outside(const Pending& p, const std::set<std::string>& except,
                                Clock::time_point now) const {
  for (const auto& [id, w] : workers_) {
    if (except.count(id) || !usable(w, now)) continue;
    if (!p.avoid.empty() && (w.hardware || p.avoid.count(id))) continue;
    return true;
  }
  return false;
}

bool Dispatcher::usable(const Worker& w, Clock::time_point now) const {
  return w.confirmed && now >= w.resting_until && now >= w.demoted_until;
}

std::uint32_t Dispatcher::generation_share() const {
  if (generation_ <= 1) return 0;
  const auto now = Clock::now();
  std::size_t workers = 0;
  for (const auto& [id, w] : workers_) workers += w.confirmed && now >= w.demoted_until ? 1 : 0;
  if (workers == 0) return 0;
  return static_cast<std::uint32_t>(std::min<std::size_t>((generation_ + workers - 1) / workers,
                                                          1u << 20));
}

Dispatcher::Depth Dispatcher::depth(const Worker& w, std::uint32_t share) const {
  // Enough queued at the worker to cover the round trip: slots x rtt / episode more, times
  // pipeline_margin (results wait in batches, a lost packet is late).
  // Episodes that take no measurable time (a stub worker, zero-step pings) need the deepest
  // pipeline: every round trip the worker would otherwise wait for is pure loss.
  // Places that held a moot candidate (skipped at once, answered a round trip later) held no
  // episode: with several independent runs much of the speculation ends moot, and over a slow
  // link the worker idled with its pipeline full. Both the depth and its cap count episodes.
  const double useful = std::max(0.25, 1.0 - moot_share_);
  std::uint32_t ahead = options_.min_ahead;
  if (rtt_s_ > 0.0) {
    const double need = episode_s_ > 0.0
                            ? std::ceil(options_.pipeline_margin * static_cast<double>(w.slots) * rtt_s_ /
                                        episode_s_ / useful)
                            : 1e6;
    ahead = std::max(ahead, static_cast<std::uint32_t>(std::min(need, 1e6)));
  }
  // A population's values are all needed before the next ask: queueing the worker's share at
  // once costs it nothing and saves the round trips in between.
  std::uint32_t limit = static_cast<std::uint32_t>(std::ceil(options_.max_ahead / useful));
  if (share > w.slots) {
    limit = std::max(limit, options_.max_generation_ahead);
    if (share - w.slots > limit) {
      // Deeper than the queue may be: the share leaves in requests of half the queue, each
      // answered whole, the next one once a half came back (the other half keeps the worker
      // busy meanwhile). Refilled at every few free places instead, a share of 384 went in
      // requests of 3-23 candidates and 20 ms result samples (IPOP-CMA-ES at population 768 on
      // 2 workers: the learner's wake-ups tripled, its CPU per episode rose by half).
      const std::uint32_t places = w.slots + limit;
      return Depth{places, std::max<std::uint32_t>((places + 1) / 2, 1)};
    }
    ahead = std::max(ahead, share - w.slots);
  }
  return Depth{w.slots + std::min(ahead, limit) + (refill_batch(w) - 1), 0};
}

std::uint32_t Dispatcher::capacity(const Worker& w, std::uint32_t share) const {
  return depth(w, share).places;
}

std::uint32_t Dispatcher::refill_batch(const Worker& w) const {
  // A request and its result sample cost the learner ~50-100 us of CPU here (thread
  // wake-ups): against a 2 ms episode that is worth batching, against episodes over
  // refill_below_episode_s it is not, and a deeper queue only holds more work that a lost
  // worker takes with it (or that waits past the deadline behind long episodes).
  const bool short_episodes =
      !w.hardware && episode_s_ > 0.0 && episode_s_ < options_.refill_below_episode_s;
  if (!short_episodes) return 1;
  // Independent speculative runs (a stream each, counted by their chains) have a candidate
  // each to give at any time: a refill can wait for the worker's share of them. With 32 runs
  // on one worker a batch of 32 instead of 4 took the learner from 84 to 36 us of CPU per
  // episode at the same rate; with one sequential run a larger batch only delayed refills
  // (2 workers: 7 % fewer episodes/s).
  const std::size_t share = chains_.size() / std::max<std::size_t>(workers_.size(), 1);
  const std::size_t batch = std::max<std::size_t>(
      options_.refill_batch, std::min<std::size_t>(share, options_.max_refill_batch));
  return static_cast<std::uint32_t>(std::max<std::size_t>(batch, 1));
}

std::size_t Dispatcher::request_size(const Depth& d) const {
  return d.request > 0 ? std::min<std::size_t>(d.request, options_.max_batch) : options_.max_batch;
}

bool Dispatcher::has_room(const Worker& w, const Depth& d, bool filling) const {
  const std::size_t held = w.outstanding.size();
  if (held >= d.places) return false;
  // A request already opened in this dispatch fills up; a worker about to run out of queued
  // work takes whatever there is.
  if (filling || held <= w.slots) return true;
  return d.places - held >= (d.request > 0 ? d.request : refill_batch(w));
}

std::uint32_t Dispatcher::capacity(const std::string& worker) const {
  auto it = workers_.find(worker);
  return it == workers_.end() ? 0 : capacity(it->second, generation_share());
}

std::vector<Batch> Dispatcher::dispatch(Clock::time_point now) {
  std::vector<Batch> out;
  if (!started_) {
    const bool recorders_ready = std::all_of(recorders_.begin(), recorders_.end(),
                                             [](const auto& r) { return r.second; });
    const bool settled = now - last_discovery_ >= seconds(options_.discovery_quiet_s);
    if (!(recorders_ready && settled) && now - start_ < seconds(options_.recorder_wait_s)) return out;
  }
  const std::uint32_t share = generation_share();
  // The usable workers and their depths, in id order (ties go to the first): neither changes
  // within a dispatch, and both were computed per worker for every candidate. What this
  // dispatch gave each is kept beside them (string-keyed maps were a tenth of its cost).
  constexpr std::size_t kNoRequest = static_cast<std::size_t>(-1);
  struct Usable {
    const std::string* id;
    Worker* worker;
    Depth depth;
    std::size_t sent = 0;           ///< candidates sent to it in this dispatch
    std::size_t open = kNoRequest;  ///< its request being filled (index in `out`)
  };
  std::vector<Usable> usable_workers;
  for (auto& [wid, w] : workers_) {
    if (usable(w, now)) usable_workers.push_back(Usable{&wid, &w, depth(w, share)});
  }
  // The episodes `u` holds, as far as this learner knows: its own candidates there, or all
  // learners' as its last status said plus those sent in this dispatch (it serves learners
  // in turn, so other learners' work is ahead too), whichever is more.
  auto queued_at = [](const Usable& u) {
    return static_cast<std::uint32_t>(
        std::max<std::size_t>(u.worker->outstanding.size(), std::size_t{u.worker->in_flight} + u.sent));
  };
  std::vector<std::size_t> request_owner;  // per request in `out`: its worker in usable_workers
  std::deque<std::uint64_t> skipped;  // checks whose only free workers are those to avoid
  while (!unassigned_.empty()) {
    const std::uint64_t id = unassigned_.front();
    auto p = pending_.find(id);
    if (p == pending_.end() || !p->second.worker.empty()) {  // delivered meanwhile, or sent
      unassigned_.pop_front();
      continue;
    }
    // Past its deadline: not back to a worker that holds a copy while another can take it.
    if (p->second.elsewhere && !usable_outside(p->second, p->second.sent_to, now)) {
      p->second.elsewhere = false;
    }
    // The least loaded usable worker with room; ties: the first by id.
    Usable* best = nullptr;
    double best_load = 0.0;
    bool any_room = false;
    for (Usable& u : usable_workers) {
      const std::string& wid = *u.id;
      const Worker& w = *u.worker;
      // Filling: a request to it opened in this dispatch still has room; a full one is
      // followed by another only on the same terms as a refill (a share's half left the
      // learner with 129 free places in a 128-candidate request and a 1-candidate one).
      const bool filling = u.open != kNoRequest && out[u.open].sends.size() < request_size(u.depth);
      if (!has_room(w, u.depth, filling)) continue;
      any_room = true;
      // A check must be reproducible bit for bit: never on a real-time (hardware) worker.
      if (!p->second.avoid.empty() && (w.hardware || p->second.avoid.count(wid))) continue;
      if (p->second.elsewhere && p->second.sent_to.count(wid)) continue;
      const double load = static_cast<double>(w.outstanding.size()) / w.slots;
      if (!best || load < best_load) {
        best_load = load;
        best = &u;
      }
    }
    if (!best) {
      if (!any_room) break;
      skipped.push_back(id);
      unassigned_.pop_front();
      continue;
    }
    unassigned_.pop_front();
    const std::string& to_id = *best->id;
    Worker& to = *best->worker;
    Pending& pending = p->second;
    ++pending.attempt;
    pending.worker = to_id;
    --unsent_;
    pending.sent = now;
    pending.deadline_from = now;
    pending.kept = 0;
    pending.elsewhere = false;
    pending.sent_to.insert(to_id);
    to.outstanding.insert(id);
    ++best->sent;
    pending.queued_at_send = queued_at(*best);
    pending.completed_mark = to.completed;
    pending.completed_at_send = to.completed;
    const std::size_t size = request_size(best->depth);
    if (best->open == kNoRequest || out[best->open].sends.size() >= size) {
      // Its first request in this dispatch, or the last one is full: another one.
      best->open = out.size();
      request_owner.push_back(static_cast<std::size_t>(best - usable_workers.data()));
      // A population's share is answered whole; so are the halves of a capped one.
      out.push_back(Batch{to_id, {}, generation_ > 1 && share > 0});
      out.back().sends.reserve(std::min(size, unassigned_.size() + 1));
    }
    out[best->open].sends.push_back(Send{id, pending.attempt, &pending.weights, &pending.speculation});
    started_ = true;
  }
  unassigned_.insert(unassigned_.begin(), skipped.begin(), skipped.end());
  // A batch answered whole comes back when its last episode is done: each of its candidates
  // waits for all of them.
  for (std::size_t b = 0; b < out.size(); ++b) {
    if (!out[b].whole_share) continue;
    const std::uint32_t queued = queued_at(usable_workers[request_owner[b]]);
    for (const Send& s : out[b].sends) pending_.at(s.candidate).queued_at_send = queued;
  }
  return out;
}

ResultAction Dispatcher::on_result(const std::string& worker, std::uint64_t candidate,
                                   bool not_ready, double run_time_s, Clock::time_point now,
                                   std::vector<double>* weights, double queue_s) {
  auto p = pending_.find(candidate);
  if (p == pending_.end()) {
    if (delivered_.count(candidate) || (candidate != 0 && candidate <= forgotten_delivered_)) {
      ++counters_.dropped_duplicate;
    } else {
      ++counters_.dropped_unknown;
    }
    return ResultAction::drop;
  }
  Pending& pending = p->second;
  if (distrusted_.count(worker)) {
    ++counters_.distrusted_results;
    return ResultAction::drop;
  }
  if (!pending.sent_to.count(worker)) {
    ++counters_.dropped_unaddressed;
    return ResultAction::drop;
  }
  auto w = workers_.find(worker);
  if (w != workers_.end()) {
    w->second.outstanding.erase(candidate);
    w->second.answered = true;
    w->second.missed = 0;
  }
  if (not_ready) {
    ++counters_.not_ready;
    if (!pending.not_ready_seen) {
      pending.not_ready_seen = true;
      pending.first_not_ready = now;
    }
    if (seconds_between(pending.first_not_ready, now) < options_.not_ready_limit_s) {
      if (w != workers_.end()) w->second.resting_until = now + seconds(options_.not_ready_backoff_s);
      if (pending.worker == worker) {
        --pending.attempt;  // not an attempt: the worker could not start it
        requeue(candidate, pending, false);
      }
      return ResultAction::retry;
    }
  } else if (pending.worker == worker && run_time_s >= 0.0 && std::isfinite(run_time_s)) {
    // Round trip without the episode: what pipelining has to hide.
    // The time it queued at the worker is not network: counting it made a deeper queue
    // look like a longer round trip, which deepened the queue further.
    const double at_worker = run_time_s + (std::isfinite(queue_s) ? std::max(0.0, queue_s) : 0.0);
    const double rtt = std::max(0.0, seconds_between(pending.sent, now) - at_worker);
    const double a = 0.1;
    rtt_s_ = rtt_s_ == 0.0 ? rtt : (1 - a) * rtt_s_ + a * rtt;
    episode_s_ = episode_s_ == 0.0 ? run_time_s : (1 - a) * episode_s_ + a * run_time_s;
  }
  if (!not_ready && pending.worker == worker) {
    const double moot = std::isfinite(run_time_s) ? 0.0 : 1.0;
    moot_share_ = 0.95 * moot_share_ + 0.05 * moot;
  }
  // A moot answer comes with no run time (NaN): only candidates that ran count.
  if (!not_ready && pending.speculation.chain != 0 && std::isfinite(run_time_s)) {
    auto c = chains_.find(pending.speculation.stream);
    if (c != chains_.end() && c->second.chain == pending.speculation.chain) ++c->second.ran;
  }
  // Whoever answered first wins; the copies elsewhere become late duplicates.
  if (!pending.worker.empty() && pending.worker != worker) {
    auto other = workers_.find(pending.worker);
    if (other != workers_.end()) other->second.outstanding.erase(candidate);
  }
  const bool gave_up = not_ready;
  if (weights) *weights = std::move(pending.weights);
  forget(p);
  delivered_.insert(candidate);
  if (delivered_.size() > kDeliveredKept) {
    forgotten_delivered_ = std::max(forgotten_delivered_, delivered_.front());
    delivered_.pop_front();
  }
  return gave_up ? ResultAction::give_up : ResultAction::deliver;
}

std::size_t Dispatcher::free_slots() const {
  std::size_t free = 0;
  const auto now = Clock::now();
  const std::uint32_t share = generation_share();
  for (const auto& [id, w] : workers_) {
    if (!w.confirmed || now < w.demoted_until) continue;
    const std::size_t cap = capacity(w, share);
    free += cap > w.outstanding.size() ? cap - w.outstanding.size() : 0;
  }
  // Counted as they change (unsent_, ChainState::pending), not by walking pending_: this is
  // asked before every candidate, and with many candidates out the walk was 40 % of the
  // learner's CPU (32 independent DHC runs against the stub worker).
  free = free > unsent_ ? free - unsent_ : 0;
  if (const std::size_t limit = speculation_limit(now); limit > 0) {
    // Each stream may hold `limit` of its current chain; the optimizer asks from the stream
    // with the fewest out first (independent_runs.hpp), so the sum is what may be asked.
    std::size_t allowed = 0;
    for (const auto& [stream, c] : chains_) allowed += limit > c.pending ? limit - c.pending : 0;
    free = std::min(free, allowed);
  }
  return free;
}

std::size_t Dispatcher::speculation_limit(Clock::time_point now) const {
  if (chains_.empty() || chain_length_ <= 0.0 || options_.speculation_depth_factor <= 0.0) return 0;
  std::size_t floor = 0;  // every slot busy and the fewest queued (min_ahead) at each worker
  for (const auto& [id, w] : workers_) {
    if (w.confirmed && now >= w.demoted_until) floor += w.slots + std::max<std::uint32_t>(options_.min_ahead, 1);
  }
  const double measured = std::ceil(options_.speculation_depth_factor * chain_length_);
  return std::max<std::size_t>({floor, static_cast<std::size_t>(std::min(measured, 1e6)), 1});
}

std::size_t Dispatcher::live_workers() const { return workers_.size(); }

const std::set<std::string>* Dispatcher::sent_to(std::uint64_t candidate) const {
  auto p = pending_.find(candidate);
  return p == pending_.end() ? nullptr : &p->second.sent_to;
}

}  // namespace imp::learn
