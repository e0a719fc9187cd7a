#pragma once
// `imp episode --plot FILE.png`: the episode's joint tracking (target and actual angle of every
// joint of the record, one panel each) and its energies (interaction spring, the joints'
// virtual springs, energy transferred) in one PNG, drawn by gnuplot (gnuplot.hpp).

#include "imp/physics/episode.hpp"

#include <string>

namespace imp::cli {

/// The gnuplot script that draws `record` into `png` (the data travel inside the script as a
/// datablock: no temporary file). Throws std::invalid_argument when `png` or `title` holds a
/// control character.
std::string episode_plot_script(const physics::EpisodeRecord& record, const std::string& png,
                                const std::string& title);

}  // namespace imp::cli
