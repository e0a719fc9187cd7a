#include "worker_mode.hpp"

#include "imp/arm_bridge/fixed_rate_loop.hpp"
#include "imp/arm_bridge/live_node.hpp"
#include "imp/physics/episode_worker.hpp"
#include "imp/physics/work_queue.hpp"
#include "imp/physics/worker_node.hpp"

#include <atomic>
#include <thread>

namespace imp::arm_bridge {

int run_worker(dds::ServiceRuntime& rt, ArmBridge& bridge, const physics::Scene& arm,
               const HardwareEpisodeOptions& options) {
  constexpr std::uint32_t slots = 1;  // one arm, one episode at a time
  physics::WorkerCatalog catalog;
  physics::WorkQueue queue;
  physics::WorkerNode node(rt, catalog, queue);
  std::atomic<bool> running{false};
  std::atomic<bool> faulted{false};  // a fault is final: the worker withdraws and exits 1
  // The lifecycle as the last cycle left it, for the status word (the bridge is the control
  // thread's alone).
  std::atomic<std::uint8_t> lifecycle{static_cast<std::uint8_t>(bridge.lifecycle())};
  std::atomic<std::uint64_t> completed{0};
  const std::atomic<bool>* stop = rt.stop_flag();

  // The control thread owns the bridge, the loop and the live topics: between episodes it
  // keeps cycling (state published, e-stops taken), during one run_trajectory does.
  std::thread control([&] {
    LiveNode live(rt, bridge, 0.1, false);
    FixedRateLoop loop(bridge.config().control_rate_hz);
    auto on_cycle = [&](const StateSample& s) {
      const double now = loop.now_s();
      live.published(s, now, wall_clock_ns());
      lifecycle = static_cast<std::uint8_t>(s.lifecycle);
      live.take_inputs(now, false);  // an e-stop acts at the next cycle, before anything else
    };
    HardwareEpisodes episodes(bridge, loop, arm, options, stop, on_cycle);
    physics::EpisodeWorker worker(
        catalog, [&](const physics::EpisodeJob& job) { return episodes.run(job); },
        [&](const physics::Scene& scene) { return episodes.check(scene); });
    physics::WorkItem item;
    while (!stop->load()) {
      if (bridge.lifecycle() == Lifecycle::fault) {
        rt.log().error("arm {} in fault ({}): this worker stops; restart it once the arm is "
                       "checked", bridge.config().arm_id, bridge.status().last_error);
        faulted = true;
        break;
      }
      if (!queue.pop(item, std::chrono::milliseconds(0))) {
        episodes.idle_cycle();
        continue;
      }
      running = true;
      const physics::WorkResult result = node.run(worker, item);
      if (result.status == physics::WorkStatus::moot) {
        rt.log().info("candidate {} of {}: moot, not run (an earlier candidate of its chain did "
                      "better)", item.candidate, item.learner_id);
      } else {
        const auto& t = episodes.last_timing();
        rt.log().info("candidate {} of {}: status {}, value {:.6g}{}; homing {:.2f} s, settling "
                      "{:.2f} s, episode {:.2f} s, {} overruns", item.candidate, item.learner_id,
                      static_cast<int>(result.status), result.value,
                      result.message.empty() ? "" : " (" + result.message + ")", t.homing_s,
                      t.settle_s, t.episode_s, t.overruns);
      }
      node.send(result);
      running = false;
      ++completed;
    }
    live.finish(true);  // torque off now, the last status
  });

  while (!rt.stopping() && !faulted.load()) {
    node.poll(std::chrono::milliseconds(20));
    const auto in_flight = static_cast<std::uint32_t>(queue.size() + (running.load() ? 1 : 0));
    const auto l = static_cast<Lifecycle>(lifecycle.load());
    const char* state = (l == Lifecycle::fault || l == Lifecycle::estop) ? to_string(l)
                        : in_flight                                      ? "busy"
                                                                         : "idle";
    node.heartbeat(state, slots, in_flight, completed.load());
  }
  // Learners hand the queued candidates to other workers at once; the running episode stops
  // (torque off within a cycle, as on any SIGINT/SIGTERM) and is answered "retry later".
  node.announce_stopping(slots, static_cast<std::uint32_t>(queue.size()), completed.load());
  rt.log().info("stopping: {} queued candidate(s) handed back", queue.size());
  queue.wake_all();
  control.join();
  if (faulted.load()) {  // answer what is still queued: learners send it elsewhere
    physics::WorkItem left;
    while (queue.pop(left, std::chrono::milliseconds(0))) {
      node.send(physics::refusal(left, physics::WorkStatus::not_ready, "the arm is in fault"));
    }
  }
  node.wait_results_acknowledged(std::chrono::milliseconds(500));
  return faulted.load() ? 1 : 0;
}

}  // namespace imp::arm_bridge
