#include "episode_plot.hpp"

#include "gnuplot.hpp"
#include "imp/physics/episode_io.hpp"

#include <sstream>

namespace imp::cli {

std::string episode_plot_script(const physics::EpisodeRecord& record, const std::string& png,
                                const std::string& title) {
  // Columns by position in write_record_csv's layout (time, then n targets, n angles, n
  // velocities, n torques, force x/y/z, elongation, spring energy, joint spring energy, power,
  // energy transferred), so renaming a header does not move a curve.
  const std::size_t n = record.joint_names.size();
  const std::size_t spring_energy = 4 * n + 6;
  const std::size_t joint_spring_energy = 4 * n + 7;
  const std::size_t energy_transferred = 4 * n + 9;

  std::ostringstream rows;
  physics::write_record_csv(rows, record);
  std::string data = rows.str();
  data.erase(0, data.find('\n') + 1);  // the header row

  std::ostringstream s;
  s << "set terminal pngcairo noenhanced size 900," << 220 * (n + 1) + 60 << "\n"
    << "set output " << gnuplot_literal(png) << "\n"
    << "set datafile separator ','\n"
    << "$episode << EOD\n"
    << data << "EOD\n"
    // Fixed margins so that every panel has the same time axis, the keys to its right.
    << "set grid\nset key outside right top\nset lmargin 10\nset rmargin 38\n"
    << "set xlabel 'time (s)'\n"
    << "set multiplot layout " << n + 1 << ",1 title "
    << gnuplot_literal(title + ": joint tracking and energies") << "\n";
  for (std::size_t i = 0; i < n; ++i) {
    s << "set ylabel " << gnuplot_literal(record.joint_names[i] + " (rad)") << "\n"
      << "plot $episode using 1:" << 2 + i << " with lines lw 2 title 'target', "
      << "$episode using 1:" << 2 + n + i << " with lines lw 1 title 'actual'\n";
  }
  s << "set ylabel 'energy (J)'\n"
    << "plot $episode using 1:" << spring_energy
    << " with lines title 'interaction spring', $episode using 1:" << joint_spring_energy
    << " with lines title 'joint virtual springs (0.5 kp e^2)', $episode using 1:"
    << energy_transferred << " with lines title 'energy transferred to the arm'\n"
    << "unset multiplot\n";
  return s.str();
}

}  // namespace imp::cli
