#include "bench_problems.hpp"

#include "imp/common/random.hpp"

#include <algorithm>
#include <cmath>

namespace bench {

double sphere(const std::vector<double>& x) {
  double s = 0.0;
  for (double v : x) s += v * v;
  return s;
}

double rosenbrock(const std::vector<double>& x) {
  const double a = x[1] - x[0] * x[0];
  const double b = 1.0 - x[0];
  return 100.0 * a * a + b * b;
}

double step(const std::vector<double>& x) {
  double s = 6.0 * static_cast<double>(x.size());
  for (double v : x) s += std::floor(v);
  return s;
}

double quartic(const std::vector<double>& x) {
  double s = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double v2 = x[i] * x[i];
    s += static_cast<double>(i + 1) * v2 * v2;
  }
  return s;
}

double foxholes(const std::vector<double>& x) {
  static const double kA[5] = {-32.0, -16.0, 0.0, 16.0, 32.0};
  double s = 1.0 / 500.0;
  for (int j = 0; j < 25; ++j) {
    const double d0 = x[0] - kA[j % 5];
    const double d1 = x[1] - kA[j / 5];
    const double d0_3 = d0 * d0 * d0, d1_3 = d1 * d1 * d1;
    s += 1.0 / (static_cast<double>(j + 1) + d0_3 * d0_3 + d1_3 * d1_3);
  }
  return 1.0 / s;
}

double gaussian_noise(std::uint64_t seed, std::size_t k) {
  std::uint64_t mix = seed * 0x9E3779B97F4A7C15ULL ^ (static_cast<std::uint64_t>(k) + 1);
  imp::Xoshiro256 rng(imp::splitmix64(mix));
  const double u1 = 1.0 - rng.uniform();  // (0, 1]
  const double u2 = rng.uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

namespace {

Problem plain(std::string name, std::string key, std::size_t n, double lo, double hi,
              double (*f)(const std::vector<double>&), double target, std::size_t budget) {
  Problem p;
  p.name = std::move(name);
  p.key = std::move(key);
  p.lower.assign(n, lo);
  p.upper.assign(n, hi);
  p.start_lower = p.lower;
  p.start_upper = p.upper;
  p.observe = [f](const std::vector<double>& x, std::size_t, std::uint64_t) { return f(x); };
  p.score = f;
  p.targets = {target};
  p.budget = budget;
  return p;
}

}  // namespace

std::vector<Problem> de_jong_problems(double budget_scale) {
  const auto b = [budget_scale](double n) {
    return static_cast<std::size_t>(std::max(100.0, n * budget_scale));
  };
  std::vector<Problem> out;
  out.push_back(plain("F1 sphere n=3", "f1_3", 3, -5.12, 5.12, sphere, 1e-6, b(5000)));
  out.push_back(plain("F1 sphere n=10", "f1_10", 10, -5.12, 5.12, sphere, 1e-6, b(10000)));
  out.push_back(plain("F1 sphere n=30", "f1_30", 30, -5.12, 5.12, sphere, 1e-6, b(10000)));
  out.push_back(plain("F2 Rosenbrock n=2", "f2", 2, -2.048, 2.048, rosenbrock, 1e-6, b(20000)));
  out.push_back(plain("F3 step n=5", "f3", 5, -5.12, 5.12, step, 0.0, b(20000)));
  {
    // F4: sum (i+1) x_i^4 + N(0, 1). The optimizer sees the noisy value; the target is on
    // the noise-free value: below 1, i.e. under the noise's standard deviation.
    Problem p = plain("F4 quartic+noise n=30", "f4", 30, -1.28, 1.28, quartic, 1.0, b(20000));
    p.observe = [](const std::vector<double>& x, std::size_t k, std::uint64_t seed) {
      return quartic(x) + gaussian_noise(seed, k);
    };
    p.noisy = true;
    out.push_back(std::move(p));
  }
  out.push_back(plain("F5 foxholes n=2", "f5", 2, -65.536, 65.536, foxholes,
                      kFoxholesMinimum + 1e-3, b(20000)));
  return out;
}

FitData::FitData() {
  for (int i = 0; i <= 100; ++i) {
    const double xi = -1.0 + 0.02 * i;
    x.push_back(xi);
    y.push_back(target_function(xi));
  }
}

double FitData::target_function(double v) const {
  return std::sin(2.0 * v) + 2.0 * std::exp(-16.0 * v * v);
}

double FitData::mse(const std::vector<double>& w) const {
  double s = 0.0;
  std::vector<double> in(1);
  for (std::size_t i = 0; i < x.size(); ++i) {
    in[0] = x[i];
    const double e = net.forward(w, in)[0] - y[i];
    s += e * e;
  }
  return s / static_cast<double>(x.size());
}

double FitData::mse_gradient(const std::vector<double>& w, std::vector<double>& grad) const {
  // loss_gradient gives d/dw of 0.5 e^2; MSE = (2/N) sum 0.5 e^2.
  const double scale = 2.0 / static_cast<double>(x.size());
  grad.assign(w.size(), 0.0);
  std::vector<double> g, in(1), t(1);
  double loss = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    in[0] = x[i];
    t[0] = y[i];
    loss += net.loss_gradient(w, in, t, g);
    for (std::size_t j = 0; j < w.size(); ++j) grad[j] += scale * g[j];
  }
  return scale * loss;
}

Problem network_problem(const FitData& data, std::size_t budget) {
  Problem p;
  p.name = "1-5-1 network fit";
  p.key = "network";
  p.lower.assign(data.net.weight_count(), -10.0);
  p.upper.assign(data.net.weight_count(), 10.0);
  p.start_lower.assign(data.net.weight_count(), -1.0);
  p.start_upper.assign(data.net.weight_count(), 1.0);
  p.observe = [&data](const std::vector<double>& w, std::size_t, std::uint64_t) {
    return data.mse(w);
  };
  p.score = [&data](const std::vector<double>& w) { return data.mse(w); };
  p.targets = {1e-2, 1e-3};
  p.budget = budget;
  return p;
}

}  // namespace bench
