// imp-physics: the episode worker service. DDS glue around physics::EpisodeWorker:
// scenes and trajectories arrive by reference (transient-local topics), requests addressed to
// this worker are queued fairly across learners (round-robin) and run on --slots threads,
// results go back on imp/episode/result. Status on imp/service/status every 0.5 s.
#include "imp/common/json_config.hpp"
#include "imp/dds/endpoints.hpp"
#include "imp/dds/service_runtime.hpp"
#include "imp/dds/topics.hpp"
#include "imp/generator/trajectory_message.hpp"
#include "imp/physics/episode_worker.hpp"
#include "imp/physics/live_role.hpp"

#include <CLI/CLI.hpp>
#include <imp/msg/impPubSubTypes.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <iostream>
#include <map>
#include <mutex>
#include <thread>

namespace {

using Clock = std::chrono::steady_clock;
using namespace imp;

// Requests waiting for a slot, one queue per learner, served round-robin so that learners
// sharing this worker get equal turns.
class FairQueue {
 public:
  void push(physics::WorkRequest r) {
    std::lock_guard<std::mutex> lock(mutex_);
    queues_[r.learner_id].push_back(std::move(r));
    ++size_;
    cv_.notify_one();
  }
  bool pop(physics::WorkRequest& out, const std::atomic<bool>& stop) {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait_for(lock, std::chrono::milliseconds(200), [&] { return size_ > 0 || stop.load(); });
    if (size_ == 0) return false;
    auto it = queues_.upper_bound(last_);
    if (it == queues_.end()) it = queues_.begin();
    while (it->second.empty()) {
      if (++it == queues_.end()) it = queues_.begin();
    }
    out = std::move(it->second.front());
    it->second.pop_front();
    last_ = it->first;
    --size_;
    return true;
  }
  std::size_t size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return size_;
  }

 private:
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::map<std::string, std::deque<physics::WorkRequest>> queues_;
  std::string last_;
  std::size_t size_ = 0;
};

// Scenes and trajectories received so far, shared by the slot threads.
struct Catalog {
  std::mutex mutex;
  std::map<std::string, std::string> scenes;  // hash -> json
  std::map<std::string, gen::SampledTrajectory> trajectories;
};

physics::WorkRequest from_message(const msg::EpisodeRequest& m) {
  physics::WorkRequest r;
  r.request_id = m.request_id();
  r.learner_id = m.learner_id();
  r.scene_hash = m.scene_hash();
  r.trajectory_id = m.trajectory_id();
  r.policy_json = m.policy_json();
  r.weights = m.weights();
  r.steps = m.steps();
  r.candidate = m.candidate();
  return r;
}

msg::EpisodeResult to_message(const physics::WorkResult& r, const std::string& worker_id) {
  msg::EpisodeResult m;
  m.request_id(r.request_id);
  m.learner_id(r.learner_id);
  m.worker_id(worker_id);
  m.candidate(r.candidate);
  m.status(static_cast<std::int32_t>(r.status));
  m.message(r.message);
  m.value(r.value);
  m.summary_json(r.summary_json);
  m.run_time_s(r.run_time_s);
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  if (imp::physics::is_live_role(argc, argv)) return imp::physics::run_live_role(argc, argv);
  CLI::App app{"imp-physics: episode worker (Bullet arm) serving imp/episode/request"};
  imp::dds::ServiceOptions options;
  imp::dds::add_service_options(app, options);
  unsigned slots = 1;
  app.add_option("--slots", slots, "Episodes run at once (threads)")->check(CLI::Range(1, 256));
  if (auto code = imp::dds::parse_service_command_line(app, argc, argv)) return *code;

  try {
    imp::dds::ServiceRuntime rt("physics", options);
    using SceneReader = imp::dds::Reader<msg::ScenePubSubType, msg::Scene>;
    using TrajectoryReader = imp::dds::Reader<msg::TrajectoryPubSubType, msg::Trajectory>;
    using RequestReader = imp::dds::Reader<msg::EpisodeRequestPubSubType, msg::EpisodeRequest>;
    using ResultWriter = imp::dds::Writer<msg::EpisodeResultPubSubType, msg::EpisodeResult>;
    SceneReader scenes(rt.node(), imp::dds::topic::scene, imp::dds::TopicKind::state);
    TrajectoryReader trajectories(rt.node(), imp::dds::topic::trajectory, imp::dds::TopicKind::state);
    RequestReader requests(rt.node(), imp::dds::topic::episode_request, imp::dds::TopicKind::stream);
    ResultWriter results(rt.node(), imp::dds::topic::episode_result, imp::dds::TopicKind::stream);

    Catalog catalog;
    FairQueue queue;
    std::atomic<bool> stop{false};
    std::atomic<std::uint32_t> running{0};
    std::atomic<std::uint64_t> completed{0};

    std::vector<std::thread> threads;
    for (unsigned i = 0; i < slots; ++i) {
      threads.emplace_back([&] {
        physics::EpisodeWorker worker;
        physics::WorkRequest r;
        while (!stop.load()) {
          if (!queue.pop(r, stop)) continue;
          ++running;
          {  // bring this slot's worker up to date with what it needs
            std::lock_guard<std::mutex> lock(catalog.mutex);
            auto s = catalog.scenes.find(r.scene_hash);
            if (s != catalog.scenes.end() && !worker.has_scene(r.scene_hash)) {
              worker.add_scene(s->first, s->second);
            }
            auto t = catalog.trajectories.find(r.trajectory_id);
            if (t != catalog.trajectories.end() && !worker.has_trajectory(r.trajectory_id)) {
              worker.add_trajectory(t->first, t->second);
            }
          }
          const physics::WorkResult result = worker.run(r);
          if (result.status == physics::WorkStatus::bad_request) {
            rt.log().warn("bad request {} from {}: {}", r.request_id, r.learner_id, result.message);
          }
          if (!results.write(to_message(result, rt.id()))) {
            rt.log().error("could not send the result of {}", r.request_id);
          }
          rt.log().debug("result {} status {} value {}", r.request_id,
                         static_cast<int>(result.status), result.value);
          --running;
          ++completed;
        }
      });
    }

    // Requests whose scene or trajectory has not arrived yet wait a little: transient-local
    // history can reach a late-joining worker after the first request.
    std::deque<std::pair<Clock::time_point, physics::WorkRequest>> waiting;
    auto last_status = Clock::now() - std::chrono::seconds(1);
    while (!rt.stopping()) {
      for (const auto& s : scenes.take()) {
        physics::EpisodeWorker check;
        const std::string why = check.add_scene(s.scene_hash(), s.json());
        if (!why.empty()) {
          rt.log().error("rejected scene: {}", why);
          continue;
        }
        std::lock_guard<std::mutex> lock(catalog.mutex);
        catalog.scenes[s.scene_hash()] = s.json();
      }
      for (const auto& t : trajectories.take()) {
        if (!t.error().empty()) continue;
        try {
          gen::SampledTrajectory sampled = gen::from_message(t);
          std::lock_guard<std::mutex> lock(catalog.mutex);
          catalog.trajectories[t.trajectory_id()] = std::move(sampled);
        } catch (const std::invalid_argument& e) {
          rt.log().error("rejected trajectory {}: {}", t.trajectory_id(), e.what());
        }
      }
      for (const auto& m : requests.wait_take(std::chrono::milliseconds(20))) {
        if (m.worker_id() != rt.id()) continue;
        rt.log().debug("request {} (candidate {}) from {}", m.request_id(), m.candidate(),
                       m.learner_id());
        waiting.emplace_back(Clock::now(), from_message(m));
      }
      while (!waiting.empty()) {
        auto& [since, r] = waiting.front();
        bool known;
        {
          std::lock_guard<std::mutex> lock(catalog.mutex);
          known = catalog.scenes.count(r.scene_hash) && catalog.trajectories.count(r.trajectory_id);
        }
        if (!known && Clock::now() - since < std::chrono::seconds(3)) break;
        queue.push(std::move(r));  // unknown after 3 s: the worker answers bad_request
        waiting.pop_front();
      }
      if (Clock::now() - last_status >= std::chrono::milliseconds(500)) {
        const auto in_flight =
            static_cast<std::uint32_t>(queue.size() + waiting.size() + running.load());
        rt.publish_status(in_flight ? "busy" : "idle", slots, in_flight, completed.load());
        last_status = Clock::now();
      }
    }
    rt.log().info("stopping: finishing {} running episode(s)", running.load());
    stop.store(true);
    for (auto& t : threads) t.join();
    return 0;
  } catch (const imp::config::ConfigError& e) {
    std::cerr << "imp-physics: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "imp-physics: " << e.what() << "\n";
    return 1;
  }
}
