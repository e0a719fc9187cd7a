#pragma once
// Which DDS domain a program joins. In this order, the first that is given wins:
//   --domain N        the command line
//   $IMP_DOMAIN       the project's variable
//   $ROS_DOMAIN_ID    ROS 2's variable, so a stack started in a ROS 2 shell joins that shell's
//                     domain without an extra setting
//   0                 Fast DDS's default
// An empty variable counts as unset (as ROS 2 treats ROS_DOMAIN_ID). A value that is not an
// integer in [0, 232] is an error naming the variable and the value, never a silent fall-back:
// joining the wrong domain looks exactly like "no services are running".

#include <CLI/CLI.hpp>

#include <string>

namespace imp::dds {

constexpr int max_domain_id = 232;  ///< the largest id whose ports fit UDP on every platform

/// The domain from the environment, with where it came from ("$IMP_DOMAIN", "$ROS_DOMAIN_ID" or
/// "the default").
struct DomainChoice {
  int domain = 0;
  std::string origin;
};

/// $IMP_DOMAIN, else $ROS_DOMAIN_ID, else 0. Throws config::ConfigError naming the variable and
/// its value when the one in effect is not an integer in [0, 232].
DomainChoice domain_from_environment();

/// `text` as a domain id; throws config::ConfigError naming `origin` when it is not an integer in
/// [0, 232] (no sign, no spaces, nothing after the digits).
int parse_domain(const std::string& text, const std::string& origin);

/// Adds --domain (bound to `domain`) to `app`, with the help stating the precedence above, and
/// takes its default from the environment (take_domain_from_environment).
CLI::Option* add_domain_option(CLI::App& app, int& domain);

/// For a --domain `option` that `app` already has: the environment's domain becomes its default
/// (read now, before the parse; the flag overrides it) and its help states the precedence. A bad
/// variable makes a parse without --domain fail with a CLI::ValidationError naming it (exit 2 in
/// every program) through the app's final callback, which `app` must then not set otherwise.
void take_domain_from_environment(CLI::App& app, CLI::Option& option);

/// The help text of --domain.
std::string domain_option_help();

}  // namespace imp::dds
