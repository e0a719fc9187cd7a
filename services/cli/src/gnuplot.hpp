#pragma once
// gnuplot for the CLI's plots (imp plot, imp episode --plot): scripts are fed to gnuplot on
// its stdin, started without a shell, and every string in a script is a gnuplot literal, so no
// character of a path or a name reaches a shell or breaks the script.

#include <string>

namespace imp::cli {

/// `text` as a gnuplot string literal: single-quoted, a quote doubled (gnuplot's own escape).
/// Throws std::invalid_argument when it holds a control character (a literal cannot).
std::string gnuplot_literal(const std::string& text);

/// Runs gnuplot (posix_spawnp, `script` on its stdin). When `script_path` is not empty the
/// script is also written there for the user. Returns 0 when gnuplot exited 0, ENOENT when it
/// is not installed, -1 on any other failure.
int run_gnuplot(const std::string& script, const std::string& script_path = {});

}  // namespace imp::cli
