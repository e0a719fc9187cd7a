#pragma once
// A partner whose frequency changes during the episode (non-stationary partners, issue 11
// item 3): the lemniscate's curve parameter advances at a time-varying rate f(t) (Hz),
// s(t) = phase + 2 pi * integral_0^t f. The frequency is piecewise linear in time (a chirp is
// one ramp, steps are jumps), so the integral is exact and position/velocity stay analytic.
//
// Times and rates may be ranges [lo, hi]: the `seed` draws each one uniformly (the project's
// xoshiro256**), so that training and held-out episodes differ in when and how fast the
// partner changes, not in what kind of change it makes.

#include <cstdint>
#include <vector>

namespace imp::gen {

/// A number, or a range that the seed draws from (lo == hi: fixed).
struct SeededRange {
  double lo = 0.0;
  double hi = 0.0;
};

enum class FrequencyModulationKind {
  constant,  ///< 1 / period throughout (the stationary partner)
  chirp,     ///< 1 / period until start_time, linear to 1 / end_period over duration, then held
  steps      ///< 1 / period, then each of `periods` in turn, each change `dwell` after the last
};

struct FrequencyModulation {
  FrequencyModulationKind kind = FrequencyModulationKind::constant;
  double end_period = 1.0;               ///< s, chirp: the period at the end of the sweep
  SeededRange start_time{0.0, 0.0};      ///< s, chirp: when the sweep starts
  SeededRange duration{6.0, 6.0};        ///< s, chirp: how long it lasts (> 0)
  std::vector<double> periods;           ///< s, steps: the periods after the first (> 0 each)
  SeededRange dwell{2.0, 2.0};           ///< s, steps: time between changes (> 0)
  std::uint64_t seed = 1;                ///< draws the ranges; replaced by `imp episode --seed`
};

/// The frequency as a function of time, resolved for one seed: knots (t_i, f_i) joined
/// linearly; two knots at the same time are a jump; constant before the first and after the
/// last knot.
class FrequencySchedule {
 public:
  /// `period`: the partner's period at t = 0 (s, > 0). Throws std::invalid_argument on
  /// values out of range (the spec parser checks them first, with file and path).
  FrequencySchedule(double period, const FrequencyModulation& modulation);

  double frequency(double t) const;  ///< Hz
  double cycles(double t) const;     ///< integral_0^t frequency (revolutions), t >= 0

  struct Knot {
    double time;
    double frequency;
  };
  const std::vector<Knot>& knots() const { return knots_; }

 private:
  std::vector<Knot> knots_;  ///< at least one, the first at t = 0, times non-decreasing
  std::vector<double> cycles_at_knot_;
};

}  // namespace imp::gen
