// imp-arm-state-dump: a plain DDS subscriber of imp/arm/state that prints each sample as one
// JSON line (doubles at round-trip precision) until --count samples or --duration seconds.
// A test helper: it is the reference the viewer's channels are compared with. --partner-out FILE
// also writes every imp/arm/partner sample there, one JSON line each.
#include "imp/common/version.hpp"
#include "imp/dds/domain.hpp"
#include "imp/dds/endpoints.hpp"
#include "imp/dds/topics.hpp"

#include <CLI/CLI.hpp>
#include <imp/msg/livePubSubTypes.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <fstream>
#include <iostream>
#include <memory>

int main(int argc, char** argv) {
  CLI::App app{"imp-arm-state-dump: prints imp/arm/state samples as JSON lines (a test helper)"};
  int domain = 0;
  std::size_t count = 100;
  double duration = 10.0;
  imp::dds::add_domain_option(app, domain);  // else $IMP_DOMAIN, else $ROS_DOMAIN_ID
  app.set_version_flag("--version", imp::version_line("imp-arm-state-dump"));
  app.add_option("--count", count, "Stop after this many samples")->capture_default_str();
  app.add_option("--duration", duration, "Stop after this many seconds")
      ->check(CLI::Range(0.1, 3600.0))->capture_default_str();
  std::string partner_out;
  app.add_option("--partner-out", partner_out, "Also write imp/arm/partner samples to this file");
  CLI11_PARSE(app, argc, argv);
  std::ofstream partner_file;
  if (!partner_out.empty()) {
    partner_file.open(partner_out);
    if (!partner_file) {
      std::cerr << "imp-arm-state-dump: cannot write " << partner_out << "\n";
      return 2;
    }
  }
  try {
    imp::dds::Node node(imp::dds::DdsConfig{domain, {}, "imp-arm-state-dump"});
    imp::dds::Reader<imp::msg::ArmStatePubSubType, imp::msg::ArmState> reader(
        node, imp::dds::topic::arm_state, imp::dds::TopicKind::sample);
    using PartnerReader = imp::dds::Reader<imp::msg::PartnerStatePubSubType, imp::msg::PartnerState>;
    std::unique_ptr<PartnerReader> partners;
    if (partner_file.is_open()) {
      partners = std::make_unique<PartnerReader>(node, imp::dds::topic::arm_partner,
                                                 imp::dds::TopicKind::sample);
    }
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(duration);
    std::size_t printed = 0;
    while (printed < count && std::chrono::steady_clock::now() < end) {
      for (const auto& m : reader.wait_take(std::chrono::milliseconds(50))) {
        if (printed >= count) break;
        std::cout << nlohmann::json{{"arm_id", m.arm_id().to_string()},
                                    {"sequence_number", m.sequence_number()},
                                    {"time_ns", m.time_ns()},
                                    {"q", m.q()},
                                    {"qd", m.qd()},
                                    {"effort", m.effort()}}
                         .dump()
                  << std::endl;  // flushed: the test may stop it with SIGTERM
        ++printed;
      }
      if (!partners) continue;
      for (const auto& m : partners->take()) {
        partner_file << nlohmann::json{{"arm_id", m.arm_id().to_string()},
                                       {"sequence_number", m.sequence_number()},
                                       {"kind", m.kind()},
                                       {"position", m.position()},
                                       {"path", m.path()},
                                       {"anchor", m.anchor()},
                                       {"force", m.force()}}
                            .dump()
                     << std::endl;
      }
    }
    std::cout.flush();
    return printed > 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "imp-arm-state-dump: " << e.what() << "\n";
    return 1;
  }
}
