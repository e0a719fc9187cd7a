#include "dds_evaluator.hpp"

#include "imp/common/hash.hpp"
#include "imp/dds/endpoints.hpp"
#include "imp/dds/topics.hpp"
#include "imp/generator/trajectory_message.hpp"
#include "imp/physics/episode_io.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <thread>

namespace imp::learn {

namespace msg = imp::msg;

struct DdsEvaluator::Endpoints {
  explicit Endpoints(imp::dds::Node& node)
      : scene(node, imp::dds::topic::scene, imp::dds::TopicKind::state),
        trajectory_request(node, imp::dds::topic::trajectory_request, imp::dds::TopicKind::state),
        trajectory(node, imp::dds::topic::trajectory, imp::dds::TopicKind::state),
        request(node, imp::dds::topic::episode_request, imp::dds::TopicKind::stream),
        result(node, imp::dds::topic::episode_result, imp::dds::TopicKind::stream),
        status(node, imp::dds::topic::service_status, imp::dds::TopicKind::state) {}
  imp::dds::Writer<msg::ScenePubSubType, msg::Scene> scene;
  imp::dds::Writer<msg::TrajectoryRequestPubSubType, msg::TrajectoryRequest> trajectory_request;
  imp::dds::Reader<msg::TrajectoryPubSubType, msg::Trajectory> trajectory;
  imp::dds::Writer<msg::EpisodeRequestPubSubType, msg::EpisodeRequest> request;
  imp::dds::Reader<msg::EpisodeResultPubSubType, msg::EpisodeResult> result;
  imp::dds::Reader<msg::ServiceStatusPubSubType, msg::ServiceStatus> status;
};

DdsEvaluator::DdsEvaluator(imp::dds::ServiceRuntime& runtime, const ExperimentSetup& setup,
                           DdsEvaluatorOptions options)
    : rt_(runtime), setup_(setup), options_(options),
      io_(std::make_unique<Endpoints>(runtime.node())) {
  const ExperimentSpec& spec = setup.spec();
  scene_json_ = spec.scene.dump();
  scene_hash_ = content_hash(scene_json_);
  const std::string spec_json = spec.trajectory.dump();
  trajectory_id_ = content_hash(scene_hash_ + "\n" + spec_json);
  policy_json_ = nlohmann::json{{"policy", policy_to_json(spec.policy)},
                                {"objective", objective_to_json(spec.objective)}}
                     .dump();
}

DdsEvaluator::~DdsEvaluator() = default;

void DdsEvaluator::start() {
  msg::Scene scene;
  scene.scene_hash(scene_hash_);
  scene.json(scene_json_);
  io_->scene.write(scene);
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
      rt_.log().info("trajectory {} received and verified", trajectory_id_);
      return;
    }
  }
  throw std::runtime_error("no trajectory from imp-generator within " +
                           std::to_string(options_.trajectory_wait_s) + " s (is it running?)");
}

std::size_t DdsEvaluator::free_slots() const {
  std::size_t free = 0;
  for (const auto& [id, w] : workers_) {
    const std::size_t capacity = w.slots + options_.queue_ahead;
    free += capacity > w.outstanding.size() ? capacity - w.outstanding.size() : 0;
  }
  return free > unassigned_.size() ? free - unassigned_.size() : 0;
}

void DdsEvaluator::submit(std::uint64_t id, const std::vector<double>& weights) {
  pending_[id] = Pending{weights, "", 0, Clock::now()};
  unassigned_.push_back(id);
  dispatch();
}

void DdsEvaluator::send(std::uint64_t id, Pending& p, const std::string& worker) {
  ++p.attempt;
  p.worker = worker;
  p.sent = Clock::now();
  workers_[worker].outstanding.insert(id);
  msg::EpisodeRequest m;
  m.request_id(rt_.id() + "/" + std::to_string(id) + "/" + std::to_string(p.attempt));
  m.learner_id(rt_.id());
  m.worker_id(worker);
  m.scene_hash(scene_hash_);
  m.trajectory_id(trajectory_id_);
  m.policy_json(policy_json_);
  m.weights(p.weights);
  m.steps(static_cast<std::uint32_t>(setup_.scene().timing.steps));
  m.candidate(id);
  if (!io_->request.write(m)) rt_.log().error("could not send request {}", m.request_id());
  rt_.log().debug("sent {} to {}", m.request_id(), worker);
}

void DdsEvaluator::requeue(std::uint64_t id, Pending& p, const char* why) {
  auto w = workers_.find(p.worker);
  if (w != workers_.end()) w->second.outstanding.erase(id);
  rt_.log().warn("candidate {} sent again ({}; it was on {})", id, why, p.worker);
  p.worker.clear();
  unassigned_.push_front(id);
  ++resent_;
}

void DdsEvaluator::dispatch() {
  while (!unassigned_.empty()) {
    // The least loaded worker with a free slot; ties: the first by id (deterministic).
    std::string best;
    double best_load = 2.0;
    for (const auto& [id, w] : workers_) {
      if (w.outstanding.size() >= w.slots + options_.queue_ahead) continue;
      const double load = static_cast<double>(w.outstanding.size()) / w.slots;
      if (load < best_load) {
        best_load = load;
        best = id;
      }
    }
    if (best.empty()) return;
    const std::uint64_t id = unassigned_.front();
    unassigned_.pop_front();
    send(id, pending_.at(id), best);
  }
}

void DdsEvaluator::pump(std::chrono::milliseconds wait) {
  const auto now = Clock::now();
  for (const auto& s : io_->status.take()) {
    const bool worker = (s.kind() == "physics" || s.kind() == "hardware") && s.slots() > 0;
    if (!worker) continue;
    if (s.state() == "stopping") {
      workers_.erase(s.service_id());
      continue;
    }
    auto [it, added] = workers_.try_emplace(s.service_id());
    it->second.slots = s.slots();
    it->second.hardware = s.kind() == "hardware";
    it->second.last_seen = now;
    if (added) rt_.log().info("worker {} on {} ({} slots)", s.service_id(), s.host(), s.slots());
  }
  // Lost workers: their requests go elsewhere.
  for (auto it = workers_.begin(); it != workers_.end();) {
    if (now - it->second.last_seen > std::chrono::duration<double>(options_.lost_after_s)) {
      rt_.log().warn("worker {} lost (no status for {} s)", it->first, options_.lost_after_s);
      const std::string lost = it->first;
      it = workers_.erase(it);
      for (auto& [id, p] : pending_) {
        if (p.worker == lost) requeue(id, p, "worker lost");
      }
    } else {
      ++it;
    }
  }
  const double episode_s =
      setup_.scene().timing.control_period * static_cast<double>(setup_.scene().timing.steps);
  for (auto& [id, p] : pending_) {
    if (p.worker.empty()) continue;
    auto w = workers_.find(p.worker);
    const bool known = w != workers_.end();
    const double base = known && !w->second.answered
                            ? std::min(options_.deadline_s, options_.first_answer_deadline_s)
                            : options_.deadline_s;
    const double deadline = base + (known && w->second.hardware ? 2.0 * episode_s : 0.0);
    if (now - p.sent > std::chrono::duration<double>(deadline)) requeue(id, p, "deadline passed");
  }
  dispatch();

  for (const auto& r : io_->result.wait_take(wait)) {
    if (r.learner_id() != rt_.id()) continue;
    const std::uint64_t id = r.candidate();
    auto w = workers_.find(r.worker_id());
    if (w != workers_.end()) {
      w->second.outstanding.erase(id);
      w->second.answered = true;
    }
    auto p = pending_.find(id);
    if (p == pending_.end() || delivered_.count(id)) continue;  // a late duplicate
    if (r.status() == 3 && p->second.attempt < 5 &&
        r.message().rfind("unknown ", 0) == 0) {  // the worker had not got scene/trajectory yet
      if (p->second.worker == r.worker_id()) {
        p->second.worker.clear();
        unassigned_.push_back(id);
      }
      continue;
    }
    EvaluationResult e;
    e.id = id;
    e.weights = p->second.weights;
    e.value = r.status() == 0 ? r.value() : std::numeric_limits<double>::quiet_NaN();
    try {
      if (!r.summary_json().empty()) {
        e.summary = physics::summary_from_json(nlohmann::json::parse(r.summary_json()));
      } else {
        e.summary.status = physics::EpisodeStatus::invalid_input;
        e.summary.reason = r.message();
      }
    } catch (const std::exception& ex) {
      rt_.log().error("malformed summary from {}: {}", r.worker_id(), ex.what());
    }
    if (r.status() == 3) rt_.log().error("worker {} rejected candidate {}: {}", r.worker_id(), id, r.message());
    delivered_.insert(id);
    pending_.erase(p);
    ready_.push_back(std::move(e));
  }
  dispatch();
}

std::optional<EvaluationResult> DdsEvaluator::next_result(std::chrono::milliseconds timeout) {
  const auto until = Clock::now() + timeout;
  while (ready_.empty()) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now());
    pump(std::max(std::chrono::milliseconds(1), std::min(left, std::chrono::milliseconds(20))));
    if (Clock::now() >= until || rt_.stopping()) break;
  }
  if (ready_.empty()) return std::nullopt;
  EvaluationResult r = std::move(ready_.front());
  ready_.pop_front();
  return r;
}

}  // namespace imp::learn
