#include "imp/generator/frequency_modulation.hpp"

#include "imp/common/random.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace imp::gen {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("frequency modulation: " + what);
}

bool positive_finite(double v) { return v > 0.0 && std::isfinite(v); }

/// Draws from the range; a fixed value consumes a draw all the same, so that which draw goes
/// to which quantity does not depend on whether earlier ones were ranges.
double draw(Xoshiro256& rng, const SeededRange& r) {
  const double u = rng.uniform();
  return r.lo == r.hi ? r.lo : r.lo + (r.hi - r.lo) * u;
}

void check_range(const SeededRange& r, bool allow_zero, const char* name) {
  require(std::isfinite(r.lo) && std::isfinite(r.hi) && r.lo <= r.hi,
          std::string(name) + " must be finite with lo <= hi");
  require(allow_zero ? r.lo >= 0.0 : r.lo > 0.0,
          std::string(name) + (allow_zero ? " must be >= 0" : " must be > 0"));
}

}  // namespace

FrequencySchedule::FrequencySchedule(double period, const FrequencyModulation& m) {
  require(positive_finite(period), "period must be positive and finite");
  const double f0 = 1.0 / period;
  knots_.push_back({0.0, f0});
  Xoshiro256 rng(m.seed);
  switch (m.kind) {
    case FrequencyModulationKind::constant: break;
    case FrequencyModulationKind::chirp: {
      require(positive_finite(m.end_period), "end_period must be positive and finite");
      check_range(m.start_time, true, "start_time");
      check_range(m.duration, false, "duration");
      const double start = draw(rng, m.start_time);
      const double duration = draw(rng, m.duration);
      if (start > 0.0) knots_.push_back({start, f0});
      knots_.push_back({start + duration, 1.0 / m.end_period});
      break;
    }
    case FrequencyModulationKind::steps: {
      require(!m.periods.empty(), "steps need at least one period");
      check_range(m.dwell, false, "dwell");
      double t = 0.0;
      double f = f0;
      for (double p : m.periods) {
        require(positive_finite(p), "every period must be positive and finite");
        t += draw(rng, m.dwell);
        knots_.push_back({t, f});
        f = 1.0 / p;
        knots_.push_back({t, f});
      }
      break;
    }
  }
  cycles_at_knot_.assign(knots_.size(), 0.0);
  for (std::size_t i = 1; i < knots_.size(); ++i) {
    const Knot& a = knots_[i - 1];
    const Knot& b = knots_[i];
    cycles_at_knot_[i] = cycles_at_knot_[i - 1] + 0.5 * (a.frequency + b.frequency) * (b.time - a.time);
  }
}

double FrequencySchedule::frequency(double t) const {
  // Right-continuous at a jump: the frequency after the change.
  std::size_t i = 0;
  while (i + 1 < knots_.size() && knots_[i + 1].time <= t) ++i;
  if (i + 1 == knots_.size()) return knots_[i].frequency;
  const Knot& a = knots_[i];
  const Knot& b = knots_[i + 1];
  return a.frequency + (b.frequency - a.frequency) * (t - a.time) / (b.time - a.time);
}

double FrequencySchedule::cycles(double t) const {
  std::size_t i = 0;
  while (i + 1 < knots_.size() && knots_[i + 1].time <= t) ++i;
  const Knot& a = knots_[i];
  const double dt = t - a.time;
  if (i + 1 == knots_.size()) return cycles_at_knot_[i] + a.frequency * dt;
  const Knot& b = knots_[i + 1];
  const double slope = (b.frequency - a.frequency) / (b.time - a.time);
  return cycles_at_knot_[i] + a.frequency * dt + 0.5 * slope * dt * dt;
}

}  // namespace imp::gen
