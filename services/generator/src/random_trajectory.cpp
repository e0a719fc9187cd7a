#include "imp/generator/random_trajectory.hpp"

#include "imp/common/random.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace imp::gen {
namespace {

// --- clamped cubic spline ------------------------------------------------------------------

/// One spline segment in the local parameter b in [0, 1] (t = t_i + b h):
/// y(b) = c0 + c1 b + c2 b^2 + c3 b^3.
struct Cubic {
  double c0, c1, c2, c3;
  double value(double b) const { return c0 + b * (c1 + b * (c2 + b * c3)); }
  double slope(double b) const { return c1 + b * (2.0 * c2 + 3.0 * b * c3); }  ///< dy/db
  double curvature(double b) const { return 2.0 * c2 + 6.0 * b * c3; }         ///< d2y/db2
};

/// The clamped (zero end slopes) cubic spline through y at knots spaced h apart, as one
/// Cubic per interval. Solves for the knot second derivatives M (tridiagonal, diagonally
/// dominant: Thomas algorithm is stable).
std::vector<Cubic> clamped_spline(const std::vector<double>& y, double h) {
  const std::size_t n = y.size() - 1;  // intervals, >= 1
  std::vector<double> diag(n + 1), rhs(n + 1);
  const double k = 6.0 / (h * h);
  diag[0] = 2.0;
  rhs[0] = k * (y[1] - y[0]);
  for (std::size_t i = 1; i < n; ++i) {
    diag[i] = 4.0;
    rhs[i] = k * (y[i + 1] - 2.0 * y[i] + y[i - 1]);
  }
  diag[n] = 2.0;
  rhs[n] = -k * (y[n] - y[n - 1]);
  // Forward elimination (all off-diagonals are 1), then back substitution.
  for (std::size_t i = 1; i <= n; ++i) {
    const double w = 1.0 / diag[i - 1];
    diag[i] -= w;
    rhs[i] -= w * rhs[i - 1];
  }
  std::vector<double> m(n + 1);
  m[n] = rhs[n] / diag[n];
  for (std::size_t i = n; i-- > 0;) m[i] = (rhs[i] - m[i + 1]) / diag[i];

  std::vector<Cubic> segments(n);
  const double h2 = h * h;
  for (std::size_t i = 0; i < n; ++i) {
    segments[i] = {y[i], y[i + 1] - y[i] - h2 * (2.0 * m[i] + m[i + 1]) / 6.0, 0.5 * h2 * m[i],
                   h2 * (m[i + 1] - m[i]) / 6.0};
  }
  return segments;
}

/// Peak |dy/db|, peak |d2y/db2|, min y and max y of one segment over b in [0, 1], exactly
/// (extrema of polynomials of degree <= 3 at the ends or at interior stationary points).
struct SegmentPeaks {
  double slope = 0.0, curvature = 0.0, lowest = 0.0, highest = 0.0;
};

SegmentPeaks segment_peaks(const Cubic& c) {
  SegmentPeaks p;
  p.lowest = std::min(c.value(0.0), c.value(1.0));
  p.highest = std::max(c.value(0.0), c.value(1.0));
  p.slope = std::max(std::fabs(c.slope(0.0)), std::fabs(c.slope(1.0)));
  p.curvature = std::max(std::fabs(c.curvature(0.0)), std::fabs(c.curvature(1.0)));
  if (c.c3 != 0.0) {  // slope is extreme where the curvature vanishes
    const double b = -c.c2 / (3.0 * c.c3);
    if (b > 0.0 && b < 1.0) p.slope = std::max(p.slope, std::fabs(c.slope(b)));
  }
  // Stationary points of y: 3 c3 b^2 + 2 c2 b + c1 = 0.
  const double qa = 3.0 * c.c3, qb = 2.0 * c.c2, qc = c.c1;
  double roots[2];
  int count = 0;
  const double scale = std::fabs(qa) + std::fabs(qb) + std::fabs(qc);
  if (std::fabs(qa) <= 1e-14 * scale) {
    if (qb != 0.0) roots[count++] = -qc / qb;
  } else {
    const double disc = qb * qb - 4.0 * qa * qc;
    if (disc >= 0.0) {
      // Numerically stable form: q = -(qb + sign(qb) sqrt(disc)) / 2, roots q/qa and qc/q.
      const double q = -0.5 * (qb + std::copysign(std::sqrt(disc), qb));
      roots[count++] = q / qa;
      if (q != 0.0) roots[count++] = qc / q;
    }
  }
  for (int r = 0; r < count; ++r) {
    if (roots[r] > 0.0 && roots[r] < 1.0) {
      const double v = c.value(roots[r]);
      p.lowest = std::min(p.lowest, v);
      p.highest = std::max(p.highest, v);
    }
  }
  return p;
}

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument("random_interpolated_trajectory: " + message);
}

}  // namespace

JointSamples random_interpolated_trajectory(const RandomTrajectorySpec& spec,
                                            const std::vector<double>& start,
                                            const std::vector<double>& lower,
                                            const std::vector<double>& upper, double period,
                                            std::size_t samples) {
  const std::size_t joints = start.size();
  require(lower.size() == joints && upper.size() == joints,
          "start, lower and upper must have the same size (got " + std::to_string(start.size()) +
              ", " + std::to_string(lower.size()) + ", " + std::to_string(upper.size()) + ")");
  require(samples >= 2, "samples must be >= 2, got " + std::to_string(samples));
  require(period > 0.0 && std::isfinite(period), "period must be positive and finite");
  require(spec.waypoints >= 1, "waypoints must be >= 1");
  require(spec.margin >= 0.0 && std::isfinite(spec.margin), "margin must be >= 0 and finite");
  require(spec.max_velocity > 0.0 && std::isfinite(spec.max_velocity),
          "max_velocity must be positive and finite");
  require(spec.max_acceleration > 0.0 && std::isfinite(spec.max_acceleration),
          "max_acceleration must be positive and finite");
  for (std::size_t j = 0; j < joints; ++j) {
    const std::string joint = "joint " + std::to_string(j);
    require(std::isfinite(lower[j]) && std::isfinite(upper[j]) && lower[j] < upper[j],
            joint + ": lower limit must be below the upper limit");
    require(lower[j] + spec.margin <= upper[j] - spec.margin,
            joint + ": margin leaves no room between the limits");
    require(std::isfinite(start[j]) && start[j] >= lower[j] && start[j] <= upper[j],
            joint + ": start posture outside the joint limits");
  }

  const std::size_t intervals = spec.waypoints;
  const double duration = static_cast<double>(samples - 1) * period;
  const double h = duration / static_cast<double>(intervals);

  // Waypoint deviations from the start posture, drawn waypoint by waypoint, joint by joint.
  Xoshiro256 rng(spec.seed);
  std::vector<std::vector<double>> deviation(joints, std::vector<double>(intervals + 1, 0.0));
  for (std::size_t w = 1; w <= intervals; ++w) {
    for (std::size_t j = 0; j < joints; ++j) {
      const double lo = lower[j] + spec.margin;
      const double hi = upper[j] - spec.margin;
      deviation[j][w] = lo + rng.uniform() * (hi - lo) - start[j];
    }
  }

  JointSamples out;
  out.samples = samples;
  out.joints = joints;
  out.q.assign(samples * joints, 0.0);
  out.qd.assign(samples * joints, 0.0);
  out.qdd.assign(samples * joints, 0.0);

  // A tiny safety factor on every limiting ratio absorbs rounding in f * peak.
  constexpr double kSafety = 1.0 - 1e-9;
  for (std::size_t j = 0; j < joints; ++j) {
    const std::vector<Cubic> segments = clamped_spline(deviation[j], h);
    double peak_v = 0.0, peak_a = 0.0, lowest = 0.0, highest = 0.0;  // in t units
    for (const Cubic& c : segments) {
      const SegmentPeaks p = segment_peaks(c);
      peak_v = std::max(peak_v, p.slope / h);
      peak_a = std::max(peak_a, p.curvature / (h * h));
      lowest = std::min(lowest, p.lowest);
      highest = std::max(highest, p.highest);
    }
    // Position bounds: the margin band, or the limits when the start lies within the margin.
    double lo = lower[j] + spec.margin;
    double hi = upper[j] - spec.margin;
    if (start[j] < lo || start[j] > hi) {
      lo = lower[j];
      hi = upper[j];
    }
    double f = 1.0;
    if (peak_v > 0.0) f = std::min(f, kSafety * spec.max_velocity / peak_v);
    if (peak_a > 0.0) f = std::min(f, kSafety * spec.max_acceleration / peak_a);
    if (highest > 0.0) f = std::min(f, kSafety * (hi - start[j]) / highest);
    if (lowest < 0.0) f = std::min(f, kSafety * (start[j] - lo) / -lowest);
    f = std::max(f, 0.0);

    for (std::size_t k = 0; k < samples; ++k) {
      std::size_t seg;
      double b;
      if (k + 1 == samples) {  // the last knot exactly, whatever the rounding of t / h
        seg = intervals - 1;
        b = 1.0;
      } else {
        const double u = static_cast<double>(k) * period / h;
        seg = std::min(static_cast<std::size_t>(u), intervals - 1);
        b = u - static_cast<double>(seg);
      }
      const Cubic& c = segments[seg];
      const std::size_t idx = k * joints + j;
      out.q[idx] = start[j] + f * c.value(b);
      out.qd[idx] = f * c.slope(b) / h;
      out.qdd[idx] = f * c.curvature(b) / (h * h);
    }
    // Starts and ends at rest exactly (the clamped ends are zero up to rounding).
    out.qd[j] = 0.0;
    out.qd[(samples - 1) * joints + j] = 0.0;
    out.q[j] = start[j];
  }
  return out;
}

}  // namespace imp::gen
