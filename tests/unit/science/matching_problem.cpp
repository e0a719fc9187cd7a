#include "matching_problem.hpp"

#include "imp/generator/trajectory_spec.hpp"
#include "imp/physics/episode_io.hpp"
#include "imp/physics/impedance.hpp"
#include "imp/physics/scene_file.hpp"

#include <cmath>
#include <complex>
#include <limits>
#include <stdexcept>
#include <variant>

namespace imp::test {
namespace {

const std::string kDeploy = std::string(IMP_SOURCE_DIR) + "/deploy/";

physics::Scene scene_file(const std::string& name) {
  return physics::load_scene(kDeploy + "scenes/" + name + ".json");
}

}  // namespace

MatchingProblem::MatchingProblem(const std::string& scene, const std::string& trajectory,
                                 std::size_t joint)
    : scene_(scene_file(scene)), joint_(joint), runner_(scene_) {
  const gen::TrajectorySpec spec =
      gen::load_trajectory_spec(kDeploy + "trajectories/" + trajectory + ".json");
  const auto* path = std::get_if<gen::LemniscateSpec>(&spec.partner.kind);
  if (path == nullptr) throw std::invalid_argument(trajectory + ": expected a lemniscate partner");
  omega_ = 2.0 * M_PI / path->period;
  trajectory_ = gen::sample_trajectory(spec, physics::sampling_context(scene_));
}

double MatchingProblem::energy(const Gains& g) {
  physics::Impedance imp = physics::scene_impedance(scene_);
  imp.joints.at(joint_).kp = g.kp;
  imp.joints.at(joint_).kd = g.kd;
  physics::EpisodeOptions options;
  options.record = false;
  const physics::EpisodeResult r = runner_.run(trajectory_, imp, options);
  if (r.summary.status != physics::EpisodeStatus::ok) return std::numeric_limits<double>::quiet_NaN();
  return r.summary.energy_transferred;
}

Gains MatchingProblem::analytic() const {
  const physics::ArmSpec& arm = scene_.learner();
  const physics::LinkSpec& link = arm.links.at(0);
  const double L = link.length, m = link.mass, w = link.width;
  const double inertia = m * (L * L / 3.0 + w * w / 12.0);  // uniform box about its end
  const double k = scene_.partner.stiffness, c = scene_.partner.damping;
  // The link points up at q = 0: gravity adds a negative stiffness -m g L/2, which the servo
  // must make up (scene gravity z is -g).
  const double gravity_softening = -m * scene_.gravity.z() * 0.5 * L;
  // The partner's Thevenin impedance at the end effector (force per velocity): the coupling
  // Z_c = c + k/jw alone, or with a body (Z_m = jw m_b tied to the path by Z_b = c_b + k_b/jw)
  // Z_c (Z_m + Z_b) / (Z_m + Z_b + Z_c). The arm matches its conjugate:
  // kd + j (w J - (kp - softening) / w) = L^2 conj(Z_th).
  using C = std::complex<double>;
  const C jw(0.0, omega_);
  C z = c + k / jw;
  const physics::PartnerBody& b = scene_.partner.body;
  if (b.mass > 0.0) {
    const C zb = b.damping + b.stiffness / jw, zm = jw * b.mass;
    z = z * (zm + zb) / (zm + zb + z);
  }
  const C target = std::conj(z) * (L * L);
  Gains g;
  g.kd = target.real() - arm.joints.at(0).damping;
  g.kp = (omega_ * inertia - target.imag()) * omega_ + gravity_softening;
  return g;
}

}  // namespace imp::test
