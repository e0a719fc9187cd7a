#pragma once
// Writes .dat + .gp files and, when gnuplot is on PATH, runs it to make PNGs.

#include "bench_problems.hpp"

#include <string>
#include <vector>

namespace bench {

class Plotter {
 public:
  explicit Plotter(std::string out_dir);

  /// Best-so-far curves (one per run, thin) and their median (thick), log y; Fig. 3.
  void mse_curves(const std::string& name, const std::string& title,
                  const std::vector<std::vector<double>>& traces, std::size_t budget);
  /// Median best-so-far curve per method.
  void median_curves(const std::string& name, const std::string& title,
                     const std::vector<std::string>& labels,
                     const std::vector<std::vector<std::vector<double>>>& traces,
                     std::size_t budget);
  /// One curve per label, each its own length; log y.
  void named_curves(const std::string& name, const std::string& title,
                    const std::vector<std::string>& labels,
                    const std::vector<std::vector<double>>& traces);
  /// Network output for weights `w` against the target function on [-1, 1]; Fig. 4.
  void fit(const std::string& name, const FitData& data, const std::vector<double>& w,
           const std::string& title);

  /// What was written, for the report.
  std::string summary() const;

 private:
  void run(const std::string& name, const std::string& script);

  std::string dir_;
  bool have_gnuplot_ = false;
  std::vector<std::string> pngs_;
  std::vector<std::string> failed_;
};

}  // namespace bench
