// imp: the user's command. Subcommands: episode, learn, plot, ps, tail, log-read, replay, live,
// scene-from-urdf.
#include "imp/cli/episode_command.hpp"
#include "imp/cli/learn_command.hpp"
#include "imp/cli/live_command.hpp"
#include "imp/cli/observe_commands.hpp"
#include "imp/cli/replay_command.hpp"
#include "imp/cli/urdf_command.hpp"
#include "imp/common/version.hpp"
#include "imp/dds/domain.hpp"

#include <CLI/CLI.hpp>

#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"imp: learning robot joint impedance (Bullet arm, DHC learner)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", imp::version_line("imp"));
  imp::cli::EpisodeArgs episode;
  CLI::App* episode_cmd = imp::cli::add_episode_command(app, episode);
  imp::cli::LearnArgs learn;
  CLI::App* learn_cmd = imp::cli::add_learn_command(app, learn);
  imp::cli::PlotArgs plot;
  CLI::App* plot_cmd = imp::cli::add_plot_command(app, plot);
  imp::cli::TailArgs tail;
  CLI::App* tail_cmd = imp::cli::add_tail_command(app, tail);
  imp::cli::PsArgs ps;
  CLI::App* ps_cmd = imp::cli::add_ps_command(app, ps);
  imp::cli::LogReadArgs log_read;
  CLI::App* log_read_cmd = imp::cli::add_log_read_command(app, log_read);
  imp::cli::ReplayArgs replay;
  CLI::App* replay_cmd = imp::cli::add_replay_command(app, replay);
  imp::cli::LiveArgs live;
  CLI::App* live_cmd = imp::cli::add_live_command(app, live);
  imp::cli::UrdfArgs urdf;
  CLI::App* urdf_cmd = imp::cli::add_urdf_command(app, urdf);
  // Every subcommand on DDS joins the domain of --domain, else $IMP_DOMAIN, else
  // $ROS_DOMAIN_ID (imp/dds/domain.hpp), as every service does.
  for (CLI::App* cmd : app.get_subcommands([](CLI::App*) { return true; })) {
    if (CLI::Option* domain = cmd->get_option_no_throw("--domain")) {
      imp::dds::take_domain_from_environment(*cmd, *domain);
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 prints help for --help (exit 0) and the error otherwise; bad usage exits 2.
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  if (episode_cmd->parsed()) return imp::cli::run_episode_command(episode);
  if (learn_cmd->parsed()) return imp::cli::run_learn_command(learn);
  if (plot_cmd->parsed()) return imp::cli::run_plot_command(plot);
  if (tail_cmd->parsed()) return imp::cli::run_tail_command(tail);
  if (ps_cmd->parsed()) return imp::cli::run_ps_command(ps);
  if (log_read_cmd->parsed()) return imp::cli::run_log_read_command(log_read);
  if (replay_cmd->parsed()) return imp::cli::run_replay_command(replay);
  if (live_cmd->parsed()) return imp::cli::run_live_command(live);
  if (urdf_cmd->parsed()) return imp::cli::run_urdf_command(urdf);
  return 2;
}
