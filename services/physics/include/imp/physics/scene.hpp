#pragma once
// The scene: an immutable description of the physical model (arms, actuation, partner,
// gravity, timing). Built once from a scene file; an episode is a function of the scene and
// the driven signals (STYLE.md: fixed parameters apart from changing state).
//
// Frames and units: SI (m, kg, s, rad, N, N m). World z is up. An arm stands on a static
// pedestal (the paper's S0); its links point along the link's local +z, so at q = 0 the arm
// points straight up. Hinge axes are in the link frame (default +y: the arm moves in the
// world x-z plane and positive q tips the link towards +x when the base yaw is 0).

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace imp::physics {

enum class ActuationMode {
  none,            ///< passive joint: only gravity, the partner and the limits act
  torque_pid,      ///< tau = kp e + ki int(e) + kd de/dt, clamped to torque_limit
  velocity_motor,  ///< the paper's: PID output is a target velocity for a motor with max impulse
};

/// Per-joint controller parameters. The learner overrides kp, ki, kd and max_impulse of the
/// learner arm's joints (see Impedance); the rest are fixed by the scene.
struct JointActuation {
  ActuationMode mode = ActuationMode::torque_pid;
  double kp = 0.0;  ///< torque_pid: N m/rad; velocity_motor: 1/s (rad/s per rad of error)
  double ki = 0.0;  ///< torque_pid: N m/(rad s); velocity_motor: 1/s^2
  double kd = 0.0;  ///< torque_pid: N m s/rad; velocity_motor: dimensionless
  double torque_limit = 500.0;   ///< N m, torque_pid output bound
  double max_impulse = 1.0;      ///< N m s per physics step, velocity_motor bound (Bullet's)
  double velocity_limit = 10.0;  ///< rad/s, velocity_motor target bound
};

struct JointSpec {
  std::string name;
  Eigen::Vector3d axis{0.0, 1.0, 0.0};  ///< unit vector in the link frame
  double lower = -1.5707963267948966;   ///< rad
  double upper = 1.5707963267948966;    ///< rad
  double initial = 0.0;                 ///< rad, angle at the start of every episode
  double damping = 0.0;                 ///< N m s/rad, viscous friction in the joint
  JointActuation actuation;
};

struct LinkSpec {
  std::string name;
  double length = 6.0;  ///< m, along the link's z axis
  double mass = 1.0;    ///< kg, uniform box
  double width = 0.2;   ///< m, square cross-section (sets the inertia; links never collide)
};

enum class ArmRole {
  learner,  ///< its impedance is what an episode evaluates; it owns the interaction port
  teacher   ///< driven along the trajectory with the scene's gains (configuration 3)
};

enum class TargetSource {
  trajectory,  ///< follows the sampled trajectory's joint targets
  initial      ///< holds its initial angles
};

struct ArmSpec {
  std::string name;
  ArmRole role = ArmRole::learner;
  TargetSource targets = TargetSource::trajectory;
  Eigen::Vector3d base_position{0.0, 0.0, 0.0};  ///< m, foot of the pedestal, world frame
  double base_yaw = 0.0;                         ///< rad, rotation of the arm about world z
  double base_height = 3.0;                      ///< m, pedestal S0: first joint at this height
  std::vector<LinkSpec> links;                   ///< L0, L1, L2 ... (one joint per link)
  std::vector<JointSpec> joints;                 ///< J0 joins S0-L0, J1 joins L0-L1, ...
};

enum class PartnerType {
  none,
  spring_to_path,  ///< spring from the learner's end effector to a body on the sampled path
  force,           ///< the sampled force acts at the learner's end effector
  arm_coupling     ///< spring between the end effectors of the teacher and the learner
};

/// spring_to_path only: a partner with its own mass (a human arm is not a kinematic source).
/// The interaction spring then ends on this point mass, which the path drives through its own
/// spring and damper (rest length 0); no gravity acts on it. mass 0: no body, the spring ends
/// on the path itself.
struct PartnerBody {
  double mass = 0.0;       ///< kg
  double stiffness = 0.0;  ///< N/m, body to path
  double damping = 0.0;    ///< N s/m, body to path
};

/// A time (s) given as a number (lo == hi) or a range [lo, hi] that a seed draws from.
struct DrawnTime {
  double lo = 0.0;
  double hi = 0.0;
};

enum class SpringModulationKind {
  constant,  ///< the spring's stiffness and damping throughout (the default)
  steps,     ///< factors that take over at given times
  ramp       ///< a ramp of the factors from 1 to their end values, then held
};

/// Spring partners only: the coupling spring's stiffness and damping change during the episode
/// (a partner that stiffens or relaxes: the matched kp moves, kp* = J w^2 - k L^2). Both are
/// factors of PartnerSpec's stiffness and damping, 1 before the first change; what a seed
/// draws (the ranges of `times`, `start_time`, `duration`) is drawn once per episode runner,
/// so an episode is a function of the scene alone (resolved by physics::SpringSchedule).
struct SpringModulation {
  SpringModulationKind kind = SpringModulationKind::constant;
  std::vector<DrawnTime> times;           ///< steps: when factor i takes over (non-decreasing)
  std::vector<double> stiffness_factors;  ///< steps: one per time (all 1 when not given)
  std::vector<double> damping_factors;    ///< steps: one per time (all 1 when not given)
  DrawnTime start_time{0.0, 0.0};         ///< ramp: when it starts
  DrawnTime duration{1.0, 1.0};           ///< ramp: how long it lasts (> 0)
  double stiffness_factor = 1.0;          ///< ramp: the end factor
  double damping_factor = 1.0;            ///< ramp: the end factor
  bool cosine = false;                    ///< ramp: (1 - cos(pi u)) / 2 instead of linear u
  std::uint64_t seed = 1;                 ///< draws the ranges, in the order listed
};

struct PartnerSpec {
  PartnerType type = PartnerType::none;
  double stiffness = 0.0;    ///< N/m, interaction spring
  double damping = 0.0;      ///< N s/m, interaction spring
  double rest_length = 0.0;  ///< m
  PartnerBody body;          ///< spring_to_path: mass > 0 puts a body between spring and path
  SpringModulation modulation;  ///< spring partners: stiffness and damping in time
};

struct Timing {
  double control_period = 1.0 / 60.0;  ///< s, one control step (targets and impedance update)
  std::size_t steps = 360;             ///< control steps per episode (one lemniscate revolution)
  std::size_t substeps = 4;            ///< physics steps per control step (joint servo rate)
  double physics_dt() const { return control_period / static_cast<double>(substeps); }
};

struct Scene {
  std::string name = "paper-arm";
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};  ///< m/s^2
  Timing timing;
  std::vector<ArmSpec> arms;  ///< exactly one learner; at most one teacher
  PartnerSpec partner;

  std::size_t learner_index() const;
  const ArmSpec& learner() const { return arms[learner_index()]; }
  /// Index of the teacher arm, or arms.size() if there is none.
  std::size_t teacher_index() const;
};

/// The paper's arm (Fig. 8-9): pedestal 3 m, links 6, 6, 3 m of 1 kg, joints +-pi/2, with the
/// project's default torque-PID gains; no partner.
ArmSpec paper_arm();
Scene default_scene();

const char* to_string(ActuationMode mode);
const char* to_string(PartnerType type);

}  // namespace imp::physics
