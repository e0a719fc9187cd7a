#include "imp/learner/learning_run.hpp"

#include "imp/learner/run_files.hpp"
#include "imp/common/regular_file.hpp"
#include "imp/physics/episode_io.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <limits>
#include <map>
#include <set>
#include <fstream>
#include <stdexcept>

namespace imp::learn {
namespace {

using Clock = std::chrono::steady_clock;

// errno after a failed fwrite/fflush names the cause (e.g. "No space left on device").
std::runtime_error cannot_write(const std::string& path) {
  return std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
}

double seconds_between(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double>(to - from).count();
}

double seconds_since(Clock::time_point t) { return seconds_between(t, Clock::now()); }

nlohmann::json impedance_json(const physics::Impedance& imp) {
  nlohmann::json j = {{"kp", nlohmann::json::array()}, {"ki", nlohmann::json::array()},
                      {"kd", nlohmann::json::array()}, {"max_impulse", nlohmann::json::array()}};
  for (const auto& joint : imp.joints) {
    j["kp"].push_back(joint.kp);
    j["ki"].push_back(joint.ki);
    j["kd"].push_back(joint.kd);
    j["max_impulse"].push_back(joint.max_impulse);
  }
  return j;
}

// evaluations.csv, appended a row per result and flushed at most every `flush_interval` (a
// write per row was a system call per episode) and whenever its size is asked for: its byte
// size is what a checkpoint records, so that a resumed run can cut off rows written after
// the checkpoint (rows still buffered when the process dies are after it, so nothing a
// resume needs is lost).
class EvaluationLog {
 public:
  EvaluationLog(const std::string& path, const ExperimentSetup& setup, bool resume,
                long resume_bytes)
      : path_(path) {
    if (resume) {
      if (::truncate(path.c_str(), resume_bytes) != 0) {
        throw std::runtime_error("cannot truncate " + path + " to its checkpoint");
      }
      file_ = std::fopen(path.c_str(), "ab");
    } else {
      file_ = std::fopen(path.c_str(), "wb");
    }
    if (!file_) throw std::runtime_error("cannot open " + path);
    // Rows leave at flush() anyway (every flush_interval): a larger buffer only saves the
    // write system calls a 4 KiB one made every ~16 rows in between.
    std::setvbuf(file_, nullptr, _IOFBF, 1 << 16);
    if (!resume) write_header(setup);
  }
  ~EvaluationLog() {
    if (file_) std::fclose(file_);
  }
  EvaluationLog(const EvaluationLog&) = delete;
  EvaluationLog& operator=(const EvaluationLog&) = delete;

  /// `committed`: the optimizer used this value (0: a discarded speculation).
  void append(std::size_t evaluation, const EvaluationResult& r, double best,
              const physics::Impedance& imp, const Policy& policy, bool committed) {
    const physics::EpisodeSummary& s = r.summary;
    double rmse = 0.0;
    for (double e : s.tracking_rmse) rmse += e;
    if (!s.tracking_rmse.empty()) rmse /= static_cast<double>(s.tracking_rmse.size());
    // Built in one buffer kept between rows: a string stream and a string per number were
    // most of a row's cost (and a row is written per episode).
    row_.clear();
    add(evaluation);
    add(r.id);
    add(r.value);
    row_ += to_string(s.status);
    row_ += ',';
    add(s.mean_elastic_energy);
    add(s.mean_spring_energy);
    add(s.mean_joint_spring_energy);
    add(s.energy_transferred);
    add(rmse);
    add(s.peak_torque);
    add(s.limit_hits);
    add(best);
    row_ += committed ? '1' : '0';
    for (const OutputMapping& o : policy.spec().outputs) {
      const physics::JointImpedance& j = imp.joints[o.joint];
      const double v = o.param == ImpedanceParam::kp   ? j.kp
                       : o.param == ImpedanceParam::ki ? j.ki
                       : o.param == ImpedanceParam::kd ? j.kd
                                                       : j.max_impulse;
      row_ += ',';
      add(v, false);
    }
    for (double w : r.weights) {
      row_ += ',';
      add(w, false);
    }
    row_ += '\n';
    if (std::fwrite(row_.data(), 1, row_.size(), file_) != row_.size()) {
      throw cannot_write(path_);
    }
  }

  /// Flushes if the last flush is `flush_interval` old. Asked once per turn of the learning
  /// loop (at least every 100 ms), not per row: a clock read per row was a measurable part of
  /// a row's cost.
  void flush_if_due(Clock::time_point now) {
    if (now - last_flush_ >= flush_interval) flush();
  }

  /// Appends `v`, then a comma unless told not to. A double is written as the shortest text
  /// that reads back as the same double (std::to_chars: exact like "%.17g", and several times
  /// cheaper); an integer as it is.
  template <class Number>
  void add(Number v, bool comma = true) {
    char buf[32];
    const auto end = std::to_chars(buf, buf + sizeof buf, v).ptr;
    row_.append(buf, end);
    if (comma) row_ += ',';
  }

  void flush() {
    if (std::fflush(file_) != 0) throw cannot_write(path_);
    last_flush_ = Clock::now();
  }
  /// The file's size, every row written so far on disk.
  long bytes() {
    flush();
    return std::ftell(file_);
  }

 private:
  void write_header(const ExperimentSetup& setup) {
    std::string h =
        // Units end the names (docs/conventions.md); value and best_value are in the
        // objective's unit, the impedance columns in their parameter's.
        "evaluation,id,value,status,mean_elastic_energy_J,mean_spring_energy_J,"
        "mean_joint_spring_energy_J,energy_transferred_J,tracking_rmse_rad,peak_torque_Nm,"
        "limit_hits,best_value,committed";
    const auto& joints = setup.scene().learner().joints;
    for (const OutputMapping& o : setup.policy().spec().outputs) {
      h += std::string(",") + to_string(o.param) + "." + joints[o.joint].name;
    }
    for (std::size_t i = 0; i < setup.policy().weight_count(); ++i) h += ",w" + std::to_string(i);
    h += '\n';
    if (std::fwrite(h.data(), 1, h.size(), file_) != h.size() || std::fflush(file_) != 0) {
      throw cannot_write(path_);
    }
  }

  static constexpr std::chrono::milliseconds flush_interval{200};
  std::string path_;
  std::string row_;  ///< the row being built (its capacity kept between rows)
  std::FILE* file_ = nullptr;
  Clock::time_point last_flush_ = Clock::now();
};

struct Best {
  bool known = false;
  double value = 0.0;
  std::size_t evaluation = 0;
  std::vector<double> weights;
  nlohmann::json summary;

  nlohmann::json to_json(const ExperimentSetup& setup) const {
    if (!known) return nullptr;
    return {{"value", value},
            {"evaluation", evaluation},
            {"weights", weights},
            {"impedance",
             impedance_json(setup.policy().impedance(weights, setup.base_impedance()))},
            {"state_dependent", setup.policy().state_dependent()},
            {"summary", summary}};
  }
};

struct Checkpoint {
  Best best;
  long csv_bytes = 0;
  double elapsed_s = 0.0;
};

// checkpoint.json is outside input when a run is resumed (a user may edit or corrupt it):
// read through the bounded JSON reader and checked against the problem before anything is
// restored; every error names the file and the field.
Checkpoint read_checkpoint(const std::string& path, const std::string& csv_path,
                           const ExperimentSetup& setup, Optimizer& optimizer) {
  const nlohmann::json doc = config::load_json_file(path);
  const config::Node cp(doc, path);
  cp.expect_keys({"optimizer", "best", "evaluations_csv_bytes", "elapsed_s"});
  Checkpoint out;
  const config::Node state = cp.at("optimizer");
  if (!state.is_object()) state.fail("an object (the optimizer's saved state)");
  try {
    optimizer.restore(state.json());
  } catch (const nlohmann::json::exception& e) {
    state.fail_message("not a saved state of this optimizer: " +
                       config::library_message(e.what()));
  } catch (const std::exception& e) {
    // The optimizer's refusal (invalid_argument), or a size its own checks missed
    // (out_of_range from an at()): a bad file either way, not a failure of the run.
    state.fail_message(e.what());
  }
  const std::size_t evaluations = optimizer.progress().evaluations;
  if (evaluations > setup.spec().budget) {
    state.fail_message("holds " + std::to_string(evaluations) + " evaluations, more than the " +
                       "budget " + std::to_string(setup.spec().budget));
  }

  const config::Node b = cp.at("best");
  if (!b.json().is_null()) {
    if (!b.is_object()) b.fail("an object or null");
    out.best.known = true;
    out.best.value = b.at("value").as_number();
    out.best.evaluation = static_cast<std::size_t>(
        b.integer_in("evaluation", 1, static_cast<long long>(std::max<std::size_t>(evaluations, 1))));
    out.best.weights = b.at("weights").as_numbers(setup.policy().weight_count());
    const double bound = setup.spec().policy.weight_bound;
    for (std::size_t i = 0; i < out.best.weights.size(); ++i) {
      if (std::fabs(out.best.weights[i]) > bound) {
        b.at("weights")[i].fail("a weight in [-weight_bound, weight_bound]");
      }
    }
    const config::Node summary = b.at("summary");
    if (!summary.is_object()) summary.fail("an object");
    out.best.summary = summary.json();
  }

  // The byte count cuts evaluations.csv back to the checkpoint: it must lie inside the file
  // that is there (1e12 extended it to 1 TB).
  struct stat st {};
  const long long csv_size = ::stat(csv_path.c_str(), &st) == 0 && S_ISREG(st.st_mode)
                                 ? static_cast<long long>(st.st_size)
                                 : -1;
  if (csv_size < 0) {
    throw config::ConfigError(csv_path + ": missing or not a regular file (needed to resume " +
                              path + ")");
  }
  out.csv_bytes = static_cast<long>(cp.integer_in("evaluations_csv_bytes", 1, csv_size));
  out.elapsed_s = cp.number_in("elapsed_s", 0.0, 1e9);
  return out;
}

}  // namespace

LearnResult learn(ExperimentSetup& setup, Evaluator& evaluator, const LearnOptions& options) {
  const std::string dir = options.run_dir;
  const std::string checkpoint_path = dir + "/checkpoint.json";
  auto optimizer = make_optimizer(setup.spec().algorithm, setup.optimizer_settings());

  Best best;
  double elapsed_before = 0.0;
  long csv_bytes = 0;
  bool resumed = false;
  if (options.resume && files::not_regular_reason(checkpoint_path) != "missing") {
    const Checkpoint cp = read_checkpoint(checkpoint_path, dir + "/evaluations.csv", setup,
                                          *optimizer);
    best = cp.best;
    csv_bytes = cp.csv_bytes;
    elapsed_before = cp.elapsed_s;
    resumed = true;
  }
  EvaluationLog log(dir + "/evaluations.csv", setup, resumed, csv_bytes);

  const auto start = Clock::now();
  auto last_progress = start;
  auto last_checkpoint = start;
  // Rates count committed evaluations only (a discarded speculation is wasted work, not
  // progress).
  const std::size_t committed_before = optimizer->progress().evaluations;
  auto committed_here = [&] { return optimizer->progress().evaluations - committed_before; };
  // Results whose commit may still be pending: a speculative optimizer can commit the best
  // candidate while it handles a later result, so the best is looked up here by its weights.
  std::deque<EvaluationResult> recent;
  constexpr std::size_t recent_limit = 4096;
  struct Row {
    std::size_t evaluation;
    EvaluationResult result;
    double best;
  };
  std::map<std::uint64_t, Row> unresolved;        // told, fate not known yet
  std::set<std::uint64_t> discarded_untold;        // discarded before their value came
  std::map<std::uint64_t, std::vector<double>> moot;  // answered moot, not yet discarded
  // The row's impedance columns: every one is a mapped output, so each row overwrites them all.
  physics::Impedance row_impedance = setup.base_impedance();
  auto append_row = [&](std::size_t evaluation, const EvaluationResult& r, double best_value,
                        bool committed) {
    setup.policy().write_impedance(r.weights, row_impedance);
    log.append(evaluation, r, best_value, row_impedance, setup.policy(), committed);
  };
  auto write_row = [&](const Row& row, bool committed) {
    append_row(row.evaluation, row.result, row.best, committed);
  };
  const std::size_t budget = setup.spec().budget;

  nlohmann::json written_best;  // what best.json holds (null: not written by this process)
  std::size_t results_seen = 0;           // values told so far
  std::size_t results_at_checkpoint = 0;  // results_seen when the last checkpoint was written
  auto checkpoint = [&] {
    nlohmann::json best_json = best.to_json(setup);  // null while no best is known
    // On one line: the state is for the learner to read back. Indented it was twice the size
    // (88 against 45 KB for CMA-ES of population 96) and its text took 570 against 215 us to
    // build, every second: a checkpoint was a tenth of a busy learner's CPU.
    const nlohmann::json state = {{"optimizer", optimizer->save()},
                                  {"best", best_json},
                                  {"evaluations_csv_bytes", log.bytes()},
                                  {"elapsed_s", elapsed_before + seconds_since(start)}};
    write_file_atomically(checkpoint_path, state.dump() + "\n");
    // best.json changes only with the best; rewritten (and fsync'd) every second it was a
    // tenth of a busy learner's main-thread CPU.
    if (best.known && best_json != written_best) {
      write_json_atomically(dir + "/best.json", best_json);
      written_best = std::move(best_json);
    }
    last_checkpoint = Clock::now();
    results_at_checkpoint = results_seen;
  };
  std::size_t in_flight = 0;
  auto report = [&] {
    const OptimizerProgress p = optimizer->progress();
    const double rate = static_cast<double>(committed_here()) / std::max(seconds_since(start), 1e-9);
    if (options.on_progress) options.on_progress(p, rate, in_flight);
    last_progress = Clock::now();
    if (!options.progress) return;
    const double eta = rate > 0 ? static_cast<double>(budget - std::min(budget, p.evaluations)) / rate : 0.0;
    char line[256];
    std::snprintf(line, sizeof line,
                  "%zu/%zu evaluations, %.1f/s, best %.6g, current %.6g, step %.3g, "
                  "restarts %zu, about %.0f s left",
                  p.evaluations, budget, rate, p.evaluations ? p.best_value : 0.0,
                  p.current_value, p.step_size, p.restarts, eta);
    options.progress(line);
  };

  bool interrupted = false;
  const bool valid_before = best.known;  // a resumed run that had a valid result
  std::size_t valid_results = 0;
  std::string first_failure;
  bool gave_up = false;
  // Results are told in the order their candidates were asked, as the in-process evaluator
  // returns them, whatever order workers answer in (a re-sent candidate, two workers): the
  // optimizer's state, every row's evaluation number and best-so-far, and the best's
  // evaluation are then those of the embedded run. An answer that comes before an earlier
  // candidate's waits here; the optimizer could not use it before that one anyway (a
  // speculation commits in order, a population once the generation is complete).
  // An optimizer that numbers its own commits (Optimizer::numbers_commits: independent runs,
  // each committing its own candidates in order) is told each value as it arrives: waiting
  // for an earlier ask would hold one run's values behind another's.
  const bool tell_on_arrival = optimizer->numbers_commits();
  std::deque<std::uint64_t> tell_order;                // asked, not told yet, in ask order
  std::map<std::uint64_t, EvaluationResult> waiting;   // answered before an earlier ask
  std::set<std::uint64_t> answered_moot;               // nothing to tell for these
  auto tell = [&](EvaluationResult&& told) {
    ++results_seen;
    if (told.summary.status == physics::EpisodeStatus::ok && std::isfinite(told.value)) {
      ++valid_results;
    } else if (first_failure.empty()) {
      first_failure = to_string(told.summary.status) +
                      (told.summary.reason.empty() ? "" : ": " + told.summary.reason);
    }
    optimizer->tell(told.id, told.value);
    const OptimizerProgress p = optimizer->progress();
    // Where the best changed, for an optimizer that reports commits after later tells
    // (Resolution::evaluation, independent runs); otherwise the count after this tell.
    std::size_t best_evaluation = p.evaluations;
    if (auto settled = optimizer->take_resolved()) {
      // A row is written once the optimizer says whether it used the value (a speculative
      // optimizer may decide only when an earlier candidate's value arrives).
      unresolved.emplace(told.id, Row{p.evaluations, told, p.best_value});
      double reported_best = best.known ? best.value : std::numeric_limits<double>::quiet_NaN();
      for (const Resolution& r : *settled) {
        auto row = unresolved.find(r.id);
        if (row == unresolved.end()) {
          if (!r.committed && !moot.erase(r.id)) discarded_untold.insert(r.id);
          continue;
        }
        if (r.committed && r.evaluation != 0) {
          row->second.evaluation = r.evaluation;
          row->second.best = r.best;
          if (!(r.best == reported_best)) {
            best_evaluation = r.evaluation;
            reported_best = r.best;
          }
        }
        write_row(row->second, r.committed);
        unresolved.erase(row);
      }
      if (discarded_untold.erase(told.id) && unresolved.count(told.id)) {
        write_row(unresolved.at(told.id), false);
        unresolved.erase(told.id);
      }
    } else {
      append_row(p.evaluations, told, p.best_value, true);  // used at once: nothing to hold
    }
    recent.push_back(std::move(told));
    if (recent.size() > recent_limit) recent.pop_front();
    // Only a finite best is a best: an optimizer whose every value was NaN still names a
    // point (-inf), which is no result to report.
    if (p.evaluations > 0 && std::isfinite(optimizer->best_value()) &&
        (!best.known || optimizer->best_value() != best.value)) {
      const std::vector<double> best_x = optimizer->best_x();
      for (auto r = recent.rbegin(); r != recent.rend(); ++r) {
        if (r->weights != best_x) continue;
        best.known = true;
        best.value = optimizer->best_value();
        best.evaluation = best_evaluation;
        best.weights = r->weights;
        best.summary = physics::summary_to_json(r->summary);
        break;
      }
    }
  };
  auto tell_in_order = [&] {
    while (!tell_order.empty()) {
      const std::uint64_t id = tell_order.front();
      if (answered_moot.erase(id)) {
        tell_order.pop_front();
        continue;
      }
      auto it = waiting.find(id);
      if (it == waiting.end()) return;
      tell_order.pop_front();
      EvaluationResult r = std::move(it->second);
      waiting.erase(it);
      tell(std::move(r));
    }
  };

  while (!optimizer->done()) {
    if (options.stop && options.stop->load()) {
      interrupted = true;
      break;
    }
    // While a moot answer waits for its discard, whatever the optimizer would ask belongs to
    // the same chain and would be moot too: asking waits for the commit that ends the chain.
    bool nothing_to_ask = !moot.empty();
    evaluator.set_generation(optimizer->generation_size());
    // What free_slots() says can all be asked before it is asked again (Evaluator): asked
    // before every candidate, it cost a clock read and a walk of the workers each.
    std::size_t free = nothing_to_ask ? 0 : evaluator.free_slots();
    while (free > 0) {
      auto candidate = optimizer->ask();
      if (!candidate) {
        nothing_to_ask = true;
        break;
      }
      if (candidate->speculation.chain != 0) {
        evaluator.submit_speculative(candidate->id, candidate->x, candidate->speculation);
      } else {
        evaluator.submit(candidate->id, candidate->x);
      }
      if (!tell_on_arrival) tell_order.push_back(candidate->id);
      ++in_flight;
      if (--free == 0) free = evaluator.free_slots();
    }
    if (in_flight == 0 && nothing_to_ask && !moot.empty()) {
      // The optimizer waits for a value a worker called moot: the earlier candidate that made
      // it moot did not, in the end, do better here (a worker that lied, or a verification
      // that outvoted it). Evaluated after all, unchained.
      for (auto& [id, weights] : moot) {
        evaluator.submit(id, weights);
        if (!tell_on_arrival) tell_order.push_back(id);
        ++in_flight;
      }
      if (options.progress) {
        options.progress("warning: " + std::to_string(moot.size()) +
                         " candidate(s) answered moot were still needed: sent again");
      }
      moot.clear();
      continue;
    }
    // Nothing to wait for and nothing to ask: the run is over. (With no free slot, e.g. no
    // worker yet, keep waiting: next_result lets a distributed evaluator find workers.)
    if (in_flight == 0 && nothing_to_ask) break;
    auto result = evaluator.next_result(std::chrono::milliseconds(100));
    if (result && result->moot) {
      // Skipped by its worker; the optimizer discards it once the better candidate before it
      // is committed (it may have been already).
      --in_flight;
      if (!tell_on_arrival) answered_moot.insert(result->id);
      if (!discarded_untold.erase(result->id)) moot.emplace(result->id, std::move(result->weights));
    } else if (result) {
      --in_flight;
      const std::uint64_t id = result->id;
      if (tell_on_arrival) {
        tell(std::move(*result));
      } else {
        waiting.emplace(id, std::move(*result));
      }
    }
    tell_in_order();
    if (!valid_before && valid_results == 0 && results_seen >= kStopAfterInvalidResults) {
      gave_up = true;
      break;
    }
    const auto now = Clock::now();
    log.flush_if_due(now);
    // Nothing told since the last checkpoint (no worker yet, or all of them busy with long
    // episodes): nothing new to save, and an idle learner does not write its disk every second.
    if (seconds_between(last_checkpoint, now) >= options.checkpoint_interval_s &&
        results_seen != results_at_checkpoint) {
      checkpoint();
    }
    if (seconds_between(last_progress, now) >= options.progress_interval_s) report();
  }
  // Told values the run ended without using: speculations past the end of the budget (and
  // answers still waiting for an earlier candidate's).
  for (const auto& [id, row] : unresolved) write_row(row, false);
  unresolved.clear();
  if (!waiting.empty()) {
    const OptimizerProgress p = optimizer->progress();
    for (const auto& [id, r] : waiting) write_row(Row{p.evaluations, r, p.best_value}, false);
    waiting.clear();
  }
  checkpoint();
  report();

  LearnResult out;
  out.interrupted = interrupted;
  out.no_valid_evaluation = !interrupted && !valid_before && valid_results == 0;
  out.first_failure = first_failure;
  const char* status = interrupted ? "interrupted"
                       : out.no_valid_evaluation ? "no_valid_evaluation"
                                                 : "completed";
  out.evaluations = optimizer->progress().evaluations;
  out.best_value = optimizer->best_value();
  out.best_weights = optimizer->best_x();
  out.elapsed_s = seconds_since(start);
  out.evaluations_per_s = static_cast<double>(committed_here()) / std::max(out.elapsed_s, 1e-9);
  nlohmann::json summary = {{"experiment", setup.spec().name},
                         {"algorithm", setup.spec().algorithm},
                         {"objective", to_string(setup.spec().objective.kind)},
                         {"status", status},
                         {"stopped_early", gave_up},
                         {"evaluations", out.evaluations},
                         {"budget", budget},
                         {"best_value", out.best_value},
                         {"best", best.to_json(setup)},
                         {"elapsed_s", elapsed_before + out.elapsed_s},
                         {"evaluations_per_s_last_process", out.evaluations_per_s}};
  if (out.no_valid_evaluation) {
    summary["warning"] = "no valid evaluation: every episode failed (first: " + first_failure + ")";
  }
  write_json_atomically(dir + "/summary.json", summary);
  return out;
}

}  // namespace imp::learn
