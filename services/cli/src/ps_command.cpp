// `imp ps`: the services (imp/service/status) and learners (imp/learner/progress) that answer
// within --wait seconds, as two tables. The logic is imp::logger::StatusBoard's; this is glue.
#include "imp/cli/observe_commands.hpp"

#include "imp/dds/endpoints.hpp"
#include "imp/dds/participant.hpp"
#include "imp/dds/topics.hpp"
#include "imp/logger/status_table.hpp"

#include <imp/msg/impPubSubTypes.h>
#include <unistd.h>

#include <chrono>
#include <exception>
#include <iostream>

namespace imp::cli {

using namespace std::chrono_literals;

CLI::App* add_ps_command(CLI::App& app, PsArgs& a) {
  CLI::App* cmd = app.add_subcommand(
      "ps", "List the running services and learners (from their status and progress topics)");
  cmd->add_option("--wait", a.wait_s, "Seconds to collect statuses")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--all", a.all,
                "Also services that are stopping or whose last status is older than 2 s");
  add_observe_dds_options(*cmd, a.dds);
  return cmd;
}

int run_ps_command(const PsArgs& a) {
  logger::StatusBoard board;
  try {
    dds::DdsConfig config{a.dds.domain, a.dds.profile_file, "imp-ps-" + std::to_string(::getpid())};
    dds::Node node(config);
    dds::Reader<imp::msg::ServiceStatusPubSubType, imp::msg::ServiceStatus> status(
        node, dds::topic::service_status, dds::TopicKind::state);
    dds::Reader<imp::msg::LearnerProgressPubSubType, imp::msg::LearnerProgress> progress(
        node, dds::topic::learner_progress, dds::TopicKind::log);
    const auto end = std::chrono::steady_clock::now() +
                     std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                         std::chrono::duration<double>(a.wait_s));
    do {
      for (const auto& s : status.wait_take(50ms)) board.add(s);
      for (const auto& p : progress.take()) board.add(p);
    } while (std::chrono::steady_clock::now() < end);
  } catch (const std::exception& e) {
    std::cerr << "imp ps: " << e.what() << '\n';
    return 1;
  }
  const std::int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                               std::chrono::system_clock::now().time_since_epoch())
                               .count();
  std::cout << logger::format_services_table(board.services(now, a.all), now) << '\n'
            << logger::format_learners_table(board.learners());
  std::cout.flush();
  return 0;
}

}  // namespace imp::cli
