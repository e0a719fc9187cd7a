#include "imp/generator/lemniscate.hpp"

#include <cmath>
#include <stdexcept>

namespace imp::gen {
namespace {

constexpr double kTwoPi = 6.283185307179586476925286766559;

/// The curve in its own plane for a = 1: (x, y) at parameter s and their derivatives d/ds.
struct PlanePoint {
  double x, y, dx, dy;
};

PlanePoint unit_curve(LemniscateShape shape, double s) {
  const double sn = std::sin(s);
  const double cs = std::cos(s);
  if (shape == LemniscateShape::gerono) {
    // x = cos s, y = sin s cos s = sin(2s)/2.
    return {cs, sn * cs, -sn, cs * cs - sn * sn};
  }
  // Bernoulli: x = cos s / D, y = sin s cos s / D with D = 1 + sin^2 s, D' = 2 sin s cos s.
  const double d = 1.0 + sn * sn;
  const double dd = 2.0 * sn * cs;
  const double num_y = sn * cs;
  const double dnum_y = cs * cs - sn * sn;
  const double d2 = d * d;
  return {cs / d, num_y / d, (-sn * d - cs * dd) / d2, (dnum_y * d - num_y * dd) / d2};
}

}  // namespace

namespace {
double checked_period(double period) {
  if (!(period > 0.0) || !std::isfinite(period)) {
    throw std::invalid_argument("Lemniscate: period must be a positive finite number of seconds");
  }
  return period;
}
}  // namespace

Lemniscate::Lemniscate(const LemniscateSpec& spec)
    : spec_(spec), schedule_(checked_period(spec.period), spec.modulation) {
  if (!(spec.size >= 0.0) || !std::isfinite(spec.size)) {
    throw std::invalid_argument("Lemniscate: size must be a non-negative finite length");
  }
}

bool Lemniscate::constant_rate() const {
  return spec_.modulation.kind == FrequencyModulationKind::constant;
}

double Lemniscate::curve_parameter(double t) const {
  // The stationary partner keeps its original expression, so its samples stay bit-identical.
  if (constant_rate()) return (kTwoPi / spec_.period) * t + spec_.phase;
  return kTwoPi * schedule_.cycles(t) + spec_.phase;
}

Eigen::Vector3d Lemniscate::position(double t) const {
  const double s = curve_parameter(t);
  const PlanePoint p = unit_curve(spec_.shape, s);
  return spec_.centre + spec_.size * (p.x * spec_.axis_u + p.y * spec_.axis_v);
}

Eigen::Vector3d Lemniscate::velocity(double t) const {
  const double ds_dt = constant_rate() ? kTwoPi / spec_.period : kTwoPi * schedule_.frequency(t);
  const double s = curve_parameter(t);
  const PlanePoint p = unit_curve(spec_.shape, s);
  return (spec_.size * ds_dt) * (p.dx * spec_.axis_u + p.dy * spec_.axis_v);
}

}  // namespace imp::gen
