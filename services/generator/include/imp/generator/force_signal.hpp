#pragma once
// Benchmark force signals for configuration 2 (the paper's "force generated using a benchmark
// test"): standard system-identification test signals, bounded by construction so that
// |F(t)| <= amplitude at every t.

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>

namespace imp::gen {

enum class ForceSignalKind { step, sine, chirp, multisine, prbs };

struct ForceSignalSpec {
  ForceSignalKind kind = ForceSignalKind::sine;
  double amplitude = 5.0;                    ///< N, bound on |F|
  Eigen::Vector3d direction{1.0, 0.0, 0.0};  ///< world frame; normalised when parsed
  double start_time = 0.0;                   ///< s, the signal is 0 before this time
  // sine: frequency; chirp: frequency -> end_frequency over duration (linear sweep);
  // multisine: `components` sines from frequency to end_frequency, Schroeder phases;
  // prbs: +-amplitude, switching decided every `dwell` seconds by a seeded LFSR.
  double frequency = 0.5;      ///< Hz
  double end_frequency = 2.0;  ///< Hz
  double duration = 6.0;       ///< s (chirp sweep length)
  std::size_t components = 5;  ///< multisine
  double dwell = 0.25;         ///< s (prbs)
  std::uint64_t seed = 1;      ///< prbs
};

/// Evaluates the signal. Deterministic; the PRBS is a function of t (no hidden state).
class ForceSignal {
 public:
  explicit ForceSignal(const ForceSignalSpec& spec);
  double scalar(double t) const;  ///< N, in [-amplitude, amplitude]
  Eigen::Vector3d force(double t) const { return scalar(t) * direction_; }
  const ForceSignalSpec& spec() const { return spec_; }

 private:
  ForceSignalSpec spec_;
  Eigen::Vector3d direction_;
};

}  // namespace imp::gen
