// Users' conventions (issue 9 item 4): the DDS domain from --domain, $IMP_DOMAIN or
// $ROS_DOMAIN_ID (in that order) in every program, and --version with a build id in every
// executable. The precedence is tested on the parser and then end to end: a real imp-generator
// started with only a variable is found by a real `imp ps` over loopback DDS.
#include "child_process.hpp"
#include "imp/common/json_config.hpp"
#include "imp/common/version.hpp"
#include "imp/dds/domain.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <regex>
#include <string>

namespace fs = std::filesystem;
using imp::test::EnvChanges;
using imp::test::read_text;
using imp::test::run_child;

namespace {

// Domains of this test only (see the other tests' ids before changing them).
constexpr int kDomainA = 187;
constexpr int kDomainB = 188;

// Sets the two variables for one scope and restores them after.
class DomainVariables {
 public:
  DomainVariables(const char* imp_domain, const char* ros_domain_id) {
    save("IMP_DOMAIN", imp_domain);
    save("ROS_DOMAIN_ID", ros_domain_id);
  }
  ~DomainVariables() {
    for (const auto& [name, value] : saved_) {
      if (value) {
        ::setenv(name.c_str(), value->c_str(), 1);
      } else {
        ::unsetenv(name.c_str());
      }
    }
  }

 private:
  void save(const char* name, const char* value) {
    const char* old = std::getenv(name);
    saved_[name] = old ? std::optional<std::string>(old) : std::nullopt;
    if (value) {
      ::setenv(name, value, 1);
    } else {
      ::unsetenv(name);
    }
  }
  std::map<std::string, std::optional<std::string>> saved_;
};

// Parses `args` (after the program name) with --domain added the way every program adds it.
int parse_domain_args(std::vector<std::string> args) {
  CLI::App app{"test"};
  int domain = -1;
  imp::dds::add_domain_option(app, domain);
  args.insert(args.begin(), "prog");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  app.parse(static_cast<int>(argv.size()), argv.data());
  return domain;
}

fs::path temp_dir(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

}  // namespace

TEST(Domain, PrecedenceFlagThenImpDomainThenRosDomainIdThenZero) {
  {
    DomainVariables env(nullptr, nullptr);
    EXPECT_EQ(parse_domain_args({}), 0);
    EXPECT_EQ(imp::dds::domain_from_environment().origin, "the default");
  }
  {
    DomainVariables env(nullptr, "42");
    EXPECT_EQ(parse_domain_args({}), 42);
    EXPECT_EQ(imp::dds::domain_from_environment().origin, "$ROS_DOMAIN_ID");
  }
  {
    DomainVariables env("7", "42");
    EXPECT_EQ(parse_domain_args({}), 7);
    EXPECT_EQ(imp::dds::domain_from_environment().origin, "$IMP_DOMAIN");
  }
  {
    DomainVariables env("7", "42");
    EXPECT_EQ(parse_domain_args({"--domain", "3"}), 3);
  }
  {
    DomainVariables env("", "42");  // empty counts as unset, as ROS 2 reads ROS_DOMAIN_ID
    EXPECT_EQ(parse_domain_args({}), 42);
  }
}

TEST(Domain, BadVariableIsAnErrorNamingItAndTheValue) {
  for (const char* bad : {"abc", "-1", "233", "1000", " 5", "5x", "+5", "0x10"}) {
    DomainVariables env(bad, "3");
    try {
      parse_domain_args({});
      ADD_FAILURE() << "IMP_DOMAIN='" << bad << "' was accepted";
    } catch (const CLI::ValidationError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("$IMP_DOMAIN"), std::string::npos) << what;
      EXPECT_NE(what.find(std::string("'") + bad + "'"), std::string::npos) << what;
    }
  }
  {
    DomainVariables env(nullptr, "300");
    EXPECT_THROW(imp::dds::domain_from_environment(), imp::config::ConfigError);
  }
  {
    // The flag wins, so a bad variable does not matter when it is given.
    DomainVariables env("abc", nullptr);
    EXPECT_EQ(parse_domain_args({"--domain", "232"}), 232);
  }
  EXPECT_EQ(imp::dds::parse_domain("232", "x"), 232);
  EXPECT_EQ(imp::dds::parse_domain("0", "x"), 0);
}

TEST(Domain, RealServiceOnTheVariablesDomainIsFoundByImpPs) {
  const fs::path dir = temp_dir("imp_domain");
  // imp-generator joins kDomainA from $IMP_DOMAIN alone (no flag); ROS_DOMAIN_ID is set to
  // another domain to show that IMP_DOMAIN wins over it.
  const pid_t generator = imp::test::start_child(
      IMP_GENERATOR_PATH, {"--id", "domain-test-generator"}, (dir / "generator.log").string(),
      {{"IMP_DOMAIN", std::to_string(kDomainA)}, {"ROS_DOMAIN_ID", std::to_string(kDomainB)}});
  const auto ps = [&](const EnvChanges& env, const std::vector<std::string>& extra,
                      const std::string& wait = "4") {
    std::vector<std::string> args{"ps", "--wait", wait, "--quiet-period", "0.5"};
    args.insert(args.end(), extra.begin(), extra.end());
    return run_child(IMP_CLI_PATH, args, (dir / "ps.log").string(), env);
  };
  // ROS_DOMAIN_ID alone; tries again while the generator is still starting.
  int rc = 1;
  for (int attempt = 0; attempt < 10 && rc != 0; ++attempt) {
    rc = ps({{"IMP_DOMAIN", std::nullopt}, {"ROS_DOMAIN_ID", std::to_string(kDomainA)}}, {});
  }
  const std::string found = read_text((dir / "ps.log").string());
  EXPECT_EQ(rc, 0) << found;
  EXPECT_NE(found.find("domain-test-generator"), std::string::npos) << found;

  // --domain wins over IMP_DOMAIN: the other domain has no services.
  EXPECT_EQ(ps({{"IMP_DOMAIN", std::to_string(kDomainA)}, {"ROS_DOMAIN_ID", std::nullopt}},
               {"--domain", std::to_string(kDomainB)}, "1"),
            1);
  const std::string none = read_text((dir / "ps.log").string());
  EXPECT_NE(none.find("no services on domain " + std::to_string(kDomainB)), std::string::npos)
      << none;

  // A bad variable: exit 2, the message names it.
  EXPECT_EQ(ps({{"IMP_DOMAIN", "lab"}, {"ROS_DOMAIN_ID", std::nullopt}}, {}), 2);
  const std::string bad = read_text((dir / "ps.log").string());
  EXPECT_NE(bad.find("$IMP_DOMAIN"), std::string::npos) << bad;
  EXPECT_NE(bad.find("'lab'"), std::string::npos) << bad;

  ::kill(generator, SIGTERM);
  EXPECT_EQ(imp::test::finish_child(generator, std::chrono::seconds(10)), 0)
      << read_text((dir / "generator.log").string());
  const std::string log = read_text((dir / "generator.log").string());
  EXPECT_NE(log.find("started on domain " + std::to_string(kDomainA)), std::string::npos) << log;
  fs::remove_all(dir);
}

TEST(Version, EveryExecutablePrintsTheVersionAndTheSameBuildId) {
  const fs::path dir = temp_dir("imp_version");
  // Those of other parts are not build dependencies of this test: checked when built.
  const std::vector<std::pair<std::string, std::string>> optional{
#ifdef IMP_ARM_BRIDGE_PATH
      {"imp-arm-bridge", IMP_ARM_BRIDGE_PATH},
#endif
#ifdef IMP_STUDY_PATH
      {"imp-study", IMP_STUDY_PATH},
#endif
#ifdef IMP_VIEWER_PATH
      {"imp-viewer", IMP_VIEWER_PATH},
#endif
#ifdef IMP_ARM_STATE_DUMP_PATH
      {"imp-arm-state-dump", IMP_ARM_STATE_DUMP_PATH},
#endif
#ifdef IMP_ROS2_PROBE_PATH
      {"imp-ros2-probe", IMP_ROS2_PROBE_PATH},
#endif
  };
  std::vector<std::pair<std::string, std::string>> programs{
      {"imp", IMP_CLI_PATH},
      {"imp-generator", IMP_GENERATOR_PATH},
      {"imp-physics", IMP_PHYSICS_PATH},
      {"imp-learner", IMP_LEARNER_PATH},
      {"imp-logger", IMP_LOGGER_PATH},
      {"imp-arm-emulator", IMP_ARM_EMULATOR_PATH},
  };
  for (const auto& program : optional) {
    if (fs::exists(program.second)) {
      programs.push_back(program);
    } else {
      std::cout << "note: " << program.first << " is not built (" << program.second
                << "): its --version is not checked\n";
    }
  }
  // Every program of one build prints the same id: imp's. (This test's own id is not the
  // reference: building another target after it may relink the programs with a newer id.)
  std::string reference;
  const std::regex line("(imp[a-z0-9-]*) ([0-9]+\\.[0-9]+\\.[0-9]+) \\(build ([A-Za-z0-9._+-]+)\\)\n");
  for (const auto& [name, path] : programs) {
    const fs::path log = dir / (name + ".log");
    // Sets a bad IMP_DOMAIN too: --version must not depend on the environment.
    EXPECT_EQ(run_child(path, {"--version"}, log.string(), {{"IMP_DOMAIN", "bad"}}), 0) << name;
    const std::string text = read_text(log.string());
    std::smatch m;
    ASSERT_TRUE(std::regex_match(text, m, line)) << name << ": " << text;
    EXPECT_EQ(m[1].str(), name);
    EXPECT_EQ(m[2].str(), imp::version()) << name;
    if (reference.empty()) reference = m[3].str();
    EXPECT_EQ(m[3].str(), reference) << name << " is from another build than imp";
  }
  EXPECT_NE(reference, "");
  fs::remove_all(dir);
}

// The generator script itself: a git checkout gives its commit, anything else "unknown".
TEST(Version, BuildIdIsTheCommitInACheckoutAndUnknownOutside) {
  const fs::path dir = temp_dir("imp_version_id");
  const auto generate = [&](const std::string& source_dir) {
    const fs::path out = dir / "version.cpp";
    fs::remove(out);
    EXPECT_EQ(run_child(IMP_CMAKE_COMMAND,
                        {"-DIN=" + std::string(IMP_SOURCE_DIR) + "/common/src/version.cpp.in",
                         "-DOUT=" + out.string(), "-DVERSION=9.8.7", "-DSOURCE_DIR=" + source_dir,
                         "-DGIT=" IMP_GIT_EXECUTABLE, "-P",
                         std::string(IMP_SOURCE_DIR) + "/common/version_id.cmake"},
                        (dir / "cmake.log").string()),
              0)
        << read_text((dir / "cmake.log").string());
    const std::string text = read_text(out.string());
    std::smatch m;
    EXPECT_TRUE(std::regex_search(text, m, std::regex("build_id\\(\\) \\{ return \"([^\"]*)\"")))
        << text;
    EXPECT_NE(text.find("\"9.8.7\""), std::string::npos) << text;
    return m.size() > 1 ? m[1].str() : std::string();
  };
  const fs::path outside = dir / "not-a-checkout";
  fs::create_directories(outside);
  EXPECT_EQ(generate(outside.string()), "unknown");

  if (std::string(IMP_GIT_EXECUTABLE).empty() ||
      !fs::exists(fs::path(IMP_SOURCE_DIR) / ".git")) {
    GTEST_SKIP() << "the source tree is not a git checkout (or git is missing): only 'unknown' "
                    "could be checked";
  }
  const std::string id = generate(IMP_SOURCE_DIR);
  // HEAD now (the id names the commit as an abbreviated hash, maybe after a tag and with -dirty).
  EXPECT_EQ(run_child(IMP_GIT_EXECUTABLE, {"-C", IMP_SOURCE_DIR, "rev-parse", "HEAD"},
                      (dir / "head.log").string()),
            0);
  const std::string head = read_text((dir / "head.log").string()).substr(0, 40);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(id, m, std::regex("(?:^|-g)([0-9a-f]{7,40})(?:-dirty)?$"))) << id;
  EXPECT_EQ(head.rfind(m[1].str(), 0), 0u) << "id " << id << " is not HEAD " << head;
  fs::remove_all(dir);
}

// Units in the episode record's header (docs/conventions.md), columns in their old order.
TEST(Units, EpisodeCsvHeaderNamesEveryColumnsUnit) {
  const fs::path dir = temp_dir("imp_units");
  const std::string csv = (dir / "episode.csv").string();
  ASSERT_EQ(run_child(IMP_CLI_PATH,
                      {"episode", "--scene", std::string(IMP_SOURCE_DIR) +
                                                 "/deploy/scenes/paper-config1.json",
                       "--trajectory", std::string(IMP_SOURCE_DIR) +
                                           "/deploy/trajectories/paper-config1.json",
                       "--csv", csv},
                      (dir / "episode.log").string()),
            0)
      << read_text((dir / "episode.log").string());
  const std::string text = read_text(csv);
  const std::string header = text.substr(0, text.find('\n'));
  std::string expected = "time_s";
  for (const char* field : {"q_target.", "q.", "qd.", "torque."}) {
    const std::string unit = std::string(field) == "qd."       ? "_rad_per_s"
                             : std::string(field) == "torque." ? "_Nm"
                                                               : "_rad";
    for (const char* joint : {"J0", "J1", "J2"}) expected += "," + std::string(field) + "arm." + joint + unit;
  }
  expected += ",force_x_N,force_y_N,force_z_N,spring_elongation_m,spring_energy_J,"
              "joint_spring_energy_J,power_W,energy_transferred_J";
  EXPECT_EQ(header, expected);
  fs::remove_all(dir);
}
