#include "bench_common.hpp"

#include "imp/generator/trajectory_spec.hpp"
#include "imp/physics/episode_io.hpp"
#include "imp/physics/scene_file.hpp"

#include <limits>

namespace bench {

Inputs load_paper_config1(const std::string& root) {
  Inputs in;
  in.scene = imp::physics::load_scene(root + "/deploy/scenes/paper-config1.json");
  const imp::gen::TrajectorySpec spec =
      imp::gen::load_trajectory_spec(root + "/deploy/trajectories/paper-config1.json");
  in.trajectory = imp::gen::sample_trajectory(spec, imp::physics::sampling_context(in.scene));
  return in;
}

std::vector<Pid> learner_pids(const imp::physics::Scene& scene) {
  std::vector<Pid> pids;
  for (const imp::physics::JointSpec& j : scene.learner().joints) {
    pids.push_back({j.actuation.kp, j.actuation.ki, j.actuation.kd, j.actuation.torque_limit});
  }
  return pids;
}

Diff compare(const std::vector<double>& a, const std::vector<double>& b) {
  Diff d;
  if (a.size() != b.size() || a.empty()) {
    d.rms = d.max = std::numeric_limits<double>::infinity();
    return d;
  }
  double sq = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double e = std::fabs(a[i] - b[i]);
    sq += e * e;
    d.max = std::max(d.max, e);
  }
  d.rms = std::sqrt(sq / static_cast<double>(a.size()));
  return d;
}

}  // namespace bench
