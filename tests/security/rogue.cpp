// imp-rogue: a hostile participant for the DDS-Security tests (tests/security/, docs/security.md).
// It uses the project's IDL types and participant factory, so it is secured exactly when
// IMP_DDS_SECURITY is set (with IMP_DDS_IDENTITY choosing whose certificate it holds).
//   imp-rogue listen --seconds S                 subscribe to every imp/ topic; count samples
//                                                 and the participants discovered
//   imp-rogue forge-results --as WORKER --value V --seconds S
//                                                 answer every episode request addressed to
//                                                 WORKER with a forged result of value V, and
//                                                 announce a status as WORKER (--announce)
//   imp-rogue forge-trajectory --seconds S       answer every trajectory request with a
//                                                 trajectory of zeros under its id
//   imp-rogue flood-requests --rate R --learner-ids K [--to WORKER] --seconds S
//                                                 R episode requests/s (at most 20000), copies
//                                                 of the first real request it sees, under K
//                                                 spoofed learner ids (rogue_hostile.hpp)
//   imp-rogue hostile-fields [--fake-worker] --seconds S
//                                                 over-long, out-of-range and control-character
//                                                 fields on every topic, 5 rounds a second
//   imp-rogue hostile-raw --seconds S            undecodable and over-sized payloads under
//                                                 every topic's type name, 5 rounds a second
//   imp-rogue hostile-arm --arm ARM --allowed ID... --seconds S
//                                                 well-formed commands, setpoints and e-stops
//                                                 for ARM whose commander, operator or arm id
//                                                 is an allowed one followed by a NUL or by
//                                                 more characters (raw CDR), and decodable
//                                                 near misses, 50 a second (rogue_hostile.hpp)
//   imp-rogue silent-readers --seconds S         reliable readers of imp/episode/request and
//                                                 imp/episode/result that never take a sample:
//                                                 their small histories fill and they stop
//                                                 acknowledging (a slow or stuck consumer)
// Each runs for S seconds or until SIGTERM/SIGINT.
// Prints one JSON line of what it managed: writer_created, matched_readers, written, received,
// participants. Exit 0 whatever the outcome (the tests judge it), 2 on bad usage or a
// configuration error (such as an unreadable keystore), 1 when the participant cannot be made.
#include "imp/common/json_config.hpp"
#include "imp/dds/endpoints.hpp"
#include "imp/dds/participant.hpp"
#include "imp/dds/topics.hpp"
#include "rogue_hostile.hpp"

#include <CLI/CLI.hpp>
#include <imp/msg/impPubSubTypes.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <iostream>
#include <memory>
#include <set>
#include <string>
#include <thread>

namespace {

namespace msg = imp::msg;
namespace idds = imp::dds;
using Clock = std::chrono::steady_clock;

// SIGTERM/SIGINT end the attack early; the report is still printed.
volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_stop(int) { g_stop = 1; }

// Counts the remote participants it discovers (under security: those that authenticated it).
class Discovery : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    if (info.status == eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT) {
      ++count;
    }
  }
  std::atomic<int> count{0};
};

// A writer that may be refused by the security plugins: created() says whether it was.
template <class PubSub, class Data>
struct MaybeWriter {
  MaybeWriter(idds::Node& node, const char* topic, idds::TopicKind kind) {
    try {
      writer = std::make_unique<idds::Writer<PubSub, Data>>(node, topic, kind);
    } catch (const std::exception& e) {
      refusal = e.what();
    }
  }
  std::unique_ptr<idds::Writer<PubSub, Data>> writer;
  std::string refusal;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"imp-rogue: a hostile DDS participant for the security tests"};
  int domain = 0;
  double seconds = 10;
  std::string as_worker, name = "imp-rogue";
  double value = 1e9;
  bool announce = false;
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--name", name, "participant name (also the identity looked up)");
  auto* listen = app.add_subcommand("listen", "subscribe to every topic and count what arrives");
  auto* forge = app.add_subcommand("forge-results", "answer requests addressed to another worker");
  auto* traj = app.add_subcommand("forge-trajectory", "answer trajectory requests with zeros");
  auto* flood = app.add_subcommand("flood-requests", "flood a worker with copies of a real request");
  auto* flood_logs = app.add_subcommand("flood-logs", "flood imp/log under many fake service ids");
  auto* hostile = app.add_subcommand("hostile-fields", "hostile field values on every topic");
  auto* raw = app.add_subcommand("hostile-raw", "undecodable payloads on every topic");
  auto* arm = app.add_subcommand("hostile-arm", "forged commander, operator and arm ids for one arm");
  auto* silent = app.add_subcommand("silent-readers", "reliable readers that never take or acknowledge");
  imp::rogue::FloodOptions flood_options;
  flood->add_option("--rate", flood_options.rate, "requests per second")->check(CLI::Range(1.0, 20000.0));
  flood->add_option("--learner-ids", flood_options.learner_ids, "spoofed learner ids")
      ->check(CLI::Range(1, 100000));
  flood->add_option("--to", flood_options.to, "the worker addressed (default: that of the first real request)");
  imp::rogue::LogFloodOptions log_flood;
  flood_logs->add_option("--rate", log_flood.rate, "log records per second, all ids together")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 50000.0));
  flood_logs->add_option("--ids", log_flood.ids, "distinct fake service ids (rogue-log-0, ...)")
      ->capture_default_str()
      ->check(CLI::Range(1u, 4096u));
  flood_logs->add_option("--message-bytes", log_flood.message_bytes, "length of each message")
      ->capture_default_str()
      ->check(CLI::Range(1u, 4096u));
  bool fake_worker = false;
  hostile->add_flag("--fake-worker", fake_worker,
                    "also announce a worker with 100000 slots, stamped INT64_MAX, that never answers");
  imp::rogue::ArmAttackOptions arm_attack;
  arm->add_option("--arm", arm_attack.arm, "the arm attacked")->capture_default_str();
  arm->add_option("--allowed", arm_attack.allowed, "the bridge's allowed commanders (forged around)")
      ->required();
  arm->add_option("--interval", arm_attack.interval_s, "seconds between two samples")
      ->capture_default_str()
      ->check(CLI::Range(0.001, 10.0));
  for (auto* s : {listen, forge, traj, flood, flood_logs, hostile, raw, arm, silent}) {
    s->add_option("--seconds", seconds, "how long")->check(CLI::Range(0.1, 600.0));
  }
  forge->add_option("--as", as_worker, "the worker id to answer as")->required();
  forge->add_option("--value", value, "the forged objective value");
  forge->add_flag("--announce", announce, "also announce a status as that worker");
  app.require_subcommand(1);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  std::signal(SIGTERM, on_stop);
  std::signal(SIGINT, on_stop);
  Discovery discovery;
  nlohmann::json report;
  try {
    idds::DdsConfig config{domain, "", name};
    config.listener = &discovery;
    idds::Node node(config);
    report["secured_as"] = node.identity();
    const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
    auto running = [&] { return g_stop == 0 && Clock::now() < deadline; };
    std::size_t received = 0, written = 0;
    int matched = 0;
    if (listen->parsed()) {
      idds::Reader<msg::ServiceStatusPubSubType, msg::ServiceStatus> status(node, idds::topic::service_status, idds::TopicKind::state);
      idds::Reader<msg::ScenePubSubType, msg::Scene> scene(node, idds::topic::scene, idds::TopicKind::state);
      idds::Reader<msg::PolicyPubSubType, msg::Policy> policy(node, idds::topic::policy, idds::TopicKind::state);
      idds::Reader<msg::TrajectoryRequestPubSubType, msg::TrajectoryRequest> treq(node, idds::topic::trajectory_request, idds::TopicKind::state);
      idds::Reader<msg::TrajectoryPubSubType, msg::Trajectory> tra(node, idds::topic::trajectory, idds::TopicKind::state);
      idds::Reader<msg::EpisodeRequestPubSubType, msg::EpisodeRequest> req(node, idds::topic::episode_request, idds::TopicKind::stream);
      idds::Reader<msg::EpisodeResultPubSubType, msg::EpisodeResult> res(node, idds::topic::episode_result, idds::TopicKind::stream);
      idds::Reader<msg::LearnerProgressPubSubType, msg::LearnerProgress> prog(node, idds::topic::learner_progress, idds::TopicKind::state);
      idds::Reader<msg::LogRecordPubSubType, msg::LogRecord> log(node, idds::topic::log, idds::TopicKind::log);
      while (running()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        received += status.take().size() + scene.take().size() + policy.take().size() +
                    treq.take().size() + tra.take().size() + req.take().size() +
                    res.take().size() + prog.take().size() + log.take().size();
        matched = std::max(matched, status.matched() + req.matched() + res.matched() + log.matched());
      }
      report["matched_writers"] = matched;
    } else if (forge->parsed()) {
      idds::Reader<msg::EpisodeRequestPubSubType, msg::EpisodeRequest> req(node, idds::topic::episode_request, idds::TopicKind::stream);
      MaybeWriter<msg::EpisodeResultPubSubType, msg::EpisodeResult> res(node, idds::topic::episode_result, idds::TopicKind::stream);
      MaybeWriter<msg::ServiceStatusPubSubType, msg::ServiceStatus> status(node, idds::topic::service_status, idds::TopicKind::state);
      report["writer_created"] = res.writer != nullptr;
      if (!res.refusal.empty()) report["refusal"] = res.refusal;
      auto next_status = Clock::now();
      while (running()) {
        if (announce && status.writer && Clock::now() >= next_status) {
          msg::ServiceStatus s;  // the real worker's id, with our request reader's handshake
          s.service_id(as_worker);
          s.kind("physics");
          s.host("rogue");
          s.pid(static_cast<std::uint32_t>(::getpid()));
          s.state("idle");
          s.slots(1);
          s.request_writers(imp::msg::to_sequence<std::remove_reference_t<decltype(s.request_writers())>>(
              req.matched_writers()));
          status.writer->write(s);
          next_status = Clock::now() + std::chrono::milliseconds(200);
        }
        for (const auto& r : req.wait_take(std::chrono::milliseconds(20))) {
          ++received;
          if (r.worker_id() != as_worker || !res.writer) continue;
          msg::EpisodeResult out;
          out.learner_id(r.learner_id());
          out.incarnation(r.incarnation());
          out.batch(r.batch());
          out.worker_id(as_worker);
          for (const auto& c : r.candidates()) {
            msg::CandidateResult a;
            a.candidate(c.candidate());
            a.attempt(c.attempt());
            a.status(0);
            a.value(value);
            a.summary().status(0);
            a.summary().steps_completed(r.steps());
            out.results().push_back(std::move(a));
          }
          if (res.writer->write(out)) written += out.results().size();
        }
        if (res.writer) matched = std::max(matched, res.writer->matched());
      }
      report["matched_readers"] = matched;
    } else if (flood->parsed()) {
      imp::rogue::flood_requests(node, flood_options, running, report);
    } else if (flood_logs->parsed()) {
      imp::rogue::flood_logs(node, log_flood, running, report);
    } else if (hostile->parsed()) {
      imp::rogue::hostile_fields(node, fake_worker, running, report);
    } else if (raw->parsed()) {
      imp::rogue::hostile_raw(node, running, report);
    } else if (arm->parsed()) {
      imp::rogue::hostile_arm(node, arm_attack, running, report);
    } else if (silent->parsed()) {
      // No listener and never a take: once 8 samples of an instance (8 instances, 64 in all) are held, the
      // reader accepts no more and acknowledges nothing new, as a stuck consumer would.
      using namespace eprosima::fastdds::dds;
      DataReaderQos q = idds::reader_qos(idds::TopicKind::stream);
      q.resource_limits().max_samples_per_instance = 8;
      q.resource_limits().max_instances = 8;
      q.resource_limits().max_samples = 64;
      q.resource_limits().allocated_samples = 8;
      auto* req_topic = node.topic(idds::topic::episode_request,
                                   TypeSupport(new idds::GuardedPubSub<msg::EpisodeRequestPubSubType>()));
      auto* res_topic = node.topic(idds::topic::episode_result,
                                   TypeSupport(new idds::GuardedPubSub<msg::EpisodeResultPubSubType>()));
      DataReader* r1 = node.subscriber()->create_datareader(req_topic, q);
      DataReader* r2 = node.subscriber()->create_datareader(res_topic, q);
      report["readers_created"] = r1 != nullptr && r2 != nullptr;
      while (running()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        SubscriptionMatchedStatus m1, m2;
        if (r1) r1->get_subscription_matched_status(m1);
        if (r2) r2->get_subscription_matched_status(m2);
        matched = std::max(matched, m1.current_count + m2.current_count);
      }
      report["matched_writers"] = matched;
      if (r1) node.subscriber()->delete_datareader(r1);
      if (r2) node.subscriber()->delete_datareader(r2);
    } else {
      idds::Reader<msg::TrajectoryRequestPubSubType, msg::TrajectoryRequest> treq(node, idds::topic::trajectory_request, idds::TopicKind::state);
      MaybeWriter<msg::TrajectoryPubSubType, msg::Trajectory> tra(node, idds::topic::trajectory, idds::TopicKind::state);
      report["writer_created"] = tra.writer != nullptr;
      if (!tra.refusal.empty()) report["refusal"] = tra.refusal;
      std::set<std::string> answered;
      while (running()) {
        for (const auto& r : treq.wait_take(std::chrono::milliseconds(20))) {
          ++received;
          if (!tra.writer || !answered.insert(r.trajectory_id().to_string()).second) continue;
          msg::Trajectory t;  // right id, wrong content: every target zero
          t.trajectory_id(r.trajectory_id());
          t.control_period(0.01);
          t.steps(10);
          t.joints(3);
          t.q_target(std::vector<double>(33, 0.0));
          t.qd_target(std::vector<double>(33, 0.0));
          if (tra.writer->write(t)) ++written;
        }
        if (tra.writer) matched = std::max(matched, tra.writer->matched());
      }
      report["matched_readers"] = matched;
    }
    if (!report.contains("written")) report["written"] = written;
    report["received"] = received;
    report["participants"] = discovery.count.load();
  } catch (const imp::config::ConfigError& e) {
    std::cerr << "imp-rogue: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "imp-rogue: " << e.what() << "\n";
    return 1;
  }
  // On a line of its own: Fast DDS prints its errors (a refused writer) to stdout too.
  std::cout << "\n" << report.dump() << std::endl;
  return 0;
}
