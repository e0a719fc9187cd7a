#include "imp/physics/episode_worker.hpp"

#include "imp/common/hash.hpp"
#include "imp/policy/policy_episode.hpp"
#include "imp/physics/scene_file.hpp"

#include <chrono>
#include <cmath>
#include <limits>

namespace imp::physics {

namespace {
constexpr std::size_t max_document_bytes = 1 << 20;  // scenes and policies (idl/imp.idl)
}

std::string WorkerCatalog::add_scene(const std::string& scene_hash, const std::string& json) {
  if (json.size() > max_document_bytes) return "scene " + scene_hash + ": larger than 1 MiB";
  if (content_hash(json) != scene_hash) return "scene " + scene_hash + ": hash does not match its text";
  try {
    const nlohmann::json doc = config::parse_json_text(json, "scene " + scene_hash);
    auto scene = std::make_shared<const Scene>(parse_scene(config::Node(doc, "scene " + scene_hash)));
    std::lock_guard<std::mutex> lock(mutex_);
    scenes_[scene_hash] = std::move(scene);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return {};
}

std::string WorkerCatalog::add_policy(const std::string& policy_hash, const std::string& json) {
  if (json.size() > max_document_bytes) return "policy " + policy_hash + ": larger than 1 MiB";
  if (content_hash(json) != policy_hash) {
    return "policy " + policy_hash + ": hash does not match its text";
  }
  const std::string origin = "policy " + policy_hash;
  try {
    const nlohmann::json doc = config::parse_json_text(json, origin);
    const config::Node n(doc, origin);
    n.expect_keys({"policy", "objective"});
    auto entry = std::make_shared<PolicyEntry>();
    entry->policy = n.at("policy").json();
    entry->objective = policy::parse_objective(n.at("objective"));
    std::lock_guard<std::mutex> lock(mutex_);
    policies_[policy_hash] = std::move(entry);
  } catch (const config::ConfigError& e) {
    return e.what();
  } catch (const std::invalid_argument& e) {
    return origin + ": " + e.what();
  }
  return {};
}

void WorkerCatalog::add_trajectory(const std::string& trajectory_id,
                                   gen::SampledTrajectory trajectory) {
  auto t = std::make_shared<const gen::SampledTrajectory>(std::move(trajectory));
  std::lock_guard<std::mutex> lock(mutex_);
  trajectories_[trajectory_id] = std::move(t);
}

template <class Map>
static auto find_shared(std::mutex& m, const Map& map, const std::string& key) {
  std::lock_guard<std::mutex> lock(m);
  auto it = map.find(key);
  return it == map.end() ? typename Map::mapped_type{} : it->second;
}

std::shared_ptr<const Scene> WorkerCatalog::scene(const std::string& hash) const {
  return find_shared(mutex_, scenes_, hash);
}
std::shared_ptr<const PolicyEntry> WorkerCatalog::policy(const std::string& hash) const {
  return find_shared(mutex_, policies_, hash);
}
std::shared_ptr<const gen::SampledTrajectory> WorkerCatalog::trajectory(const std::string& id) const {
  return find_shared(mutex_, trajectories_, id);
}

std::string WorkerCatalog::missing(const WorkItem& item) const {
  std::string out;
  auto add = [&](const char* what, const std::string& id) {
    out += (out.empty() ? "unknown " : ", unknown ") + std::string(what) + " " + id;
  };
  if (!scene(item.scene_hash)) add("scene", item.scene_hash);
  if (!policy(item.policy_hash)) add("policy", item.policy_hash);
  if (!trajectory(item.trajectory_id)) add("trajectory", item.trajectory_id);
  return out;
}

EpisodeWorker::Setup& EpisodeWorker::setup_for(const WorkItem& item, const Scene& scene,
                                               const PolicyEntry& entry) {
  const std::string key =
      item.scene_hash + "|" + std::to_string(item.steps) + "|" + item.policy_hash;
  auto it = setups_.find(key);
  if (it != setups_.end()) return *it->second;
  auto s = std::make_unique<Setup>();
  s->scene = scene;
  s->scene.timing.steps = item.steps;
  const std::size_t joints = s->scene.learner().joints.size();
  const std::string origin = "policy " + item.policy_hash;
  s->policy = std::make_unique<policy::Policy>(
      policy::parse_policy(config::Node(entry.policy, origin), joints), joints);
  s->objective = entry.objective;
  s->base = scene_impedance(s->scene);
  if (scene_check_) s->refused = scene_check_(s->scene);
  if (!backend_) s->runner = std::make_unique<EpisodeRunner>(s->scene);
  if (setups_.size() > 16) setups_.clear();  // bounded cache: a few experiments at a time
  return *setups_.emplace(key, std::move(s)).first->second;
}

WorkResult answer_to(const WorkItem& item) {
  WorkResult r;
  r.source = item.source;
  r.learner_id = item.learner_id;
  r.incarnation = item.incarnation;
  r.batch = item.batch;
  r.candidate = item.candidate;
  r.attempt = item.attempt;
  r.value = std::numeric_limits<double>::quiet_NaN();
  return r;
}

WorkResult EpisodeWorker::run(const WorkItem& item, std::function<bool()> keep_going) {
  const auto start = std::chrono::steady_clock::now();
  WorkResult out = answer_to(item);
  if (item.received != std::chrono::steady_clock::time_point{}) {
    out.queue_s = std::chrono::duration<double>(start - item.received).count();
  }
  auto fail = [&](WorkStatus status, std::string why) {
    out.status = status;
    out.message = std::move(why);
    out.summary.status = EpisodeStatus::invalid_input;
    out.summary.reason = out.message;
    return out;
  };
  const auto scene = catalog_.scene(item.scene_hash);
  const auto entry = catalog_.policy(item.policy_hash);
  const auto trajectory = catalog_.trajectory(item.trajectory_id);
  if (!scene || !entry || !trajectory) return fail(WorkStatus::not_ready, catalog_.missing(item));
  if (item.steps > scene->timing.steps) {
    return fail(WorkStatus::bad_request, "steps " + std::to_string(item.steps) +
                                             " exceeds the scene's " +
                                             std::to_string(scene->timing.steps));
  }
  Setup* setup = nullptr;
  try {
    setup = &setup_for(item, *scene, *entry);
  } catch (const config::ConfigError& e) {
    return fail(WorkStatus::bad_request, e.what());
  } catch (const std::invalid_argument& e) {
    return fail(WorkStatus::bad_request, std::string("policy: ") + e.what());
  }
  if (!setup->refused.empty()) return fail(WorkStatus::bad_request, setup->refused);
  if (item.weights.size() != setup->policy->weight_count()) {
    return fail(WorkStatus::bad_request,
                "expected " + std::to_string(setup->policy->weight_count()) + " weights, got " +
                    std::to_string(item.weights.size()));
  }
  const double bound = setup->policy->spec().weight_bound;
  for (double w : item.weights) {
    if (!std::isfinite(w)) return fail(WorkStatus::bad_request, "weights contain a non-finite value");
    if (std::abs(w) > bound) {
      return fail(WorkStatus::bad_request,
                  "a weight lies outside the policy's bound of " + std::to_string(bound));
    }
  }
  policy::PolicyEvaluation e;
  if (backend_) {
    EpisodeOutcome o = backend_(EpisodeJob{item, setup->scene, *trajectory, *setup->policy,
                                           setup->base, item.weights});
    if (o.retry_later) return fail(WorkStatus::not_ready, o.summary.reason);
    e.episode.summary = std::move(o.summary);
    e.value = policy::objective_value(setup->objective, e.episode.summary);
  } else {
    e = policy::evaluate_policy(*setup->runner, *trajectory, *setup->policy, setup->base,
                                setup->objective, item.weights, false, std::move(keep_going));
    if (e.episode.stopped) {
      out.status = WorkStatus::moot;
      out.message = "moot: " + e.episode.summary.reason +
                    " (an earlier candidate of its speculation chain did better)";
      out.value = std::numeric_limits<double>::quiet_NaN();
      out.summary = e.episode.summary;
      out.run_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      return out;
    }
  }
  const EpisodeSummary& s = e.episode.summary;
  out.status = s.status == EpisodeStatus::ok              ? WorkStatus::ok
               : s.status == EpisodeStatus::invalid_input ? WorkStatus::invalid_input
                                                          : WorkStatus::diverged;
  out.message = s.reason;
  out.value = e.value;
  out.summary = s;
  out.run_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace imp::physics
