#include "bench_plots.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

namespace bench {
namespace {

/// About 400 evaluation counts, log-spaced from 1 to n (1-based), no duplicates.
std::vector<std::size_t> log_grid(std::size_t n) {
  std::vector<std::size_t> g;
  for (int i = 0; i <= 400; ++i) {
    const auto k = static_cast<std::size_t>(
        std::llround(std::pow(static_cast<double>(n), i / 400.0)));
    if (k >= 1 && k <= n && (g.empty() || g.back() != k)) g.push_back(k);
  }
  return g;
}

/// Value after evaluation k (1-based): the trace's, or its last value once the run stopped.
double at(const std::vector<double>& t, std::size_t k) {
  if (t.empty()) return std::numeric_limits<double>::quiet_NaN();
  return k <= t.size() ? t[k - 1] : t.back();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size();
  return m % 2 ? v[m / 2] : 0.5 * (v[m / 2 - 1] + v[m / 2]);
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

const char* kHeader =
    "set terminal pngcairo size 960,600 noenhanced\n"
    "set grid\n"
    "set key top right\n";

}  // namespace

Plotter::Plotter(std::string out_dir) : dir_(std::move(out_dir)) {
  have_gnuplot_ = std::system("command -v gnuplot > /dev/null 2>&1") == 0;
}

void Plotter::run(const std::string& name, const std::string& script) {
  const std::string gp = dir_ + "/" + name + ".gp";
  std::ofstream(gp) << script;
  if (!have_gnuplot_) return;
  const std::string cmd = "cd " + quoted(dir_) + " && gnuplot " + quoted(name + ".gp");
  if (std::system(cmd.c_str()) == 0) {
    pngs_.push_back(dir_ + "/" + name + ".png");
  } else {
    failed_.push_back(name);
  }
}

void Plotter::mse_curves(const std::string& name, const std::string& title,
                         const std::vector<std::vector<double>>& traces, std::size_t budget) {
  std::ofstream dat(dir_ + "/" + name + ".dat");
  dat << "# evaluation median run1 run2 ... (best MSE so far; NaN after a run stopped)\n";
  for (std::size_t k : log_grid(budget)) {
    std::vector<double> v;
    for (const auto& t : traces) v.push_back(at(t, k));
    dat << k << " " << median(v);
    for (const auto& t : traces) {
      dat << " " << (k <= t.size() ? t[k - 1] : std::numeric_limits<double>::quiet_NaN());
    }
    dat << "\n";
  }
  std::ostringstream gp;
  gp << kHeader << "set output " << quoted(name + ".png") << "\nset title " << quoted(title)
     << "\nset logscale y\nset logscale x\nset format y \"%.0e\"\n"
     << "set xlabel \"evaluations\"\nset ylabel \"mean squared error (best so far)\"\n"
     << "plot ";
  for (std::size_t r = 0; r < traces.size(); ++r) {
    gp << quoted(name + ".dat") << " using 1:" << r + 3 << " with lines lc rgb \"#b0b0d0\" notitle, ";
  }
  gp << quoted(name + ".dat") << " using 1:2 with lines lw 3 lc rgb \"#c00000\" title \"median of "
     << traces.size() << " seeds\"\n";
  dat.close();  // flushed before gnuplot reads it
  run(name, gp.str());
}

void Plotter::median_curves(const std::string& name, const std::string& title,
                            const std::vector<std::string>& labels,
                            const std::vector<std::vector<std::vector<double>>>& traces,
                            std::size_t budget) {
  std::ofstream dat(dir_ + "/" + name + ".dat");
  dat << "# evaluation, then the median best-so-far of each method:";
  for (const auto& l : labels) dat << " [" << l << "]";
  dat << "\n";
  for (std::size_t k : log_grid(budget)) {
    dat << k;
    for (const auto& runs : traces) {
      std::vector<double> v;
      for (const auto& t : runs) v.push_back(at(t, k));
      dat << " " << median(v);
    }
    dat << "\n";
  }
  std::ostringstream gp;
  gp << kHeader << "set output " << quoted(name + ".png") << "\nset title " << quoted(title)
     << "\nset logscale y\nset logscale x\nset format y \"%.0e\"\n"
     << "set xlabel \"evaluations\"\nset ylabel \"best value so far\"\nplot ";
  for (std::size_t m = 0; m < labels.size(); ++m) {
    gp << (m ? ", " : "") << quoted(name + ".dat") << " using 1:" << m + 2
       << " with lines lw 2 title " << quoted(labels[m]);
  }
  gp << "\n";
  dat.close();  // flushed before gnuplot reads it
  run(name, gp.str());
}

void Plotter::named_curves(const std::string& name, const std::string& title,
                           const std::vector<std::string>& labels,
                           const std::vector<std::vector<double>>& traces) {
  std::ofstream dat(dir_ + "/" + name + ".dat");
  for (std::size_t c = 0; c < traces.size(); ++c) {
    dat << "# [" << labels[c] << "] evaluation best-so-far\n";
    for (std::size_t k : log_grid(traces[c].size())) dat << k << " " << traces[c][k - 1] << "\n";
    dat << "\n\n";  // gnuplot data block separator (index)
  }
  std::ostringstream gp;
  gp << kHeader << "set output " << quoted(name + ".png") << "\nset title " << quoted(title)
     << "\nset logscale y\nset format y \"%.0e\"\n"
     << "set xlabel \"evaluations\"\nset ylabel \"best value so far\"\nplot ";
  for (std::size_t c = 0; c < traces.size(); ++c) {
    gp << (c ? ", " : "") << quoted(name + ".dat") << " index " << c
       << " using 1:2 with lines lw 2 title " << quoted(labels[c]);
  }
  gp << "\n";
  dat.close();  // flushed before gnuplot reads it
  run(name, gp.str());
}

void Plotter::fit(const std::string& name, const FitData& data, const std::vector<double>& w,
                  const std::string& title) {
  std::ofstream dat(dir_ + "/" + name + ".dat");
  dat << "# x target network\n";
  for (int i = 0; i <= 400; ++i) {
    const double x = -1.0 + i / 200.0;
    dat << x << " " << data.target_function(x) << " " << data.net.forward(w, {x})[0] << "\n";
  }
  std::ostringstream gp;
  gp << kHeader << "set output " << quoted(name + ".png") << "\nset title " << quoted(title)
     << "\nset key top left\nset xlabel \"x\"\nset ylabel \"f(x)\"\nplot "
     << quoted(name + ".dat") << " using 1:2 with lines lw 3 lc rgb \"#808080\" title "
     << quoted("target sin 2x + 2 exp(-16 x^2)") << ", " << quoted(name + ".dat")
     << " using 1:3 with lines lw 2 lc rgb \"#c00000\" dt 2 title \"network 1-5-1\"\n";
  dat.close();  // flushed before gnuplot reads it
  run(name, gp.str());
}

std::string Plotter::summary() const {
  std::ostringstream s;
  if (!have_gnuplot_) {
    s << "gnuplot not found on PATH: PNGs skipped (.dat/.gp written)";
    return s.str();
  }
  for (std::size_t i = 0; i < pngs_.size(); ++i) s << (i ? ", " : "") << pngs_[i];
  for (const auto& f : failed_) s << " (gnuplot failed on " << f << ".gp)";
  return s.str();
}

}  // namespace bench
