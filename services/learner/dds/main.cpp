// imp-learner: the learner as a service. Same experiment file and learning loop as
// `imp learn`, with the episodes run by imp-physics workers found over DDS. Publishes
// LearnerProgress; SIGINT/SIGTERM write a checkpoint and stop cleanly.
#include "dds_evaluator.hpp"
#include "imp/common/cpu_scheduling.hpp"
#include "imp/common/teardown_watchdog.hpp"
#include "imp/dds/endpoints.hpp"
#include "imp/dds/service_runtime.hpp"
#include "imp/dds/topics.hpp"
#include "imp/learner/learning_run.hpp"
#include "imp/learner/optimizer.hpp"
#include "imp/learner/run_files.hpp"

#include <CLI/CLI.hpp>
#include <imp/msg/impPubSubTypes.h>

#include <chrono>
#include <fstream>
#include <iostream>
#include <memory>

using namespace imp;

int main(int argc, char** argv) {
  CLI::App app{"imp-learner: learns an impedance policy with episodes on imp-physics workers"};
  imp::dds::ServiceOptions options;
  imp::dds::add_service_options(app, options);
  std::string experiment_file, resume_dir, out_dir;
  std::optional<std::size_t> budget;
  std::optional<std::uint64_t> seed;
  learn::DdsEvaluatorOptions eval_options;
  double checkpoint_interval = 1.0;
  app.add_option("experiment", experiment_file, "Experiment file (JSON)")->check(CLI::ExistingFile);
  app.add_option("--resume", resume_dir, "Continue the run in this directory")
      ->check(CLI::ExistingDirectory);
  app.add_option("--out", out_dir, "Parent directory of the run (default: the experiment's)");
  app.add_option("--budget", budget, "Episodes (overrides the experiment)");
  app.add_option("--seed", seed, "Optimizer seed (overrides the experiment)");
  app.add_option("--deadline", eval_options.dispatch.deadline_s,
                 "Seconds a candidate may go unanswered, beyond its wait behind the episodes "
                 "queued before it, before it is sent to another worker")
      ->check(CLI::PositiveNumber);
  app.add_option("--lost-after", eval_options.dispatch.lost_after_s,
                 "Seconds without status before a worker counts as lost")
      ->check(CLI::PositiveNumber);
  app.add_option("--queue-ahead", eval_options.dispatch.min_ahead,
                 "Fewest candidates queued at each worker beyond its slots (pipelining; more "
                 "when the measured round trip needs it)")
      ->check(CLI::Range(0, 64));
  app.add_option("--refill-batch", eval_options.dispatch.refill_batch,
                 "A simulation worker with work queued beyond its slots is sent more only once "
                 "this many candidates fit: fewer, larger requests and result samples (default "
                 "4; only while episodes take under 10 ms; 1: refill every free place)")
      ->check(CLI::Range(1, 64));
  app.add_option("--speculation-depth", eval_options.dispatch.speculation_depth_factor,
                 "A speculation chain's candidates in flight at most this many times the "
                 "measured chain length (default 2; never fewer than the workers' slots plus "
                 "--queue-ahead each; "
                 "0: as deep as the pipelines)")
      ->check(CLI::Range(0.0, 1000.0));
  app.add_option("--checkpoint-interval", checkpoint_interval, "Seconds between checkpoints")
      ->check(CLI::PositiveNumber);
  std::string cpu_scheduling = "batch";
  app.add_option("--cpu-scheduling", cpu_scheduling,
                 "CPU scheduling class of the learner's threads: 'batch' (default: a middleware "
                 "thread it wakes, or that wakes it, does not preempt the running one, which "
                 "cut its context switches per episode by a third to two fifths, "
                 "docs/services-measurements.md) "
                 "or 'normal' (the Linux default)")
      ->check(CLI::IsMember({"batch", "normal"}));
  bool no_verify_best = false;
  app.add_flag("--no-verify-best", no_verify_best,
               "Commit a new best without having a second worker reproduce it first (by default "
               "it is re-run elsewhere and must agree bit for bit; a third worker decides a "
               "disagreement)");
  if (auto code = imp::dds::parse_service_command_line(app, argc, argv)) return *code;
  eval_options.verify_best = !no_verify_best;
  if (experiment_file.empty() == resume_dir.empty()) {
    std::cerr << "imp-learner: give either an experiment file or --resume RUN_DIR\n";
    return 2;
  }

  learn::ExperimentSpec spec;
  try {
    spec = learn::load_experiment(resume_dir.empty() ? experiment_file
                                                     : resume_dir + "/experiment.json");
    if (budget) spec.budget = *budget;
    if (seed) spec.seed = *seed;
  } catch (const config::ConfigError& e) {
    std::cerr << "imp-learner: " << e.what() << "\n";
    return 2;
  }

  // Before the middleware starts its threads, which inherit the class.
  if (auto refused = imp::set_process_cpu_scheduling(*imp::parse_cpu_scheduling(cpu_scheduling))) {
    std::cerr << "imp-learner: warning: " << *refused << "; running as '"
              << imp::current_cpu_scheduling() << "'\n";
  }

  std::unique_ptr<learn::ExperimentSetup> setup_ptr;
  try {
    setup_ptr = std::make_unique<learn::ExperimentSetup>(spec);
    // The optimizer's parameters are checked before anything starts, as `imp learn` does: a
    // bad one is a usage error (exit 2), not a failure after the trajectory has come.
    learn::make_optimizer(spec.algorithm, setup_ptr->optimizer_settings());
  } catch (const config::ConfigError& e) {
    std::cerr << "imp-learner: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "imp-learner: " << (resume_dir.empty() ? experiment_file : resume_dir + "/experiment.json")
              << ": $.optimizer: " << e.what() << "\n";
    return 2;
  }

  try {
    learn::ExperimentSetup& setup = *setup_ptr;
    imp::dds::ServiceRuntime rt("learner", options);
    std::string run_dir = resume_dir;
    if (run_dir.empty()) {
      run_dir = learn::new_run_directory(out_dir.empty() ? spec.output_dir : out_dir, spec.name);
      learn::write_json_atomically(run_dir + "/experiment.json", learn::experiment_to_json(spec));
    }
    rt.log().info("experiment {} ({}, budget {}) in {}", spec.name, spec.algorithm, spec.budget,
                  run_dir);

    imp::dds::Writer<msg::LearnerProgressPubSubType, msg::LearnerProgress> progress(
        rt.node(), imp::dds::topic::learner_progress, imp::dds::TopicKind::state);
    auto publish = [&](const std::string& state, const learn::OptimizerProgress& p, double rate,
                       std::size_t in_flight, std::size_t workers) {
      msg::LearnerProgress m;
      m.learner_id(rt.id());
      m.experiment(spec.name);
      m.algorithm(spec.algorithm);
      m.state(state);
      m.evaluations(p.evaluations);
      m.budget(spec.budget);
      m.best_value(p.best_value);
      m.evaluations_per_s(rate);
      m.workers(static_cast<std::uint32_t>(workers));
      m.in_flight(static_cast<std::uint32_t>(in_flight));
      m.run_dir(run_dir);
      progress.write(m);
      rt.publish_status(state, 0, static_cast<std::uint32_t>(in_flight), p.evaluations);
    };

    const double episode_s =
        setup.scene().timing.control_period * static_cast<double>(setup.scene().timing.steps);
    eval_options.dispatch.hardware_extra_s = 2.0 * episode_s;  // real time, on hardware
    learn::DdsEvaluator evaluator(rt, setup, eval_options);
    publish("waiting", {}, 0.0, 0, 0);
    evaluator.start();

    learn::LearnOptions lo;
    lo.run_dir = run_dir;
    lo.resume = !resume_dir.empty();
    lo.checkpoint_interval_s = checkpoint_interval;
    lo.progress_interval_s = 0.5;
    lo.stop = rt.stop_flag();
    int ticks = 0;
    lo.on_progress = [&](const learn::OptimizerProgress& p, double rate, std::size_t in_flight) {
      publish("learning", p, rate, in_flight, evaluator.live_workers());
      if (++ticks % 4 == 0) {
        rt.log().info("{}/{} evaluations, {:.1f}/s, best {:.6g}, {} workers, {} in flight",
                      p.evaluations, spec.budget, rate, p.best_value, evaluator.live_workers(),
                      in_flight);
      }
    };
    const learn::LearnResult result = learn::learn(setup, evaluator, lo);
    learn::OptimizerProgress final_p;
    final_p.evaluations = result.evaluations;
    final_p.best_value = result.best_value;
    publish(result.interrupted ? "interrupted" : "completed", final_p, result.evaluations_per_s,
            0, evaluator.live_workers());
    const learn::DispatcherCounters& c = evaluator.counters();
    rt.log().info("{}: {} evaluations, best {:.9g}; sent again: {} lost, {} deadline, {} handed "
                  "over; dropped: {} duplicate, {} unknown, {} unaddressed; results in {}",
                  result.interrupted ? "interrupted" : "completed", result.evaluations,
                  result.best_value, c.resent_lost, c.resent_deadline, c.handed_over,
                  c.dropped_duplicate, c.dropped_unknown, c.dropped_unaddressed, run_dir);
    // The learner's own CPU time per evaluation: its dispatch cost, i.e. how many workers one
    // learner could keep busy (episode time / this).
    const learn::ProcessUsage used = learn::process_usage();  // CPU and wake-ups
    const double cpu_s = used.cpu_s;
    const auto ended = std::chrono::steady_clock::now();
    std::ifstream in(run_dir + "/summary.json");
    nlohmann::json summary = nlohmann::json::parse(in);
    summary["learner_cpu_s"] = cpu_s;
    summary["learner_context_switches"] = used.context_switches;
    summary["learner_cpu_scheduling"] = imp::current_cpu_scheduling();
    summary["learner_cpu_us_per_evaluation"] =
        result.evaluations ? 1e6 * cpu_s / static_cast<double>(result.evaluations) : 0.0;
    // The same from the first request on: without the fixed start-up (participant, discovery
    // and its settling wait, the trajectory), which a short run would otherwise spread over
    // its episodes. Both are reported; the whole-run figures stay the ones compared.
    if (const auto& first = evaluator.first_request(); first.sent) {
      const double committed = result.evaluations_per_s * result.elapsed_s;  // this process's
      const double after_s = std::chrono::duration<double>(ended - first.at).count();
      summary["start_up_s"] = std::max(result.elapsed_s - after_s, 0.0);
      // The same window on the wall clock, which every process of a host shares: a bench
      // running several learners at once adds their episodes over the union of their windows.
      const double ended_unix_s =
          std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
              .count();
      summary["first_request_unix_s"] = ended_unix_s - after_s;
      summary["ended_unix_s"] = ended_unix_s;
      summary["evaluations_per_s_after_first_request"] = after_s > 0 ? committed / after_s : 0.0;
      summary["learner_cpu_us_per_evaluation_after_first_request"] =
          committed > 0 ? 1e6 * (cpu_s - first.usage.cpu_s) / committed : 0.0;
      // Wake-ups are what a learner's CPU per episode is mostly made of
      // (docs/services-measurements.md): counted, they compare across machines where
      // microseconds do not.
      const auto switches =
          static_cast<double>(used.context_switches - first.usage.context_switches);
      summary["learner_context_switches_per_evaluation_after_first_request"] =
          committed > 0 ? switches / committed : 0.0;
    }
    // What batching saved: a population leaves in one request per worker and comes back in
    // few result samples (every message costs both sides thread wake-ups).
    summary["messages"] = {{"requests_sent", evaluator.requests_sent()},
                           {"result_samples", evaluator.result_samples()},
                           {"others_result_samples", evaluator.others_results()},
                           {"results_filtered", evaluator.results_filtered()}};
    // Speculative candidates the workers skipped because an earlier one of their chain did
    // better (they would have been run only to be discarded).
    summary["moot_skipped"] = evaluator.moot_answers();
    summary["moot_notices"] = evaluator.moot_notices();
    summary["sent_again"] = c.resent_lost + c.resent_deadline;
    summary["handed_over"] = c.handed_over;
    // Past the deadline on a worker that still held work and finished episodes meanwhile, or
    // was the only one: waited for, not sent again.
    summary["deadline_kept"] = c.deadline_kept;
    summary["results_dropped"] = {{"duplicate", c.dropped_duplicate},
                                  {"unknown", c.dropped_unknown},
                                  {"unaddressed", c.dropped_unaddressed},
                                  {"wrong_sender", evaluator.senders().refused_results()}};
    summary["statuses_refused"] = evaluator.senders().refused_statuses();
    const learn::VerifierCounters& v = evaluator.verification();
    summary["best_checks"] = {{"episodes", v.checks},
                              {"confirmed", v.confirmed},
                              {"not_reproduced", v.not_reproduced},
                              {"unverified", v.unverified},
                              {"workers_distrusted", v.distrusted},
                              {"results_of_distrusted_workers", c.distrusted_results}};
    std::cout << summary.dump(2) << "\n" << std::flush;
    // The run is complete and written: a middleware teardown that hangs after this (Fast DDS
    // 2.9.1, teardown_watchdog.hpp) must not report the run as failed.
    imp::set_teardown_exit_status(0);
    return 0;
  } catch (const config::ConfigError& e) {
    std::cerr << "imp-learner: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "imp-learner: " << e.what() << "\n";
    return 1;
  }
}
