#include "imp/physics/episode_worker.hpp"

#include "imp/common/hash.hpp"
#include "imp/learner/policy_episode.hpp"
#include "imp/physics/episode_io.hpp"
#include "imp/physics/scene_file.hpp"

#include <chrono>
#include <cmath>
#include <limits>

namespace imp::physics {

std::string EpisodeWorker::add_scene(const std::string& scene_hash, const std::string& json) {
  if (content_hash(json) != scene_hash) return "scene " + scene_hash + ": hash does not match its text";
  try {
    const nlohmann::json doc = config::parse_json_text(json, "scene " + scene_hash);
    scenes_[scene_hash] = parse_scene(config::Node(doc, "scene " + scene_hash));
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return {};
}

void EpisodeWorker::add_trajectory(const std::string& trajectory_id,
                                   gen::SampledTrajectory trajectory) {
  trajectories_[trajectory_id] = std::move(trajectory);
}

EpisodeWorker::Setup& EpisodeWorker::setup_for(const WorkRequest& r) {
  const std::string key = r.scene_hash + "|" + std::to_string(r.steps) + "|" + r.policy_json;
  auto it = setups_.find(key);
  if (it != setups_.end()) return *it->second;
  auto s = std::make_unique<Setup>();
  s->scene = scenes_.at(r.scene_hash);
  s->scene.timing.steps = r.steps;
  const std::string origin = "request " + r.request_id + " policy_json";
  const nlohmann::json doc = config::parse_json_text(r.policy_json, origin);
  const config::Node n(doc, origin);
  n.expect_keys({"policy", "objective"});
  const std::size_t joints = s->scene.learner().joints.size();
  s->policy = std::make_unique<learn::Policy>(learn::parse_policy(n.at("policy"), joints), joints);
  s->objective = learn::parse_objective(n.at("objective"));
  s->base = scene_impedance(s->scene);
  s->runner = std::make_unique<EpisodeRunner>(s->scene);
  if (setups_.size() > 16) setups_.clear();  // bounded cache: a few experiments at a time
  return *setups_.emplace(key, std::move(s)).first->second;
}

WorkResult EpisodeWorker::run(const WorkRequest& r) {
  const auto start = std::chrono::steady_clock::now();
  WorkResult out;
  out.request_id = r.request_id;
  out.learner_id = r.learner_id;
  out.candidate = r.candidate;
  out.value = std::numeric_limits<double>::quiet_NaN();
  auto bad = [&](std::string why) {
    out.status = WorkStatus::bad_request;
    out.message = std::move(why);
    return out;
  };
  auto scene = scenes_.find(r.scene_hash);
  if (scene == scenes_.end()) return bad("unknown scene " + r.scene_hash);
  auto traj = trajectories_.find(r.trajectory_id);
  if (traj == trajectories_.end()) return bad("unknown trajectory " + r.trajectory_id);
  if (r.steps > scene->second.timing.steps) {
    return bad("steps " + std::to_string(r.steps) + " exceeds the scene's " +
               std::to_string(scene->second.timing.steps));
  }
  for (double w : r.weights) {
    if (!std::isfinite(w)) return bad("weights contain a non-finite value");
  }
  Setup* setup = nullptr;
  try {
    setup = &setup_for(r);
  } catch (const config::ConfigError& e) {
    return bad(e.what());
  } catch (const std::invalid_argument& e) {
    return bad(std::string("policy: ") + e.what());
  }
  if (r.weights.size() != setup->policy->weight_count()) {
    return bad("expected " + std::to_string(setup->policy->weight_count()) + " weights, got " +
               std::to_string(r.weights.size()));
  }
  const learn::PolicyEvaluation e = learn::evaluate_policy(
      *setup->runner, traj->second, *setup->policy, setup->base, setup->objective, r.weights, false);
  const EpisodeSummary& s = e.episode.summary;
  out.status = s.status == EpisodeStatus::ok              ? WorkStatus::ok
               : s.status == EpisodeStatus::invalid_input ? WorkStatus::invalid_input
                                                          : WorkStatus::diverged;
  out.message = s.reason;
  out.value = e.value;
  out.summary_json = summary_to_json(s).dump();
  out.run_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace imp::physics
