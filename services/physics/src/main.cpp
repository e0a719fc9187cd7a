// imp-physics: the episode worker service. DDS glue around physics::WorkerCatalog,
// physics::WorkQueue and physics::EpisodeWorker (the DDS side in physics::WorkerNode, which
// imp-arm-bridge --worker shares): scenes, policies and trajectories arrive by
// reference (transient-local topics), requests addressed to this worker are split into one
// work item per candidate and queued fairly across learners, --slots threads run them, and
// a request's answers go back on imp/episode/result together, in one sample, when its last
// episode ends (earlier when the queue is about to run dry). Status on
// imp/service/status every 0.5 s, with the request writers matched (the handshake).
#include "imp/common/json_config.hpp"
#include "imp/common/printable.hpp"
#include "imp/common/teardown_watchdog.hpp"
#include "imp/dds/service_runtime.hpp"
#include "imp/physics/episode_worker.hpp"
#include "imp/physics/live_role.hpp"
#include "imp/physics/work_queue.hpp"
#include "imp/physics/worker_node.hpp"

#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <iostream>
#include <thread>

using namespace imp;

int main(int argc, char** argv) {
  if (imp::physics::is_live_role(argc, argv)) return imp::physics::run_live_role(argc, argv);
  CLI::App app{"imp-physics: episode worker (Bullet arm) serving imp/episode/request"};
  imp::dds::ServiceOptions options;
  imp::dds::add_service_options(app, options);
  unsigned slots = 1;
  app.add_option("--slots", slots, "Episodes run at once (threads; default 1)")->check(CLI::Range(1, 256));
  unsigned idle_spin_us = 200;
  app.add_option("--idle-spin-us", idle_spin_us,
                 "An idle slot polls this long for the next request before it sleeps, which "
                 "saves waking it (default 200; 0: never; off on a single-CPU host; polls that "
                 "keep finding nothing are made only now and then)")
      ->check(CLI::Range(0, 10000));
  if (auto code = imp::dds::parse_service_command_line(app, argc, argv)) return *code;

  try {
    imp::dds::ServiceRuntime rt("physics", options);
    physics::WorkerCatalog catalog;
    physics::WorkQueueLimits limits;
    // With one CPU the poll would only hold up the thread that brings the request.
    if (std::thread::hardware_concurrency() > 1) limits.idle_spin = std::chrono::microseconds(idle_spin_us);
    physics::WorkQueue queue(limits);
    physics::WorkerNode node(rt, catalog, queue, slots);
    auto send = [&](const physics::WorkResult& r) { node.send(r); };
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
          const physics::WorkResult result = node.run(worker, item);
          if (result.status == physics::WorkStatus::bad_request) {
            rt.log().warn("bad request from {} (candidate {}): {}",
                          imp::text::printable(item.learner_id, 256), item.candidate,
                          imp::text::printable(result.message, 4096));
          }
          send(result);
          --running;
          ++completed;
        }
      });
    }

    while (!rt.stopping()) {
      node.poll(std::chrono::milliseconds(20));
      const auto in_flight = static_cast<std::uint32_t>(queue.size() + running.load());
      node.heartbeat(in_flight ? "busy" : "idle", slots, in_flight, completed.load());
    }
    // Announce the stop with the real slot count first: learners hand this worker's queued
    // work to others at once (a hand-over, not a loss); running episodes still finish.
    node.announce_stopping(slots, static_cast<std::uint32_t>(queue.size() + running.load()),
                           completed.load());
    rt.log().info("stopping: finishing {} running episode(s), {} queued handed back; {} "
                  "speculative candidate(s) answered moot since start; {} request(s) for "
                  "other workers reached this one",
                  running.load(), queue.size(), node.moot_skipped(), node.others_requests());
    stop.store(true);
    queue.wake_all();
    for (auto& t : threads) t.join();
    node.wait_results_acknowledged(std::chrono::milliseconds(500));
    imp::set_teardown_exit_status(0);  // stopped cleanly: a hung DDS teardown is no failure
    return 0;
  } catch (const imp::config::ConfigError& e) {
    std::cerr << "imp-physics: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "imp-physics: " << e.what() << "\n";
    return 1;
  }
}
