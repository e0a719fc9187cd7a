#include "imp/dds/domain.hpp"

#include "imp/common/json_config.hpp"

#include <cstdlib>

namespace imp::dds {

int parse_domain(const std::string& text, const std::string& origin) {
  const auto fail = [&] {
    return config::ConfigError(origin + ": expected a DDS domain id, an integer in [0, " +
                               std::to_string(max_domain_id) + "], got '" + text + "'");
  };
  // Digits only and at most three of them: no sign, no spaces, no overflow to think about.
  if (text.empty() || text.size() > 3) throw fail();
  int value = 0;
  for (const char c : text) {
    if (c < '0' || c > '9') throw fail();
    value = value * 10 + (c - '0');
  }
  if (value > max_domain_id) throw fail();
  return value;
}

DomainChoice domain_from_environment() {
  for (const char* name : {"IMP_DOMAIN", "ROS_DOMAIN_ID"}) {
    const char* value = std::getenv(name);
    if (value != nullptr && *value != '\0') {
      const std::string origin = std::string("$") + name;
      return {parse_domain(value, origin), origin};
    }
  }
  return {0, "the default"};
}

std::string domain_option_help() {
  return "DDS domain id, 0.." + std::to_string(max_domain_id) +
         " (default: $IMP_DOMAIN, else $ROS_DOMAIN_ID, else 0; this flag wins over both)";
}

void take_domain_from_environment(CLI::App& app, CLI::Option& option) {
  option.description(domain_option_help());
  // The variables are read now, before the parse: a valid one becomes the option's default
  // (and the bound variable's value), which the flag then overrides. A bad one is an error
  // only for a parse that needs it (--domain not given), so that it does not break --help,
  // --version or another subcommand.
  std::string error;
  try {
    option.default_val(domain_from_environment().domain);
  } catch (const config::ConfigError& e) {
    error = e.what();
  }
  if (error.empty()) return;
  CLI::Option* given = &option;
  app.callback([given, error] {
    if (given->count() == 0) throw CLI::ValidationError(error);
  });
}

CLI::Option* add_domain_option(CLI::App& app, int& domain) {
  CLI::Option* option = app.add_option("--domain", domain, domain_option_help())
                            ->check(CLI::Range(0, max_domain_id));
  take_domain_from_environment(app, *option);
  return option;
}

}  // namespace imp::dds
