#include "dds_evaluator.hpp"

#include "imp/common/hash.hpp"
#include "imp/common/printable.hpp"
#include "imp/dds/endpoints.hpp"
#include "imp/dds/security.hpp"
#include "imp/dds/topics.hpp"
#include "imp/generator/trajectory_message.hpp"
#include "imp/physics/summary_message.hpp"
#include "imp/policy/goal.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace imp::learn {

namespace msg = imp::msg;

struct DdsEvaluator::Endpoints {
  // Results are filtered on learner_id: those for other learners are dropped undecoded.
  Endpoints(imp::dds::Node& node, const std::string& learner_id)
      : scene(node, imp::dds::topic::scene, imp::dds::TopicKind::state),
        policy(node, imp::dds::topic::policy, imp::dds::TopicKind::state),
        trajectory_request(node, imp::dds::topic::trajectory_request, imp::dds::TopicKind::state),
        trajectory(node, imp::dds::topic::trajectory, imp::dds::TopicKind::state),
        trajectory_held(node, imp::dds::topic::trajectory, imp::dds::TopicKind::state),
        request(node, imp::dds::topic::episode_request, imp::dds::TopicKind::stream,
                /*track_matches=*/true),
        result(node, imp::dds::topic::episode_result, imp::dds::TopicKind::stream,
               imp::dds::FieldFilter{"learner_id", learner_id}),
        status(node, imp::dds::topic::service_status, imp::dds::TopicKind::state) {}
  imp::dds::Writer<msg::ScenePubSubType, msg::Scene> scene;
  imp::dds::Writer<msg::PolicyPubSubType, msg::Policy> policy;
  imp::dds::Writer<msg::TrajectoryRequestPubSubType, msg::TrajectoryRequest> trajectory_request;
  imp::dds::Reader<msg::TrajectoryPubSubType, msg::Trajectory> trajectory;
  imp::dds::Writer<msg::TrajectoryPubSubType, msg::Trajectory> trajectory_held;
  imp::dds::Writer<msg::EpisodeRequestPubSubType, msg::EpisodeRequest> request;
  imp::dds::Reader<msg::EpisodeResultPubSubType, msg::EpisodeResult> result;
  imp::dds::Reader<msg::ServiceStatusPubSubType, msg::ServiceStatus> status;
};

DdsEvaluator::DdsEvaluator(imp::dds::ServiceRuntime& runtime, const ExperimentSetup& setup,
                           DdsEvaluatorOptions options)
    : rt_(runtime), setup_(setup), options_(options),
      io_(std::make_unique<Endpoints>(runtime.node(), runtime.id())),
      dispatcher_(options.dispatch, Clock::now()),
      verifier_(setup.spec().objective.goal, options.verify_best), senders_(runtime.node().secured()) {
  const ExperimentSpec& spec = setup.spec();
  scene_json_ = spec.scene.dump();
  scene_hash_ = content_hash(scene_json_);
  const std::string spec_json = spec.trajectory.dump();
  trajectory_id_ = content_hash(scene_hash_ + "\n" + spec_json);
  policy_json_ = nlohmann::json{{"policy", policy_to_json(spec.policy)},
                                {"objective", objective_to_json(spec.objective)}}
                     .dump();
  policy_hash_ = content_hash(policy_json_);
  incarnation_ = static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                std::chrono::system_clock::now().time_since_epoch())
                                                .count());
  request_writer_ = io_->request.guid_hex();
  own_prefix_ = imp::dds::prefix_hex(runtime.node().participant()->guid().guidPrefix);
  if (!io_->result.filtered()) {
    rt_.log().warn("results are read unfiltered (every learner's reach this one): the middleware "
                   "refused the content filter on the id '{}'",
                   imp::text::printable(rt_.id(), 256));
  }
}

DdsEvaluator::~DdsEvaluator() = default;

void DdsEvaluator::start() {
  msg::Scene scene;
  scene.scene_hash(scene_hash_);
  scene.json(scene_json_);
  io_->scene.write(scene);
  msg::Policy policy;
  policy.policy_hash(policy_hash_);
  policy.json(policy_json_);
  io_->policy.write(policy);
  msg::TrajectoryRequest req;
  req.trajectory_id(trajectory_id_);
  req.scene_hash(scene_hash_);
  req.spec_json(setup_.spec().trajectory.dump());
  io_->trajectory_request.write(req);
  rt_.log().info("waiting for trajectory {} from imp-generator", trajectory_id_);

  const auto until = Clock::now() + std::chrono::duration<double>(options_.trajectory_wait_s);
  while (Clock::now() < until && !rt_.stopping()) {
    for (const auto& t : io_->trajectory.wait_take(std::chrono::milliseconds(100))) {
      if (t.trajectory_id() != trajectory_id_) continue;
      if (!t.error().empty()) throw std::runtime_error("imp-generator: " + t.error());
      const gen::SampledTrajectory& mine = setup_.trajectory();
      const gen::SampledTrajectory theirs = gen::from_message(t);
      if (theirs.q_target != mine.q_target || theirs.qd_target != mine.qd_target ||
          gen::flatten(theirs.partner_position) != gen::flatten(mine.partner_position) ||
          gen::flatten(theirs.partner_force) != gen::flatten(mine.partner_force)) {
        throw std::runtime_error("the generator's trajectory " + trajectory_id_ +
                                 " differs from the learner's sampling (different builds?)");
      }
      // Hold it: a worker that joins after the generator stopped still finds it.
      io_->trajectory_held.write(gen::to_message(trajectory_id_, mine));
      rt_.log().info("trajectory {} received, verified and held", trajectory_id_);
      return;
    }
  }
  throw std::runtime_error("no trajectory from imp-generator within " +
                           std::to_string(options_.trajectory_wait_s) + " s (is it running?)");
}

bool DdsEvaluator::results_filtered() const { return io_->result.filtered(); }

std::size_t DdsEvaluator::free_slots() const { return dispatcher_.free_slots(); }

// Queued only: the next pump sends everything submitted meanwhile, one batch per worker.
void DdsEvaluator::submit(std::uint64_t id, const std::vector<double>& weights) {
  dispatcher_.submit(id, weights);
}

void DdsEvaluator::submit_speculative(std::uint64_t id, const std::vector<double>& weights,
                                      const Speculation& speculation) {
  dispatcher_.submit(id, weights, speculation);
}

ProcessUsage process_usage() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);  // Linux sums every thread's counts for RUSAGE_SELF
  return {static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
              1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec),
          static_cast<std::uint64_t>(usage.ru_nvcsw) + static_cast<std::uint64_t>(usage.ru_nivcsw)};
}

msg::EpisodeRequest DdsEvaluator::next_request_to(const std::string& worker) {
  msg::EpisodeRequest m;
  m.worker_id(worker);
  m.learner_id(rt_.id());
  m.incarnation(incarnation_);
  m.batch(++batch_);
  m.scene_hash(scene_hash_);
  m.trajectory_id(trajectory_id_);
  m.policy_hash(policy_hash_);
  m.steps(static_cast<std::uint32_t>(setup_.scene().timing.steps));
  return m;
}

void DdsEvaluator::send_batches() {
  for (const Batch& b : dispatcher_.dispatch(Clock::now())) {
    if (!first_request_.sent) first_request_ = {true, Clock::now(), process_usage()};
    msg::EpisodeRequest m = next_request_to(b.worker);
    // A population needs every value of its generation before it asks again: when this is
    // the worker's whole share, an early part of the answers would only cost a message.
    m.answer_whole(b.whole_share);
    m.candidates().reserve(b.sends.size());
    for (const Send& s : b.sends) {
      msg::CandidateRequest c;
      c.candidate(s.candidate);
      c.attempt(s.attempt);
      c.weights(*s.weights);
      c.chain(s.speculation->chain);
      c.chain_beat(s.speculation->beat);
      c.chain_maximize(s.speculation->maximize);
      m.candidates().push_back(std::move(c));
    }
    if (!io_->request.write(m)) rt_.log().error("could not send request {} to {}", batch_, b.worker);
    rt_.log().debug("sent batch {} ({} candidate(s)) to {}", batch_, b.sends.size(), b.worker);
  }
}

void DdsEvaluator::send_moot_notice(const std::string& worker, std::uint64_t chain,
                                    std::uint64_t after) {
  msg::EpisodeRequest m = next_request_to(worker);
  m.moot_chain(chain);
  m.moot_after(after);
  if (!io_->request.write(m)) rt_.log().error("could not send a moot notice to {}", worker);
  ++moot_notices_;
}

void DdsEvaluator::pump(std::chrono::milliseconds wait) {
  const auto now = Clock::now();
  if (const std::uint64_t d = rt_.node().discoveries(); d != discoveries_) {
    discoveries_ = d;
    dispatcher_.on_discovery(now);
  }
  for (const auto& from : io_->status.wait_take_from(std::chrono::milliseconds(0))) {
    const msg::ServiceStatus& s = from.sample;
    // Only the participant that may speak for this id (worker_senders.hpp).
    const std::string prefix = from.writer.substr(0, 24);
    if (prefix == own_prefix_) continue;  // our own status
    imp::dds::Node& node = rt_.node();
    const auto verdict = senders_.on_status(
        s.service_id().to_string(), prefix, node.participant_identity(prefix),
        // The participant bound to the id keeps it while it is discovered and the learner still
        // hears its status: a SIGKILLed worker stays discovered until its participant lease
        // runs out (Fast DDS: 20 s), and its restart under the same id would be refused that
        // long; once the dispatcher has lost it (no status for --lost-after) the id is free.
        [&](const std::string& p) {
          return node.participant_present(p) && dispatcher_.has_worker(s.service_id().to_string());
        });
    if (verdict != WorkerSenders::Status::accepted) {
      if (senders_.refused_statuses() <= 10) {
        rt_.log().warn("status for '{}' refused: {}", text::printable(s.service_id().to_string(), 256),
                       verdict == WorkerSenders::Status::wrong_identity
                           ? "its sender's certificate is '" + node.participant_identity(prefix) + "'"
                           : std::string("another participant holds that id"));
      }
      continue;
    }
    WorkerAnnouncement a;
    a.id = s.service_id();
    a.kind = s.kind();
    a.state = s.state();
    a.slots = s.slots();
    a.in_flight = s.in_flight();
    a.completed = s.completed();
    // The handshake needs both sides: the worker's reader has matched our request writer (it
    // lists it), and our writer has matched a reader of the worker's participant. Matching is
    // one-sided, and under packet loss the second can lag a discovery round: a request written
    // before went to nobody, and the only worker was demoted for "never answering" it.
    const auto& confirmed = s.request_writers();
    a.confirmed = std::find(confirmed.begin(), confirmed.end(), request_writer_) != confirmed.end() &&
                  io_->request.matched_participant(prefix);
    for (const auto& line : dispatcher_.on_status(a, now)) rt_.log().info("{}", text::printable(line));
  }
  // Losses and deadlines are seconds long; each check walks every pending candidate, and the
  // pump runs for every result sample (hundreds a second): every 50 ms is soon enough.
  if (now - last_check_ >= std::chrono::milliseconds(50)) {
    last_check_ = now;
    for (const auto& line : dispatcher_.check(now)) rt_.log().warn("{}", text::printable(line));
    for (const auto& line : dispatcher_.take_notes()) rt_.log().info("{}", text::printable(line));
    for (std::uint64_t id : dispatcher_.take_unplaceable(now, options_.dispatch.deadline_s)) {
      BestVerifier::Step step = verifier_.on_check_abandoned(id);
      for (const std::string& line : step.log) rt_.log().warn("{}", text::printable(line));
      for (EvaluationResult& d : step.deliver) ready_.push_back(std::move(d));
    }
  }
  send_batches();

  for (const auto& from : io_->result.wait_take_from(wait)) {
    const msg::EpisodeResult& r = from.sample;
    if (r.learner_id() != rt_.id() || r.incarnation() != incarnation_) {
      ++others_results_;
      continue;
    }
    const std::string worker = r.worker_id().to_string();
    if (!senders_.result_from(worker, from.writer.substr(0, 24))) {
      if (senders_.refused_results() <= 10) {
        rt_.log().warn("{} result(s) of request {} naming worker '{}' refused: not sent by that "
                       "worker's participant", r.results().size(), r.batch(),
                       text::printable(worker, 256));
      }
      continue;
    }
    ++result_samples_;
    for (const msg::CandidateResult& c : r.results()) on_result(worker, c);
  }
  send_batches();
}

void DdsEvaluator::on_result(const std::string& worker, const msg::CandidateResult& r) {
  const std::uint64_t id = r.candidate();
  const bool not_ready = r.status() == 4;
  const bool moot = r.status() == 5;
  const Speculation* pending_speculation = dispatcher_.speculation_of(id);
  const Speculation speculation = pending_speculation ? *pending_speculation : Speculation{};
  EvaluationResult e;
  // A moot answer ran nothing: its times would only skew the pipeline's estimates.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const ResultAction action =
      dispatcher_.on_result(worker, id, not_ready, moot ? nan : r.run_time_s(), Clock::now(),
                            &e.weights, moot ? nan : r.queue_s());
  if (action == ResultAction::drop || action == ResultAction::retry) return;
  // A delivered speculation that did better than its chain's value: the chain's later
  // candidates are moot, also those at other workers, who cannot know it: tell them.
  if (action == ResultAction::deliver && r.status() == 0 && speculation.chain != 0 &&
      policy::does_better(r.value(), speculation.beat, speculation.maximize)) {
    for (const std::string& other : dispatcher_.chain_holders(speculation.chain, id, worker)) {
      send_moot_notice(other, speculation.chain, id);
    }
  }
  e.id = id;
  if (moot) {
    // Nothing to verify or commit: the learning loop checks that the optimizer discards it
    // (and sends it again, unchained, if it does not).
    ++moot_answers_;
    e.moot = true;
    e.value = nan;
    ready_.push_back(std::move(e));
    return;
  }
  e.value = r.status() == 0 ? r.value() : std::numeric_limits<double>::quiet_NaN();
  e.summary = physics::from_message(r.summary());
  if (r.status() == 3 || action == ResultAction::give_up) {
    rt_.log().error("worker {} could not evaluate candidate {}: {}", text::printable(worker, 256), id,
                    text::printable(r.message(), 4096));
  }
  const bool ok = r.status() == 0 && action == ResultAction::deliver;
  BestVerifier::Step step = verifier_.on_result(
      worker, std::move(e), ok, [&](const std::set<std::string>& avoid) {
        // A hardware result cannot be reproduced bit for bit: it passes unverified.
        return !dispatcher_.is_hardware(worker) && dispatcher_.has_worker_outside(avoid);
      });
  for (const std::string& line : step.log) rt_.log().warn("{}", text::printable(line));
  for (const std::string& w : step.distrust) {
    dispatcher_.distrust(w);
    rt_.log().error("worker {} distrusted for the rest of the run", text::printable(w, 256));
  }
  if (step.check) {
    dispatcher_.submit(step.check->id, std::move(step.check->weights),
                       std::move(step.check->avoid));
  }
  for (EvaluationResult& d : step.deliver) ready_.push_back(std::move(d));
}

std::optional<EvaluationResult> DdsEvaluator::next_result(std::chrono::milliseconds timeout) {
  const auto until = Clock::now() + timeout;
  while (ready_.empty()) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now());
    // A result wakes the pump at once; the cap bounds only what has no sample of its own to
    // wake it: a new or stopping worker's status, deadlines, a worker back from its rest. Short
    // while the run starts (discovery settling, the first dispatch), longer after: every
    // timeout is a wake-up, and at 20 ms those were half of an idle learner's
    // (docs/services-measurements.md).
    const auto cap =
        first_request_.sent ? std::chrono::milliseconds(100) : std::chrono::milliseconds(20);
    pump(std::max(std::chrono::milliseconds(1), std::min(left, cap)));
    if (Clock::now() >= until || rt_.stopping()) break;
  }
  if (ready_.empty()) return std::nullopt;
  EvaluationResult r = std::move(ready_.front());
  ready_.pop_front();
  return r;
}

}  // namespace imp::learn
