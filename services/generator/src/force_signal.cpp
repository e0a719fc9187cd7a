#include "imp/generator/force_signal.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace imp::gen {
namespace {

constexpr double kPi = 3.141592653589793238462643383280;
constexpr double kTwoPi = 2.0 * kPi;

// --- PRBS: a maximal-length sequence as a pure function of the index ----------------------
// A Galois LFSR with the primitive polynomial p(x) = x^31 + x^3 + 1 multiplies its state by
// x (mod p) at every step, so the state after n steps is seed(x) * x^n mod p(x): computed by
// square-and-multiply in O(31 log n), with no hidden state. Any fixed coefficient of that
// state is an m-sequence of period 2^31 - 1, whose longest run is 31: the sign changes at
// least once in every 32 consecutive dwell intervals.

constexpr int kDegree = 31;
constexpr std::uint64_t kMask = (std::uint64_t{1} << kDegree) - 1;
constexpr std::uint64_t kPoly = (std::uint64_t{1} << 3) | 1;  // p(x) - x^31

/// a(x) * b(x) mod p(x) over GF(2), for a, b of degree < 31.
std::uint64_t mul_mod(std::uint64_t a, std::uint64_t b) {
  std::uint64_t result = 0;
  for (int i = 0; i < kDegree; ++i) {
    if ((b >> i) & 1U) result ^= a;
    // a <- a * x mod p
    const bool carry = (a >> (kDegree - 1)) & 1U;
    a = (a << 1) & kMask;
    if (carry) a ^= kPoly;
  }
  return result;
}

/// x^n mod p(x).
std::uint64_t x_pow(std::uint64_t n) {
  std::uint64_t result = 1;
  std::uint64_t base = 2;  // the polynomial x
  while (n != 0) {
    if (n & 1U) result = mul_mod(result, base);
    base = mul_mod(base, base);
    n >>= 1;
  }
  return result;
}

/// A nonzero 31-bit LFSR state from any seed (mixed, so that nearby seeds give unrelated
/// phases of the sequence).
std::uint64_t lfsr_state(std::uint64_t seed) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  return 1 + z % kMask;  // in [1, 2^31 - 1]
}

void require(bool ok, const char* message) {
  if (!ok) throw std::invalid_argument(std::string("ForceSignal: ") + message);
}

}  // namespace

ForceSignal::ForceSignal(const ForceSignalSpec& spec) : spec_(spec) {
  require(std::isfinite(spec.amplitude) && spec.amplitude >= 0.0,
          "amplitude must be finite and >= 0");
  require(std::isfinite(spec.start_time), "start_time must be finite");
  const double norm = spec.direction.norm();
  require(std::isfinite(norm) && norm > 0.0, "direction must be a finite non-zero vector");
  direction_ = spec.direction / norm;
  spec_.direction = direction_;
  switch (spec.kind) {
    case ForceSignalKind::step:
      break;
    case ForceSignalKind::sine:
      require(std::isfinite(spec.frequency) && spec.frequency > 0.0, "frequency must be > 0");
      break;
    case ForceSignalKind::chirp:
      require(std::isfinite(spec.duration) && spec.duration > 0.0, "duration must be > 0");
      [[fallthrough]];
    case ForceSignalKind::multisine:
      require(std::isfinite(spec.frequency) && spec.frequency > 0.0, "frequency must be > 0");
      require(std::isfinite(spec.end_frequency) && spec.end_frequency > 0.0,
              "end_frequency must be > 0");
      require(spec.kind != ForceSignalKind::multisine || spec.components >= 1,
              "components must be >= 1");
      break;
    case ForceSignalKind::prbs:
      require(std::isfinite(spec.dwell) && spec.dwell > 0.0, "dwell must be > 0");
      break;
  }
}

double ForceSignal::scalar(double t) const {
  const double tau = t - spec_.start_time;
  if (!(tau >= 0.0)) return 0.0;
  const double a = spec_.amplitude;
  switch (spec_.kind) {
    case ForceSignalKind::step:
      return a;
    case ForceSignalKind::sine:
      return a * std::sin(kTwoPi * spec_.frequency * tau);
    case ForceSignalKind::chirp: {
      // Instantaneous frequency f0 + (f1 - f0) tau / D during the sweep, f1 after it; the
      // phase is its exact integral.
      const double f0 = spec_.frequency, f1 = spec_.end_frequency, d = spec_.duration;
      double cycles;
      if (tau < d) {
        cycles = f0 * tau + 0.5 * (f1 - f0) * tau * tau / d;
      } else {
        cycles = 0.5 * (f0 + f1) * d + f1 * (tau - d);
      }
      return a * std::sin(kTwoPi * cycles);
    }
    case ForceSignalKind::multisine: {
      // K sines of amplitude A / K, so |sum| <= A; Schroeder phases keep the crest factor low.
      const std::size_t count = spec_.components;
      const double k_total = static_cast<double>(count);
      double sum = 0.0;
      for (std::size_t i = 0; i < count; ++i) {
        const double k = static_cast<double>(i + 1);
        const double f = count == 1
                             ? spec_.frequency
                             : spec_.frequency + (spec_.end_frequency - spec_.frequency) *
                                                     static_cast<double>(i) / (k_total - 1.0);
        const double phase = -kPi * k * (k - 1.0) / k_total;
        sum += std::sin(kTwoPi * f * tau + phase);
      }
      // Rounding could push |sum| a hair above K; clamp to keep the bound exact.
      sum = std::fmax(-k_total, std::fmin(k_total, sum));
      return a * sum / k_total;
    }
    case ForceSignalKind::prbs: {
      // Clamped so that the conversion is defined for any t (the sequence is periodic anyway).
      const double intervals = std::fmin(std::floor(tau / spec_.dwell), 0x1.0p62);
      const auto n = static_cast<std::uint64_t>(intervals);
      const std::uint64_t state = mul_mod(lfsr_state(spec_.seed), x_pow(n));
      return (state & 1U) ? a : -a;
    }
  }
  return 0.0;
}

}  // namespace imp::gen
