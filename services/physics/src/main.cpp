// imp-physics: the episode worker service. DDS glue around physics::WorkerCatalog,
// physics::WorkQueue and physics::EpisodeWorker: scenes, policies and trajectories arrive by
// reference (transient-local topics), requests addressed to this worker are split into one
// work item per candidate and queued fairly across learners, --slots threads run them, and
// each result goes back on imp/episode/result as soon as its episode ends. Status on
// imp/service/status every 0.5 s, with the request writers matched (the handshake).
#include "imp/common/json_config.hpp"
#include "imp/dds/endpoints.hpp"
#include "imp/dds/service_runtime.hpp"
#include "imp/dds/topics.hpp"
#include "imp/generator/trajectory_message.hpp"
#include "imp/physics/episode_worker.hpp"
#include "imp/physics/live_role.hpp"
#include "imp/physics/summary_message.hpp"
#include "imp/physics/work_queue.hpp"

#include <CLI/CLI.hpp>
#include <imp/msg/impPubSubTypes.h>

#include <atomic>
#include <chrono>
#include <iostream>
#include <map>
#include <thread>

namespace {

using Clock = std::chrono::steady_clock;
using namespace imp;

constexpr std::size_t max_candidates_per_request = 256;

physics::WorkItem item_from(const msg::EpisodeRequest& m, const msg::CandidateRequest& c) {
  physics::WorkItem i;
  i.learner_id = m.learner_id();
  i.incarnation = m.incarnation();
  i.batch = m.batch();
  i.scene_hash = m.scene_hash();
  i.trajectory_id = m.trajectory_id();
  i.policy_hash = m.policy_hash();
  i.steps = m.steps();
  i.candidate = c.candidate();
  i.attempt = c.attempt();
  i.weights = c.weights();
  i.received = std::chrono::steady_clock::now();
  return i;
}

msg::EpisodeResult to_message(const physics::WorkResult& r, const std::string& worker_id) {
  msg::EpisodeResult m;
  m.learner_id(r.learner_id);
  m.incarnation(r.incarnation);
  m.batch(r.batch);
  m.worker_id(worker_id);
  m.candidate(r.candidate);
  m.attempt(r.attempt);
  m.status(static_cast<std::int32_t>(r.status));
  m.message(r.message.substr(0, 4096));  // the contract's bound (idl/imp.idl)
  m.value(r.value);
  m.summary(physics::to_message(r.summary));
  m.run_time_s(r.run_time_s);
  m.queue_s(r.queue_s);
  return m;
}

physics::WorkResult refusal(const physics::WorkItem& i, physics::WorkStatus status,
                            std::string why) {
  physics::WorkResult r;
  r.learner_id = i.learner_id;
  r.incarnation = i.incarnation;
  r.batch = i.batch;
  r.candidate = i.candidate;
  r.attempt = i.attempt;
  r.status = status;
  r.message = std::move(why);
  r.value = std::numeric_limits<double>::quiet_NaN();
  r.summary.status = physics::EpisodeStatus::invalid_input;
  r.summary.reason = r.message;
  return r;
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
    using PolicyReader = imp::dds::Reader<msg::PolicyPubSubType, msg::Policy>;
    using TrajectoryReader = imp::dds::Reader<msg::TrajectoryPubSubType, msg::Trajectory>;
    using RequestReader = imp::dds::Reader<msg::EpisodeRequestPubSubType, msg::EpisodeRequest>;
    using ResultWriter = imp::dds::Writer<msg::EpisodeResultPubSubType, msg::EpisodeResult>;
    SceneReader scenes(rt.node(), imp::dds::topic::scene, imp::dds::TopicKind::state);
    PolicyReader policies(rt.node(), imp::dds::topic::policy, imp::dds::TopicKind::state);
    TrajectoryReader trajectories(rt.node(), imp::dds::topic::trajectory, imp::dds::TopicKind::state);
    RequestReader requests(rt.node(), imp::dds::topic::episode_request, imp::dds::TopicKind::stream);
    ResultWriter results(rt.node(), imp::dds::topic::episode_result, imp::dds::TopicKind::stream);

    physics::WorkerCatalog catalog;
    physics::WorkQueue queue;
    std::mutex results_mutex;
    auto send = [&](const physics::WorkResult& r) {
      std::lock_guard<std::mutex> lock(results_mutex);
      if (!results.write(to_message(r, rt.id()))) {
        rt.log().error("could not send the result of {} candidate {}", r.learner_id, r.candidate);
      }
    };
    std::atomic<bool> stop{false};
    std::atomic<std::uint32_t> running{0};
    std::atomic<std::uint64_t> completed{0};

    std::vector<std::thread> threads;
    for (unsigned i = 0; i < slots; ++i) {
      threads.emplace_back([&] {
        physics::EpisodeWorker worker(catalog);
        physics::WorkItem item;
        while (!stop.load()) {
          if (!queue.pop(item, std::chrono::milliseconds(200))) continue;
          ++running;
          const physics::WorkResult result = worker.run(item);
          if (result.status == physics::WorkStatus::bad_request) {
            rt.log().warn("bad request from {} (candidate {}): {}", item.learner_id,
                          item.candidate, result.message);
          }
          send(result);
          --running;
          ++completed;
        }
      });
    }

    std::map<std::string, std::uint64_t> incarnations;  // newest seen per learner id
    auto last_status = Clock::now() - std::chrono::seconds(1);
    std::vector<std::string> announced;
    auto ready = [&](const physics::WorkItem& i) { return catalog.missing(i).empty(); };
    while (!rt.stopping()) {
      for (const auto& s : scenes.take()) {
        const std::string why = catalog.add_scene(s.scene_hash(), s.json());
        if (!why.empty()) rt.log().error("rejected scene: {}", why);
      }
      for (const auto& p : policies.take()) {
        const std::string why = catalog.add_policy(p.policy_hash(), p.json());
        if (!why.empty()) rt.log().error("rejected policy: {}", why);
      }
      for (const auto& t : trajectories.take()) {
        if (!t.error().empty()) continue;
        try {
          catalog.add_trajectory(t.trajectory_id(), gen::from_message(t));
        } catch (const std::invalid_argument& e) {
          rt.log().error("rejected trajectory {}: {}", t.trajectory_id(), e.what());
        }
      }
      for (const auto& m : requests.wait_take(std::chrono::milliseconds(20))) {
        if (m.worker_id() != rt.id()) continue;
        auto& newest = incarnations[m.learner_id()];
        if (m.incarnation() < newest) continue;  // a dead incarnation's late request
        if (m.incarnation() > newest) {
          if (newest != 0) {
            const std::size_t n = queue.drop_learner(m.learner_id(), m.incarnation());
            rt.log().info("learner {} restarted: dropped {} item(s) of its old run",
                          m.learner_id(), n);
          }
          newest = m.incarnation();
        }
        rt.log().debug("request {}/{} from {}: {} candidate(s)", m.incarnation(), m.batch(),
                       m.learner_id(), m.candidates().size());
        std::size_t index = 0;
        for (const auto& c : m.candidates()) {
          physics::WorkItem item = item_from(m, c);
          if (++index > max_candidates_per_request) {
            send(refusal(item, physics::WorkStatus::bad_request,
                         "more than " + std::to_string(max_candidates_per_request) +
                             " candidates in one request"));
            continue;
          }
          const bool is_ready = ready(item);
          if (!queue.push(item, is_ready)) {
            send(refusal(item, physics::WorkStatus::not_ready, "worker queue full"));
          }
        }
      }
      for (const auto& item : queue.recheck(ready)) {
        send(refusal(item, physics::WorkStatus::not_ready, catalog.missing(item)));
      }
      // A newly matched learner is told at once (the handshake), not at the next tick.
      auto matched = requests.matched_writers();
      if (Clock::now() - last_status >= std::chrono::milliseconds(500) || matched != announced) {
        const auto in_flight = static_cast<std::uint32_t>(queue.size() + running.load());
        rt.publish_status(in_flight ? "busy" : "idle", slots, in_flight, completed.load(), matched);
        announced = std::move(matched);
        last_status = Clock::now();
      }
    }
    // Announce the stop with the real slot count first: learners hand this worker's queued
    // work to others at once (a hand-over, not a loss); running episodes still finish.
    rt.publish_status("stopping", slots, static_cast<std::uint32_t>(queue.size() + running.load()),
                      completed.load(), requests.matched_writers());
    rt.log().info("stopping: finishing {} running episode(s), {} queued handed back",
                  running.load(), queue.size());
    stop.store(true);
    queue.wake_all();
    for (auto& t : threads) t.join();
    results.wait_acknowledged(std::chrono::milliseconds(500));
    return 0;
  } catch (const imp::config::ConfigError& e) {
    std::cerr << "imp-physics: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "imp-physics: " << e.what() << "\n";
    return 1;
  }
}
