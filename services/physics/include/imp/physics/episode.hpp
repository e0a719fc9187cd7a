#pragma once
// The episode runner: (scene, sampled trajectory, impedance) -> per-step record and summary.
//
// Timing: the episode has scene.timing.steps control steps of control_period seconds, each
// made of `substeps` physics steps. Joint targets and the impedance change at control steps;
// the joint servos (PID) run at every physics step and follow the target's tangent
// (q_target + qd_target * time into the step: a first-order hold); the partner's path or force is
// interpolated linearly between the trajectory's samples. Row k of the record describes the
// state at the end of control step k (time (k+1) * control_period).
//
// Deterministic: the world is reset exactly before every episode, so the same inputs give
// bit-identical records whatever ran before in the process. Errors in the inputs or a
// diverging state end the episode with a status and a reason; nothing throws for them.

#include "imp/generator/sampled_trajectory.hpp"
#include "imp/physics/impedance.hpp"
#include "imp/physics/physics_world.hpp"
#include "imp/physics/scene.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace imp::physics {

enum class EpisodeStatus {
  ok,
  invalid_input,  ///< trajectory or impedance does not fit the scene; nothing was simulated
  diverged        ///< the state became non-finite or left physical bounds
};
const char* to_string(EpisodeStatus status);

/// One control step, all arms' joints concatenated in scene order (see EpisodeRecord::joint_names).
struct StepRecord {
  double time = 0.0;                ///< s, end of the step
  std::vector<double> q_target;     ///< rad, the target at `time` (errors are q_target - q)
  std::vector<double> q;            ///< rad
  std::vector<double> qd;           ///< rad/s
  std::vector<double> torque;       ///< N m, joint torque of the step's last physics step
  Eigen::Vector3d interaction_force = Eigen::Vector3d::Zero();  ///< N, on the learner's EE
  double spring_elongation = 0.0;   ///< m, interaction spring
  double spring_energy = 0.0;       ///< J, 0.5 k elongation^2 of the interaction spring
  double joint_spring_energy = 0.0; ///< J, sum over learner joints of 0.5 kp e^2
  double power = 0.0;               ///< W, mean power the partner delivered to the arm
  double energy_transferred = 0.0;  ///< J, integral of the power since the start
};

struct EpisodeRecord {
  std::vector<std::string> joint_names;  ///< "<arm>.<joint>"
  std::vector<StepRecord> steps;
};

struct EpisodeSummary {
  EpisodeStatus status = EpisodeStatus::ok;
  std::string reason;              ///< why the status is not ok
  std::size_t steps_completed = 0;
  double mean_spring_energy = 0.0;        ///< J
  double mean_joint_spring_energy = 0.0;  ///< J
  double mean_elastic_energy = 0.0;       ///< J, their sum: the paper's "average elastic energy"
  std::vector<double> tracking_rmse;      ///< rad, per learner joint
  double energy_transferred = 0.0;        ///< J, net work of the partner on the learner arm
  double peak_torque = 0.0;               ///< N m, largest |torque| of a learner joint
  std::size_t limit_hits = 0;             ///< control steps in which a learner joint hit a limit
};

struct EpisodeResult {
  EpisodeSummary summary;
  EpisodeRecord record;  ///< empty unless EpisodeOptions::record
  bool stopped = false;  ///< EpisodeOptions::keep_going said no: the summary is partial
};

/// What a per-step callback sees: the learner arm at the start of a control step.
struct StepObservation {
  std::size_t step = 0;
  double time = 0.0;                 ///< s
  const std::vector<double>* q_target = nullptr;  ///< rad, learner joints
  const std::vector<double>* q = nullptr;         ///< rad
  const std::vector<double>* qd = nullptr;        ///< rad/s
  Eigen::Vector3d interaction_force = Eigen::Vector3d::Zero();  ///< N
  double spring_energy = 0.0;        ///< J
  /// J, the partner's work on the arm since the episode started (online learners read
  /// per-window energies from it)
  double energy_transferred = 0.0;
};

/// Called before every control step; may change the impedance for that step (state-dependent
/// impedance). An impedance that fails check_impedance ends the episode as invalid_input.
using ImpedanceCallback = std::function<void(const StepObservation&, Impedance&)>;

struct EpisodeOptions {
  bool record = true;
  ImpedanceCallback on_step;
  /// Asked every 32 control steps: false stops the episode there (EpisodeResult::stopped), as a
  /// worker does for a speculation found moot while it runs. The next run() starts from a reset
  /// world, as after a diverged episode.
  std::function<bool()> keep_going;
};

/// The coupling spring's factors as functions of time (scene key partner.spring_modulation),
/// resolved for the modulation's seed: the drawn times are fixed at construction, so every
/// episode of a runner sees the same schedule. Factors are 1 before the first change;
/// right-continuous at a step (at a step's time the new factor holds).
class SpringSchedule {
 public:
  struct Factors {
    double stiffness = 1.0;
    double damping = 1.0;
  };
  /// Throws std::invalid_argument for a modulation the scene file would refuse.
  explicit SpringSchedule(const SpringModulation& modulation);
  bool constant() const { return kind_ == SpringModulationKind::constant; }
  Factors at(double time) const;
  /// steps: the drawn times; ramp: its drawn start and end.
  const std::vector<double>& change_times() const { return times_; }

 private:
  SpringModulationKind kind_;
  std::vector<double> times_;
  std::vector<Factors> factors_;  ///< steps: after each time; ramp: the end factors
  bool cosine_ = false;
};

/// Why `t` does not fit `scene` (its timing, the driven arm's joints, the partner the scene
/// needs), or an empty string. The episode checks it first; a learner checks it before it
/// starts a run, so that a mismatch is a usage error, not a run of failed episodes.
std::string check_trajectory(const Scene& scene, const gen::SampledTrajectory& t);

/// Runs episodes of one scene; keeps its Bullet world between episodes (an exact reset is
/// 500x cheaper than building a world). Not thread-safe: one runner per thread.
class EpisodeRunner {
 public:
  explicit EpisodeRunner(Scene scene);
  EpisodeResult run(const gen::SampledTrajectory& trajectory, const Impedance& impedance,
                    const EpisodeOptions& options = {});
  const Scene& scene() const { return scene_; }

 private:
  Scene scene_;
  std::unique_ptr<PhysicsWorld> world_;
  SpringSchedule spring_schedule_;
};

}  // namespace imp::physics
