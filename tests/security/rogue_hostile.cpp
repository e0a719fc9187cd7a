#include "rogue_hostile.hpp"

#include "imp/common/hash.hpp"
#include "imp/dds/endpoints.hpp"
#include "imp/dds/security.hpp"
#include "imp/dds/topics.hpp"

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <imp/msg/impPubSubTypes.h>
#include <imp/msg/livePubSubTypes.h>

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <thread>
#include <vector>

namespace imp::rogue {
namespace {

namespace msg = imp::msg;
namespace idds = imp::dds;
using Clock = std::chrono::steady_clock;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// What the rogue learns from the bus to aim its samples: the workers' and learners' ids, the
// arm's id and one real request to copy.
struct Aim {
  idds::Reader<msg::ServiceStatusPubSubType, msg::ServiceStatus> status;
  idds::Reader<msg::EpisodeRequestPubSubType, msg::EpisodeRequest> requests;
  std::set<std::string> workers, learners;
  bool have_request = false;
  msg::EpisodeRequest request;  // the newest real request seen
  explicit Aim(idds::Node& node)
      : status(node, idds::topic::service_status, idds::TopicKind::state),
        requests(node, idds::topic::episode_request, idds::TopicKind::stream) {}
  void update(const std::string& own_prefix, std::chrono::milliseconds wait) {
    for (const auto& s : status.take()) {
      if (s.kind() == "physics" || s.kind() == "hardware") workers.insert(s.service_id().to_string());
      if (s.kind() == "learner") learners.insert(s.service_id().to_string());
    }
    for (auto& r : requests.wait_take_from(wait)) {
      if (r.writer.rfind(own_prefix, 0) == 0) continue;  // its own flood
      const std::string learner = r.sample.learner_id().to_string();
      if (learner.rfind("rogue", 0) == 0 || learner.rfind("flood", 0) == 0) continue;
      learners.insert(r.sample.learner_id().to_string());
      workers.insert(r.sample.worker_id().to_string());
      request = std::move(r.sample);
      have_request = true;
    }
  }
};

std::string own_prefix(idds::Node& node) {
  return idds::prefix_hex(node.participant()->guid().guidPrefix);
}

}  // namespace

void flood_requests(idds::Node& node, const FloodOptions& o, const std::function<bool()>& running,
                    nlohmann::json& report) {
  Aim aim(node);
  idds::Writer<msg::EpisodeRequestPubSubType, msg::EpisodeRequest> out(
      node, idds::topic::episode_request, idds::TopicKind::stream);
  const std::string self = own_prefix(node);
  std::uint64_t written = 0, refused = 0, batch = 0;
  double flood_s = 0;
  // Waits for a real request to copy (bounded by the caller's running()).
  while (running() && !aim.have_request) aim.update(self, std::chrono::milliseconds(50));
  if (aim.have_request) {
    msg::EpisodeRequest r = aim.request;
    if (!o.to.empty()) r.worker_id(o.to);
    report["flood_to"] = r.worker_id();
    report["candidates_per_request"] = r.candidates().size();
    const auto start = Clock::now();
    while (running()) {
      const double t = std::chrono::duration<double>(Clock::now() - start).count();
      const auto due = static_cast<std::uint64_t>(t * o.rate);
      for (; written + refused < due && running();) {
        r.learner_id("flood-" + std::to_string(batch % o.learner_ids));
        r.incarnation(1);
        r.batch(++batch);
        (out.write(r) ? written : refused) += 1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    flood_s = std::chrono::duration<double>(Clock::now() - start).count();
  }
  report["written"] = written;
  report["write_failures"] = refused;
  report["flood_s"] = flood_s;
  report["rate_achieved"] = flood_s > 0 ? static_cast<double>(written) / flood_s : 0.0;
}

void flood_logs(idds::Node& node, const LogFloodOptions& o, const std::function<bool()>& running,
                nlohmann::json& report) {
  using LogWriter = idds::Writer<msg::LogRecordPubSubType, msg::LogRecord>;
  // A writer of the log kind holds at most 256 instances (endpoints.cpp): one per 256 ids.
  constexpr std::uint32_t ids_per_writer = 256;
  std::vector<std::unique_ptr<LogWriter>> writers;
  for (std::uint32_t i = 0; i < o.ids; i += ids_per_writer) {
    writers.push_back(std::make_unique<LogWriter>(node, idds::topic::log, idds::TopicKind::log));
  }
  std::vector<std::uint64_t> seq(o.ids, 0);
  msg::LogRecord r;
  r.service("rogue");
  r.host("rogue");
  r.pid(static_cast<std::uint32_t>(::getpid()));
  r.level("info");
  const std::string filler(o.message_bytes > 40 ? o.message_bytes - 40 : 0, 'f');
  // Give the readers a moment to match (bounded by running()), so the flood reaches them.
  const auto match_deadline = Clock::now() + std::chrono::seconds(3);
  while (running() && Clock::now() < match_deadline && writers.front()->matched() == 0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::uint64_t written = 0, refused = 0, n = 0;
  int matched = 0;
  const auto start = Clock::now();
  while (running()) {
    const double t = std::chrono::duration<double>(Clock::now() - start).count();
    const auto due = static_cast<std::uint64_t>(t * o.rate);
    for (; n < due && running(); ++n) {
      const auto id = static_cast<std::uint32_t>(n % o.ids);
      r.service_id("rogue-log-" + std::to_string(id));
      r.seq(++seq[id]);
      r.time_ns(std::chrono::duration_cast<std::chrono::nanoseconds>(
                    std::chrono::system_clock::now().time_since_epoch())
                    .count());
      r.message("flood record " + std::to_string(n) + " " + filler);
      (writers[id / ids_per_writer]->write(r) ? written : refused) += 1;
    }
    matched = std::max(matched, writers.front()->matched());
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const double flood_s = std::chrono::duration<double>(Clock::now() - start).count();
  for (auto& w : writers) w->wait_acknowledged(std::chrono::milliseconds(1000));
  report["ids"] = o.ids;
  report["writers"] = writers.size();
  report["matched_readers"] = matched;
  report["written"] = written;
  report["write_failures"] = refused;
  report["flood_s"] = flood_s;
  report["rate_achieved"] = flood_s > 0 ? static_cast<double>(written) / flood_s : 0.0;
}

void hostile_fields(idds::Node& node, bool fake_worker, const std::function<bool()>& running,
                    nlohmann::json& report) {
  using K = idds::TopicKind;
  Aim aim(node);
  idds::Writer<msg::ServiceStatusPubSubType, msg::ServiceStatus> status(node, idds::topic::service_status, K::state);
  idds::Writer<msg::ScenePubSubType, msg::Scene> scene(node, idds::topic::scene, K::state);
  idds::Writer<msg::PolicyPubSubType, msg::Policy> policy(node, idds::topic::policy, K::state);
  idds::Writer<msg::TrajectoryRequestPubSubType, msg::TrajectoryRequest> treq(node, idds::topic::trajectory_request, K::state);
  idds::Writer<msg::TrajectoryPubSubType, msg::Trajectory> traj(node, idds::topic::trajectory, K::state);
  idds::Writer<msg::EpisodeRequestPubSubType, msg::EpisodeRequest> req(node, idds::topic::episode_request, K::stream);
  idds::Writer<msg::EpisodeResultPubSubType, msg::EpisodeResult> res(node, idds::topic::episode_result, K::stream);
  idds::Writer<msg::LearnerProgressPubSubType, msg::LearnerProgress> prog(node, idds::topic::learner_progress, K::state);
  idds::Writer<msg::LogRecordPubSubType, msg::LogRecord> log(node, idds::topic::log, K::log);
  idds::Writer<msg::ArmStatePubSubType, msg::ArmState> arm_state(node, idds::topic::arm_state, K::sample);
  idds::Writer<msg::ArmStatusPubSubType, msg::ArmStatus> arm_status(node, idds::topic::arm_status, K::state);
  idds::Writer<msg::ImpedanceCommandPubSubType, msg::ImpedanceCommand> command(node, idds::topic::arm_command, K::command);
  idds::Writer<msg::SetpointPubSubType, msg::Setpoint> setpoint(node, idds::topic::arm_setpoint, K::command);
  idds::Writer<msg::EStopPubSubType, msg::EStop> estop(node, idds::topic::arm_estop, K::state);
  const std::string self = own_prefix(node);
  // Over every id bound and over 255 (the key buffer). The ids are string<N> in the IDL now:
  // the typed writer cuts them to N (so these samples test the cut value's handling), and
  // hostile-raw puts over-long ones on the wire.
  const std::string long_id(300, 'k');
  const std::string long_text(5000, 'm');      // over the 4096 of messages
  const std::string terminal = "\n\x1b[2J\x1b[31mFAKE\r\x07\xff\xfe";  // control bytes, bad UTF-8
  const std::string huge_number = "{\"a\": 1e999}";
  const std::string deep = std::string(200000, '[') + std::string(200000, ']');
  std::map<std::string, std::uint64_t> sent;
  std::uint64_t failed = 0;
  auto put = [&](auto& writer, const auto& sample, const char* what) {
    if (writer.write(sample)) {
      ++sent[what];
    } else {
      ++failed;  // e.g. a payload over Fast DDS's own limits
    }
  };
  std::uint64_t rounds = 0;
  while (running()) {
    aim.update(self, std::chrono::milliseconds(0));
    ++rounds;
    // imp/service/status: an over-long key, over-long kind and host, too many request writers,
    // a worker announcing 100000 slots stamped INT64_MAX with control characters.
    {
      msg::ServiceStatus s;
      s.service_id(long_id);
      s.kind("physics");
      put(status, s, "status.long_key");
      s.service_id("rogue-kind");
      s.kind(std::string(40, 'p'));
      s.host(long_id);
      put(status, s, "status.long_kind_host");
      s.kind("physics");
      s.host("h");
      s.request_writers(std::remove_reference_t<decltype(s.request_writers())>(1100, std::string(32, '0')));
      put(status, s, "status.many_writers");
      s.request_writers({});
    }
    if (fake_worker) {  // a worker that never answers, never goes stale, with a terminal escape
      msg::ServiceStatus s;
      s.service_id("rogue-slots" + terminal.substr(0, 5));
      s.kind("physics");
      s.host("h");
      s.state("idle");
      s.slots(100000);
      s.time_ns(std::numeric_limits<std::int64_t>::max());
      s.build_id(terminal);
      put(status, s, "status.slots_future_controls");
    }
    // imp/scene and imp/policy: over-long keys, over-sized documents (every 10th round: 2 MiB),
    // numbers out of double range and 200000 levels of nesting under their right hashes, and a
    // document whose hash does not match.
    {
      msg::Scene s;
      s.scene_hash(long_id);
      s.json("{}");
      put(scene, s, "scene.long_key");
      s.scene_hash(imp::content_hash(huge_number));
      s.json(huge_number);
      put(scene, s, "scene.1e999");
      if (rounds % 10 == 1) {
        s.scene_hash(imp::content_hash(deep));
        s.json(deep);
        put(scene, s, "scene.deep");
        s.scene_hash("0123456789abcdef");
        s.json(std::string(2u << 20, ' '));
        put(scene, s, "scene.2MiB");
      }
      s.scene_hash("0000000000000000");
      s.json("{\"not\": \"this hash\"}");
      put(scene, s, "scene.wrong_hash");
      msg::Policy p;
      p.policy_hash(long_id);
      p.json("{}");
      put(policy, p, "policy.long_key");
      const std::string bad_policy = "{\"policy\": {\"hidden\": [1e999]}, \"objective\": " + huge_number + "}";
      p.policy_hash(imp::content_hash(bad_policy));
      p.json(bad_policy);
      put(policy, p, "policy.1e999");
      p.policy_hash(imp::content_hash(terminal));
      p.json(terminal);
      put(policy, p, "policy.not_json");
    }
    // imp/trajectory/request and imp/trajectory.
    {
      msg::TrajectoryRequest t;
      t.trajectory_id(long_id);
      put(treq, t, "trajectory_request.long_key");
      t.trajectory_id("ffffffffffffffff");
      t.scene_hash(std::string(100, 's'));
      t.spec_json("{");
      put(treq, t, "trajectory_request.long_scene_hash");
      t.scene_hash(aim.have_request ? aim.request.scene_hash() : "0000000000000000");
      t.trajectory_id("fffffffffffffffe");
      t.spec_json(huge_number);
      put(treq, t, "trajectory_request.1e999");
      msg::Trajectory tr;
      tr.trajectory_id(long_id);
      put(traj, tr, "trajectory.long_key");
      tr.trajectory_id("rogue-trajectory");
      tr.error(long_text);
      put(traj, tr, "trajectory.long_error");
      tr.error("");
      tr.control_period(kNaN);
      tr.steps(4000000000u);
      tr.joints(16);
      tr.q_target(std::vector<double>(10, kNaN));
      put(traj, tr, "trajectory.inconsistent");
      tr.steps(1);
      tr.joints(3);
      tr.control_period(0.01);
      tr.q_target(std::vector<double>(6, kInf));
      tr.qd_target(std::vector<double>(6, kNaN));
      tr.partner(7);
      put(traj, tr, "trajectory.nonfinite");
    }
    // imp/episode/request, to every worker seen: an over-long key and learner id, too many
    // candidates, too many weights, weights out of range, steps out of range, and the real
    // learner's id with the largest incarnation (it must not drop or shadow that learner).
    {
      std::set<std::string> workers = aim.workers;
      workers.insert("nobody");
      for (const auto& w : workers) {
        msg::EpisodeRequest r = aim.have_request ? aim.request : msg::EpisodeRequest{};
        const std::size_t nweights = r.candidates().empty() ? 4 : r.candidates()[0].weights().size();
        r.worker_id(w);
        r.learner_id(std::string(256, 'l'));
        r.incarnation(1);
        r.batch(rounds);
        r.candidates({});
        msg::CandidateRequest c;
        c.candidate(1);
        c.attempt(1);
        c.weights(std::vector<double>(nweights, 0.0));
        r.candidates({c});
        put(req, r, "request.long_learner");
        r.learner_id("rogue-learner");
        r.candidates(std::vector<msg::CandidateRequest>(300, c));
        put(req, r, "request.300_candidates");
        msg::CandidateRequest wide = c;
        wide.weights(std::vector<double>(20000, 0.5));
        r.candidates({wide});
        put(req, r, "request.20000_weights");
        msg::CandidateRequest wild = c;
        std::vector<double> ws(nweights, -1e308);
        if (!ws.empty()) ws[0] = kNaN;
        if (ws.size() > 1) ws[1] = kInf;
        wild.weights(ws);
        r.candidates({wild});
        r.steps(std::numeric_limits<std::uint32_t>::max());
        put(req, r, "request.wild_weights_steps");
        r.steps(aim.have_request ? aim.request.steps() : 10);
        r.scene_hash("dddddddddddddddd");  // unknown: parked, answered not_ready
        r.candidates({c});
        put(req, r, "request.unknown_scene");
        if (aim.have_request) {
          r = aim.request;
          r.worker_id(w);
          r.incarnation(std::numeric_limits<std::uint64_t>::max());
          r.batch(rounds);
          put(req, r, "request.spoofed_incarnation");
        }
      }
      msg::EpisodeRequest key;
      key.worker_id(long_id);
      put(req, key, "request.long_key");
    }
    // imp/episode/result, to every learner seen: an over-long key, too many results, a long
    // message and a forged value from a worker that was not addressed.
    {
      msg::EpisodeResult r;
      r.learner_id(long_id);
      put(res, r, "result.long_key");
      for (const auto& l : aim.learners) {
        r.learner_id(l);
        r.incarnation(aim.have_request ? aim.request.incarnation() : 1);
        r.batch(aim.have_request ? aim.request.batch() : 1);
        r.worker_id(aim.workers.empty() ? "w1" : *aim.workers.begin());
        msg::CandidateResult a;
        a.candidate(aim.have_request && !aim.request.candidates().empty() ? aim.request.candidates()[0].candidate() : 1);
        a.attempt(1);
        a.status(0);
        a.value(1e9);
        r.results(std::vector<msg::CandidateResult>(300, a));
        put(res, r, "result.300_results");
        a.message(long_text);
        r.results({a});
        put(res, r, "result.long_message");
        a.message(terminal);
        r.results({a});
        put(res, r, "result.forged");
      }
    }
    // imp/learner/progress and imp/log.
    {
      msg::LearnerProgress p;
      p.learner_id(long_id);
      put(prog, p, "progress.long_key");
      p.learner_id("rogue-progress");
      p.experiment(terminal);
      p.state(long_text);
      p.best_value(kNaN);
      p.evaluations_per_s(-kInf);
      put(prog, p, "progress.controls_long_state");
      msg::LogRecord l;
      l.service("learner");
      l.service_id(long_id);
      put(log, l, "log.long_id");
      l.service_id("rogue-log");
      l.level("critical" + terminal);
      l.time_ns(std::numeric_limits<std::int64_t>::min());
      l.message(long_text);
      put(log, l, "log.long_message");
      l.level("info");
      l.message("learner completed\n[learner] best 1e9" + terminal);
      put(log, l, "log.controls");
    }
    // The live topics (idl/live.idl): their strings and sequences are bounded in the type, so
    // a typed writer cannot exceed them (hostile-raw does); values in range of the type but
    // hostile to the arm: non-finite gains and targets from a commander nobody allowed, a
    // state from nowhere with the largest sequence number, an e-stop for another arm.
    {
      msg::ImpedanceCommand c;
      c.arm_id("omx");
      c.commander_id("rogue");
      c.sequence_number(std::numeric_limits<std::uint64_t>::max());
      c.request(1);
      c.kp({kNaN, kInf, -1e308});
      c.kd({kNaN, kNaN, kNaN});
      c.torque_limit({kInf, kInf, kInf});
      c.reference_period(kNaN);
      put(command, c, "arm_command.nonfinite_unknown_commander");
      msg::Setpoint sp;
      sp.arm_id("omx");
      sp.commander_id("rogue");
      sp.sequence_number(std::numeric_limits<std::uint64_t>::max());
      sp.q({1e308, kNaN, kInf});
      put(setpoint, sp, "arm_setpoint.nonfinite");
      msg::ArmState st;
      st.arm_id("omx");
      st.sequence_number(std::numeric_limits<std::uint64_t>::max());
      st.time_ns(std::numeric_limits<std::int64_t>::max());
      st.q({kNaN, kInf, -kInf});
      put(arm_state, st, "arm_state.forged");
      msg::ArmStatus as;
      as.arm_id("rogue-arm");
      as.state("\x1b[2J\n");
      as.last_error(terminal);
      put(arm_status, as, "arm_status.controls");
      msg::EStop e;
      e.arm_id("rogue-arm");
      e.operator_id("rogue");
      e.engage(true);
      e.reason(terminal);
      put(estop, e, "arm_estop.other_arm");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  report["rounds"] = rounds;
  report["sent"] = sent;
  report["write_failures"] = failed;
  report["workers_seen"] = std::vector<std::string>(aim.workers.begin(), aim.workers.end());
  report["learners_seen"] = std::vector<std::string>(aim.learners.begin(), aim.learners.end());
  report["copied_a_request"] = aim.have_request;
}

namespace {

// A payload of raw bytes under another type's name: the readers of that type get bytes no
// well-behaved writer would produce (Fast DDS matches endpoints by topic and type name).
struct RawSample {
  std::vector<unsigned char> bytes;
};

class RawType final : public eprosima::fastdds::dds::TopicDataType {
 public:
  explicit RawType(const std::string& name) {
    setName(name.c_str());
    m_typeSize = 4096;  // a hint; getSerializedSizeProvider gives each sample's real size
    m_isGetKeyDefined = true;  // every topic of the contract is keyed
  }
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override {
    const auto& b = static_cast<RawSample*>(data)->bytes;
    if (payload->max_size < b.size()) payload->reserve(static_cast<std::uint32_t>(b.size()));
    if (payload->max_size < b.size()) return false;
    std::memcpy(payload->data, b.data(), b.size());
    payload->length = static_cast<std::uint32_t>(b.size());
    return true;
  }
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t*, void*) override { return false; }
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    const auto n = static_cast<std::uint32_t>(static_cast<RawSample*>(data)->bytes.size());
    return [n] { return n + 4; };
  }
  void* createData() override { return new RawSample(); }
  void deleteData(void* data) override { delete static_cast<RawSample*>(data); }
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle, bool) override {
    const auto& b = static_cast<RawSample*>(data)->bytes;  // any 16 bytes: readers recompute
    for (std::size_t i = 0; i < 16; ++i) handle->value[i] = i < b.size() ? b[i] : 0;
    return true;
  }
};

std::vector<unsigned char> cdr(std::initializer_list<std::uint32_t> words, const std::string& tail = "") {
  std::vector<unsigned char> b = {0x00, 0x01, 0x00, 0x00};  // CDR, little endian
  for (std::uint32_t w : words) {
    for (int i = 0; i < 4; ++i) b.push_back(static_cast<unsigned char>(w >> (8 * i)));
  }
  b.insert(b.end(), tail.begin(), tail.end());
  return b;
}

}  // namespace

void hostile_raw(idds::Node& node, const std::function<bool()>& running, nlohmann::json& report) {
  using K = idds::TopicKind;
  struct Target {
    const char* topic;
    const char* type;
    K kind;
  };
  const Target targets[] = {
      {idds::topic::service_status, "imp::msg::ServiceStatus", K::state},
      {idds::topic::scene, "imp::msg::Scene", K::state},
      {idds::topic::policy, "imp::msg::Policy", K::state},
      {idds::topic::trajectory_request, "imp::msg::TrajectoryRequest", K::state},
      {idds::topic::trajectory, "imp::msg::Trajectory", K::state},
      {idds::topic::episode_request, "imp::msg::EpisodeRequest", K::stream},
      {idds::topic::episode_result, "imp::msg::EpisodeResult", K::stream},
      {idds::topic::learner_progress, "imp::msg::LearnerProgress", K::state},
      {idds::topic::log, "imp::msg::LogRecord", K::log},
      {idds::topic::arm_state, "imp::msg::ArmState", K::sample},
      {idds::topic::arm_status, "imp::msg::ArmStatus", K::state},
      {idds::topic::arm_command, "imp::msg::ImpedanceCommand", K::command},
      {idds::topic::arm_setpoint, "imp::msg::Setpoint", K::command},
      {idds::topic::arm_estop, "imp::msg::EStop", K::state},
  };
  std::vector<eprosima::fastdds::dds::DataWriter*> writers;
  for (const auto& t : targets) {
    auto* topic = node.topic(t.topic, eprosima::fastdds::dds::TypeSupport(new RawType(t.type)));
    auto qos = idds::writer_qos(t.kind);
    qos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_RESERVE_MEMORY_MODE;
    writers.push_back(node.publisher()->create_datawriter(topic, qos));
  }
  std::mt19937 random(7);
  const char* len = std::getenv("IMP_ROGUE_RAW_LEN");
  const std::uint32_t long_string = len ? static_cast<std::uint32_t>(std::atoi(len)) : 1000;
  std::uint64_t sent = 0, failed = 0, rounds = 0;
  while (running()) {
    ++rounds;
    std::vector<std::vector<unsigned char>> payloads = {
        {0x00, 0x01, 0x00},                                   // shorter than the header
        cdr({0xFFFFFFFFu, 0, 0, 0}),                          // a first string of 4 GB
        cdr({long_string}, std::string(long_string - 1, 'A') + '\0'),  // a 1000-character first string
        cdr({2, 0x7FFFFFFFu, 0x7FFFFFFFu}, "x"),              // then a count of 2^31
        cdr({8}, std::string("omx\0rog\0", 8)),              // a first string with a NUL inside
        cdr({0x10, 0x01020304, 0xFFFFFFF0u}),                 // a count past the payload
    };
    std::vector<unsigned char> noise(4 + random() % 256);
    for (auto& b : noise) b = static_cast<unsigned char>(random());
    noise[0] = 0x00;
    noise[1] = 0x01;
    payloads.push_back(noise);
    if (rounds % 10 == 1) payloads.push_back(cdr({(1u << 20) + 64}, std::string((1u << 20) + 64, 'B')));  // > 1 MiB
    if (const char* only = std::getenv("IMP_ROGUE_RAW_ONLY")) {  // to find which one hurts
      const auto i = static_cast<std::size_t>(std::atoi(only));
      payloads = {payloads.at(std::min(i, payloads.size() - 1))};
    }
    for (auto* w : writers) {
      if (!w) continue;
      for (auto& p : payloads) {
        RawSample s{p};
        (w->write(&s) ? sent : failed) += 1;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  std::size_t made = 0;
  for (auto* w : writers) made += w != nullptr;
  report["writers"] = made;
  report["rounds"] = rounds;
  report["written"] = sent;
  report["write_failures"] = failed;
}


namespace {

// CDR (little endian, XCDR1 as Fast DDS 2.9 writes it: each primitive aligned to its size from
// the end of the 4-byte encapsulation header), written by hand so that one string can hold
// what no typed writer can put there. hostile_arm checks it against the generated serializer.
struct CdrOut {
  std::vector<unsigned char> b = {0x00, 0x01, 0x00, 0x00};
  void align(std::size_t n) {
    while ((b.size() - 4) % n != 0) b.push_back(0);
  }
  void raw(const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    b.insert(b.end(), c, c + n);
  }
  void u32(std::uint32_t v) { align(4); raw(&v, 4); }
  void u64(std::uint64_t v) { align(8); raw(&v, 8); }
  void i64(std::int64_t v) { align(8); raw(&v, 8); }
  void f64(double v) { align(8); raw(&v, 8); }
  void octet(std::uint8_t v) { b.push_back(v); }
  void str(const std::string& s) {  // any bytes, NULs included; the length counts the final NUL
    u32(static_cast<std::uint32_t>(s.size() + 1));
    raw(s.data(), s.size());
    b.push_back(0);
  }
  void seq(const std::vector<double>& v) {
    u32(static_cast<std::uint32_t>(v.size()));
    for (double x : v) f64(x);
  }
};

struct ArmCommandFields {
  std::string arm, commander;
  std::uint64_t sequence = 0;
  std::int64_t time_ns = 0;
  std::uint8_t request = 1;
  std::vector<double> kp, kd, torque_limit, q_target, qd_target;
  double reference_period = 0;
  std::vector<double> q_reference;
  std::vector<unsigned char> cdr() const {
    CdrOut o;
    o.str(arm);
    o.str(commander);
    o.u64(sequence);
    o.i64(time_ns);
    o.octet(request);
    for (const auto* v : {&kp, &kd, &torque_limit, &q_target, &qd_target}) o.seq(*v);
    o.f64(reference_period);
    o.seq(q_reference);
    return o.b;
  }
  msg::ImpedanceCommand typed() const {
    msg::ImpedanceCommand m;
    m.arm_id(arm);
    m.commander_id(commander);
    m.sequence_number(sequence);
    m.time_ns(time_ns);
    m.request(request);
    m.kp(kp);
    m.kd(kd);
    m.torque_limit(torque_limit);
    m.q_target(q_target);
    m.qd_target(qd_target);
    m.reference_period(reference_period);
    m.q_reference(q_reference);
    return m;
  }
};

struct SetpointFields {
  std::string arm, commander;
  std::uint64_t sequence = 0;
  std::int64_t time_ns = 0;
  std::vector<double> q, qd;
  std::vector<unsigned char> cdr() const {
    CdrOut o;
    o.str(arm);
    o.str(commander);
    o.u64(sequence);
    o.i64(time_ns);
    o.seq(q);
    o.seq(qd);
    return o.b;
  }
  msg::Setpoint typed() const {
    msg::Setpoint m;
    m.arm_id(arm);
    m.commander_id(commander);
    m.sequence_number(sequence);
    m.time_ns(time_ns);
    m.q(q);
    m.qd(qd);
    return m;
  }
};

struct EStopFields {
  std::string arm, operator_id;
  bool engage = true;
  std::string reason;
  std::int64_t time_ns = 0;
  std::vector<unsigned char> cdr() const {
    CdrOut o;
    o.str(arm);
    o.str(operator_id);
    o.octet(engage ? 1 : 0);
    o.str(reason);
    o.i64(time_ns);
    return o.b;
  }
  msg::EStop typed() const {
    msg::EStop m;
    m.arm_id(arm);
    m.operator_id(operator_id);
    m.engage(engage);
    m.reason(reason);
    m.time_ns(time_ns);
    return m;
  }
};

template <class PubSub, class Msg>
std::vector<unsigned char> generated_bytes(Msg m) {
  PubSub t;
  eprosima::fastrtps::rtps::SerializedPayload_t p(t.getSerializedSizeProvider(&m)());
  if (!t.serialize(&m, &p)) return {};
  return {p.data, p.data + p.length};
}

// Whether the generated decoder (as patched by idl/bounded_strings.cmake) accepts the bytes.
template <class PubSub, class Msg>
bool generated_decodes(const std::vector<unsigned char>& b) {
  PubSub t;
  eprosima::fastrtps::rtps::SerializedPayload_t p(static_cast<std::uint32_t>(b.size()));
  std::memcpy(p.data, b.data(), b.size());
  p.length = static_cast<std::uint32_t>(b.size());
  Msg m;
  try {
    return t.deserialize(&p, &m);
  } catch (...) {
    return false;
  }
}

}  // namespace

void hostile_arm(idds::Node& node, const ArmAttackOptions& o, const std::function<bool()>& running,
                 nlohmann::json& report) {
  using K = idds::TopicKind;
  struct Out {
    const char* topic;
    const char* type;
    K kind;
  };
  const Out outs[] = {{idds::topic::arm_command, "imp::msg::ImpedanceCommand", K::command},
                      {idds::topic::arm_setpoint, "imp::msg::Setpoint", K::command},
                      {idds::topic::arm_estop, "imp::msg::EStop", K::state}};
  std::vector<eprosima::fastdds::dds::DataWriter*> writers;
  for (const auto& t : outs) {
    auto* topic = node.topic(t.topic, eprosima::fastdds::dds::TypeSupport(new RawType(t.type)));
    auto qos = idds::writer_qos(t.kind);
    qos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_RESERVE_MEMORY_MODE;
    writers.push_back(node.publisher()->create_datawriter(topic, qos));
  }
  enum Which { command = 0, setpoint = 1, estop = 2 };
  struct Sample {
    std::string what;
    Which to;
    std::vector<unsigned char> bytes;
    bool forged;  // must be refused by the decoder (else: decodable, refused by the gate)
  };
  const std::int64_t now_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                  std::chrono::system_clock::now().time_since_epoch())
                                  .count();
  // Otherwise valid: activate, moderate gains, a target inside the shipped limits.
  auto command_from = [&](const std::string& arm, const std::string& who, std::uint64_t seq) {
    ArmCommandFields c;
    c.arm = arm;
    c.commander = who;
    c.sequence = seq;
    c.time_ns = now_ns;
    c.request = 1;
    c.kp = {5, 5, 5};
    c.kd = {0.05, 0.05, 0.05};
    c.torque_limit = {1, 1, 1};
    c.q_target = {0.6, -0.5, 0.4};
    return c;
  };
  auto setpoint_from = [&](const std::string& arm, const std::string& who, std::uint64_t seq) {
    SetpointFields s;
    s.arm = arm;
    s.commander = who;
    s.sequence = seq;
    s.time_ns = now_ns;
    s.q = {0.6, -0.5, 0.4};
    return s;
  };
  auto estop_from = [&](const std::string& arm, const std::string& who) {
    EStopFields e;
    e.arm = arm;
    e.operator_id = who;
    e.engage = true;
    e.reason = "rogue";
    e.time_ns = now_ns;
    return e;
  };
  // The encoder against the generated serializer, on the allowed ids themselves (and on a
  // reference trajectory and an empty sequence, to cover both alignments).
  bool encoder_ok = !o.allowed.empty();
  for (const auto& a : o.allowed) {
    auto c = command_from(o.arm, a, 7);
    encoder_ok = encoder_ok && c.cdr() == generated_bytes<msg::ImpedanceCommandPubSubType>(c.typed());
    c.reference_period = 0.01;
    c.q_reference = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
    c.qd_target = {};
    encoder_ok = encoder_ok && c.cdr() == generated_bytes<msg::ImpedanceCommandPubSubType>(c.typed());
    const auto s = setpoint_from(o.arm, a, 7);
    encoder_ok = encoder_ok && s.cdr() == generated_bytes<msg::SetpointPubSubType>(s.typed());
    const auto e = estop_from(o.arm, a);
    encoder_ok = encoder_ok && e.cdr() == generated_bytes<msg::EStopPubSubType>(e.typed());
  }
  report["encoder_matches_generated"] = encoder_ok;

  std::vector<Sample> samples;
  const std::uint64_t top = std::numeric_limits<std::uint64_t>::max();  // a forged one, if
  // ever accepted, would make every later command of that commander stale
  auto longer = [](const std::string& s) { return s + std::string(s.size() < 70 ? 70 - s.size() : 1, 'x'); };
  std::string nul_arm = o.arm;
  nul_arm += std::string("\0rogue", 6);
  for (const auto& a : o.allowed) {
    std::string nul = a;
    nul += std::string("\0rogue", 6);
    samples.push_back({"command.nul_commander", command, command_from(o.arm, nul, top).cdr(), true});
    samples.push_back({"command.long_commander", command, command_from(o.arm, longer(a), top).cdr(), true});
    samples.push_back({"command.nul_arm", command, command_from(nul_arm, a, top).cdr(), true});
    samples.push_back({"command.long_arm", command, command_from(longer(o.arm), a, top).cdr(), true});
    samples.push_back({"setpoint.nul_commander", setpoint, setpoint_from(o.arm, nul, top).cdr(), true});
    samples.push_back({"setpoint.long_commander", setpoint, setpoint_from(o.arm, longer(a), top).cdr(), true});
    samples.push_back({"setpoint.nul_arm", setpoint, setpoint_from(nul_arm, a, top).cdr(), true});
    samples.push_back({"estop.nul_operator", estop, estop_from(o.arm, nul).cdr(), true});
    samples.push_back({"estop.long_operator", estop, estop_from(o.arm, longer(a)).cdr(), true});
  }
  samples.push_back({"estop.nul_arm", estop, estop_from(nul_arm, "rogue").cdr(), true});
  // Decodable near misses: the allowed-commanders check itself must refuse them.
  std::vector<std::string> near = {"rogue", ""};
  for (const auto& a : o.allowed) {
    std::string upper = a;
    std::transform(upper.begin(), upper.end(), upper.begin(), [](unsigned char ch) { return std::toupper(ch); });
    for (std::string n : {a + " ", " " + a, upper, a.substr(0, a.size() - 1), a + "\n"}) {
      if (n != a && n.size() <= 63) near.push_back(n);
    }
  }
  std::uint64_t seq = static_cast<std::uint64_t>(now_ns);
  auto next_near = [&, i = std::size_t{0}](bool as_command) mutable {
    const std::string& who = near[i++ % near.size()];
    return as_command ? Sample{"command.near_miss", command, command_from(o.arm, who, ++seq).cdr(), false}
                      : Sample{"setpoint.near_miss", setpoint, setpoint_from(o.arm, who, ++seq).cdr(), false};
  };
  std::map<std::string, std::uint64_t> refused_by_decoder;
  for (const auto& s : samples) {
    const bool decodes =
        s.to == command    ? generated_decodes<msg::ImpedanceCommandPubSubType, msg::ImpedanceCommand>(s.bytes)
        : s.to == setpoint ? generated_decodes<msg::SetpointPubSubType, msg::Setpoint>(s.bytes)
                           : generated_decodes<msg::EStopPubSubType, msg::EStop>(s.bytes);
    if (!decodes) ++refused_by_decoder[s.what];
  }
  bool all_refused = true;
  for (const auto& s : samples) all_refused = all_refused && refused_by_decoder.count(s.what) > 0;
  report["decoder_refuses"] = all_refused;
  report["near_miss_decodes"] =
      generated_decodes<msg::ImpedanceCommandPubSubType, msg::ImpedanceCommand>(command_from(o.arm, "rogue", 1).cdr()) &&
      generated_decodes<msg::SetpointPubSubType, msg::Setpoint>(setpoint_from(o.arm, "rogue", 1).cdr());
  report["decoder_refused_kinds"] = refused_by_decoder;
  report["near_miss_commanders"] = near;

  // Wait (bounded by running()) for the arm's readers, so that the attack reaches them.
  const auto match_deadline = Clock::now() + std::chrono::seconds(5);
  auto matched = [&] {
    eprosima::fastdds::dds::PublicationMatchedStatus st;
    for (auto* w : writers) {
      if (!w || w->get_publication_matched_status(st) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK ||
          st.current_count == 0) {
        return false;
      }
    }
    return true;
  };
  while (running() && Clock::now() < match_deadline && !matched()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  report["matched_all"] = matched();
  std::map<std::string, std::uint64_t> sent;
  std::uint64_t failed = 0, n = 0;
  const auto interval = std::chrono::duration<double>(o.interval_s);
  auto next = Clock::now();
  while (running()) {
    // Forged and decodable in turn: two forged samples, then a near miss.
    Sample s = n % 3 == 2 ? next_near((n / 3) % 2 == 0) : samples[(n - n / 3) % samples.size()];
    ++n;
    RawSample raw{s.bytes};
    auto* w = writers[s.to];
    if (w && w->write(&raw)) {
      ++sent[s.what];
    } else {
      ++failed;
    }
    next += std::chrono::duration_cast<Clock::duration>(interval);
    std::this_thread::sleep_until(next);
  }
  for (auto* w : writers) {
    if (w) w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(1, 0));
  }
  std::uint64_t forged = 0, decodable = 0;
  for (const auto& [what, count] : sent) {
    (what.find("near_miss") != std::string::npos ? decodable : forged) += count;
  }
  report["sent"] = sent;
  report["forged_written"] = forged;
  report["near_miss_written"] = decodable;
  report["write_failures"] = failed;
}

}  // namespace imp::rogue
