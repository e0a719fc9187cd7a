// imp-physics, the real service on loopback DDS: the handshake (its status lists our request
// writer once matched); a malformed or out-of-range candidate gets an error result, one
// naming an unknown scene gets "not ready", and the worker keeps serving; a batch of
// candidates gets one result each, whose values equal the in-process evaluation bit for bit.
// Also: the project's participants are loopback-only by default.
#include "imp/common/hash.hpp"
#include "imp/dds/endpoints.hpp"
#include "imp/dds/service_runtime.hpp"
#include "imp/dds/topics.hpp"
#include "imp/generator/trajectory_message.hpp"
#include "imp/learner/experiment.hpp"
#include "imp_test_support.hpp"
#include "../unit/common/wire_payload.hpp"

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <gtest/gtest.h>
#include <imp/msg/impPubSubTypes.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <map>
#include <cmath>
#include <fstream>
#include <thread>

namespace {

using namespace imp;
using Clock = std::chrono::steady_clock;

constexpr int kDomain = 17;

// This process has DDS threads: between fork and exec only async-signal-safe calls, so the
// arguments are built before the fork.
pid_t start_worker(const std::string& id) {
  const std::string domain = std::to_string(kDomain);
  const pid_t pid = fork();
  if (pid == 0) {
    execl(IMP_PHYSICS_PATH, IMP_PHYSICS_PATH, "--domain", domain.c_str(), "--id", id.c_str(),
          "--log-level", "warn", static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

class WorkerService : public ::testing::Test {
 protected:
  void SetUp() override {
    imp::dds::ServiceOptions o;
    o.dds.domain = kDomain;
    o.id = "test-learner";
    o.log_level = "warn";
    rt_ = std::make_unique<imp::dds::ServiceRuntime>("learner", o);
    scenes_ = std::make_unique<SceneWriter>(rt_->node(), imp::dds::topic::scene, imp::dds::TopicKind::state);
    policies_ = std::make_unique<PolicyWriter>(rt_->node(), imp::dds::topic::policy,
                                               imp::dds::TopicKind::state);
    status_ = std::make_unique<StatusReader>(rt_->node(), imp::dds::topic::service_status,
                                             imp::dds::TopicKind::state);
    trajectories_ = std::make_unique<TrajectoryWriter>(rt_->node(), imp::dds::topic::trajectory,
                                                       imp::dds::TopicKind::state);
    requests_ = std::make_unique<RequestWriter>(rt_->node(), imp::dds::topic::episode_request,
                                                imp::dds::TopicKind::stream);
    results_ = std::make_unique<ResultReader>(rt_->node(), imp::dds::topic::episode_result,
                                              imp::dds::TopicKind::stream);
    worker_pid_ = start_worker(worker_);
    // The handshake: wait until the worker's status lists our request writer.
    const std::string mine = requests_->guid_hex();
    const auto until = Clock::now() + std::chrono::seconds(15);
    while (!confirmed_ && Clock::now() < until) {
      for (const auto& st : status_->wait_take(std::chrono::milliseconds(50))) {
        if (st.service_id() != worker_) continue;
        for (const auto& w : st.request_writers()) confirmed_ = confirmed_ || w == mine;
      }
    }
    ASSERT_TRUE(confirmed_) << "imp-physics did not confirm our request writer";
  }
  void TearDown() override {
    kill(worker_pid_, SIGTERM);
    int status = 0;
    waitpid(worker_pid_, &status, 0);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "worker did not stop cleanly";
  }

  // The result of `candidate`, waiting up to `seconds`; results for other candidates that
  // arrive meanwhile are kept for later calls.
  // One candidate's answer and what the sample that carried it says.
  struct Answer : msg::CandidateResult {
    Answer() = default;
    Answer(const msg::EpisodeResult& sample, const msg::CandidateResult& answer)
        : msg::CandidateResult(answer),
          worker_id(sample.worker_id()),
          batch(sample.batch()),
          answers_in_sample(sample.results().size()) {}
    std::string worker_id;
    std::uint64_t batch = 0;
    std::size_t answers_in_sample = 0;  ///< candidates answered by the same sample
  };
  std::optional<Answer> result_of(std::uint64_t candidate, double seconds) {
    const auto until = Clock::now() + std::chrono::duration<double>(seconds);
    for (;;) {
      auto it = received_.find(candidate);
      if (it != received_.end()) return it->second;
      if (Clock::now() >= until) return std::nullopt;
      for (auto& r : results_->wait_take(std::chrono::milliseconds(50))) {
        for (const auto& c : r.results()) {
          received_[c.candidate()] = Answer(r, c);
        }
      }
    }
  }
  std::map<std::uint64_t, Answer> received_;
  bool confirmed_ = false;

  using SceneWriter = imp::dds::Writer<msg::ScenePubSubType, msg::Scene>;
  using PolicyWriter = imp::dds::Writer<msg::PolicyPubSubType, msg::Policy>;
  using StatusReader = imp::dds::Reader<msg::ServiceStatusPubSubType, msg::ServiceStatus>;
  using TrajectoryWriter = imp::dds::Writer<msg::TrajectoryPubSubType, msg::Trajectory>;
  using RequestWriter = imp::dds::Writer<msg::EpisodeRequestPubSubType, msg::EpisodeRequest>;
  using ResultReader = imp::dds::Reader<msg::EpisodeResultPubSubType, msg::EpisodeResult>;
  std::unique_ptr<imp::dds::ServiceRuntime> rt_;
  std::unique_ptr<SceneWriter> scenes_;
  std::unique_ptr<PolicyWriter> policies_;
  std::unique_ptr<StatusReader> status_;
  std::unique_ptr<TrajectoryWriter> trajectories_;
  std::unique_ptr<RequestWriter> requests_;
  std::unique_ptr<ResultReader> results_;
  std::string worker_ = "worker-under-test";
  pid_t worker_pid_ = -1;
};

TEST_F(WorkerService, BadCandidatesGetErrorResultsAndTheWorkerKeepsServing) {
  learn::ExperimentSpec spec =
      learn::load_experiment(test::asset_path("experiments/tiny-config1.json"));
  learn::ExperimentSetup setup(spec);
  const std::string scene_json = spec.scene.dump();
  const std::string scene_hash = content_hash(scene_json);
  msg::Scene scene;
  scene.scene_hash(scene_hash);
  scene.json(scene_json);
  scenes_->write(scene);
  trajectories_->write(gen::to_message("traj-1", setup.trajectory()));
  const std::string policy_json =
      nlohmann::json{{"policy", learn::policy_to_json(spec.policy)},
                     {"objective", learn::objective_to_json(spec.objective)}}
          .dump();
  msg::Policy policy;
  policy.policy_hash(content_hash(policy_json));
  policy.json(policy_json);
  policies_->write(policy);
  const std::vector<double> weights(setup.policy().weight_count(), 0.25);

  std::uint64_t batch = 0;
  auto request = [&](std::vector<std::pair<std::uint64_t, std::vector<double>>> candidates) {
    msg::EpisodeRequest r;
    r.worker_id(worker_);
    r.learner_id(rt_->id());
    r.incarnation(1);
    r.batch(++batch);
    r.scene_hash(scene_hash);
    r.trajectory_id("traj-1");
    r.policy_hash(policy.policy_hash());
    r.steps(360);
    for (auto& [id, w] : candidates) {
      msg::CandidateRequest c;
      c.candidate(id);
      c.attempt(1);
      c.weights(w);
      r.candidates().push_back(c);
    }
    return r;
  };

  std::vector<double> nan_weights = weights;
  nan_weights[0] = std::nan("");
  std::vector<double> huge_weights = weights;
  huge_weights[0] = -1e308;  // the policy's weight bound is 5
  requests_->write(request({{1, nan_weights}, {2, {1.0, 2.0}}, {3, huge_weights}}));
  msg::EpisodeRequest steps = request({{4, weights}});
  steps.steps(100000);
  requests_->write(steps);
  msg::EpisodeRequest unknown = request({{5, weights}});
  unknown.scene_hash("0000000000000000");
  requests_->write(unknown);

  const std::string size_message =
      "expected " + std::to_string(setup.policy().weight_count()) + " weights, got 2";
  const struct {
    std::uint64_t id;
    int status;
    const char* message;
  } expected[] = {{1, 3, "non-finite"},
                  {2, 3, size_message.c_str()},
                  {3, 3, "outside the policy's bound"},
                  {4, 3, "exceeds the scene's"},
                  {5, 4, "unknown scene 0000000000000000"}};
  for (const auto& e : expected) {
    const auto r = result_of(e.id, 10.0);
    ASSERT_TRUE(r) << "no result for candidate " << e.id;
    EXPECT_EQ(r->status(), e.status) << e.id;
    EXPECT_NE(r->message().find(e.message), std::string::npos) << e.id << ": " << r->message();
    EXPECT_TRUE(std::isnan(r->value()));
  }

  // Still serving: one batch of three candidates, answered in two samples (below),
  // bit-identical to the in-process evaluation, with the typed summary.
  std::vector<double> other = weights;
  other[0] = -0.5;
  std::vector<double> third = weights;
  third[1] = 1.5;
  requests_->write(request({{10, weights}, {11, other}, {12, third}}));
  for (const auto& [id, w] : std::vector<std::pair<std::uint64_t, std::vector<double>>>{
           {10, weights}, {11, other}, {12, third}}) {
    const auto good = result_of(id, 10.0);
    ASSERT_TRUE(good) << "the worker stopped serving (candidate " << id << ")";
    EXPECT_EQ(good->status(), 0) << good->message();
    const auto local = setup.evaluate(w);
    EXPECT_EQ(good->value(), local.value);
    EXPECT_EQ(good->summary().energy_transferred(), local.episode.summary.energy_transferred);
    EXPECT_EQ(good->summary().limit_hits(), local.episode.summary.limit_hits);
    EXPECT_EQ(good->worker_id, worker_);
    EXPECT_EQ(good->batch, batch);
    // One slot: 10 is held while 11 and 12 wait; when only 12 is left to run (the queue is
    // running dry) 10 and 11 leave together, and 12 completes the request alone — unless an
    // answer waited past the 20 ms hold (a loaded machine: episode 11 took longer), then it
    // left alone. Which grouping happens is a matter of timing, so only its bounds are checked
    // here; the grouping rules are ResultBatcher's unit tests.
    EXPECT_GE(good->answers_in_sample, 1u);
    EXPECT_LE(good->answers_in_sample, id == 12 ? 1u : 2u) << "answers of one request share samples";
  }
}

TEST(DdsDefaults, ParticipantsAreLoopbackOnlyInCode) {
  ::unsetenv("IMP_DDS_PROFILE");
  imp::dds::DdsConfig config;
  config.domain = kDomain + 1;
  imp::dds::Node node(config);
  EXPECT_TRUE(node.loopback_only());
  eprosima::fastdds::dds::DomainParticipantQos qos;
  node.participant()->get_qos(qos);
  EXPECT_FALSE(qos.transport().use_builtin_transports);
  bool udp_whitelisted = false;
  for (const auto& t : qos.transport().user_transports) {
    auto udp = std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(t);
    if (!udp) continue;
    ASSERT_EQ(udp->interfaceWhiteList.size(), 1u);
    EXPECT_EQ(udp->interfaceWhiteList[0], "127.0.0.1");
    EXPECT_GE(udp->maxInitialPeersRange, 32u);
    udp_whitelisted = true;
  }
  EXPECT_TRUE(udp_whitelisted);
  const auto& builtin = qos.wire_protocol().builtin;
  EXPECT_TRUE(builtin.metatrafficMulticastLocatorList.empty());
  ASSERT_FALSE(builtin.initialPeersList.empty());
  for (const auto& loc : builtin.initialPeersList) {
    EXPECT_EQ(eprosima::fastrtps::rtps::IPLocator::toIPv4string(loc), "127.0.0.1");
  }
}

}  // namespace

namespace {

TEST(DdsDefaults, AProfileFileWithoutAnImpProfileIsAnErrorNotAFallBack) {
  const std::string path = ::testing::TempDir() + "imp_profile_without_imp.xml";
  {
    std::ofstream f(path);
    f << "<dds xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\"><profiles>"
         "<participant profile_name=\"other\"><rtps/></participant></profiles></dds>";
  }
  imp::dds::DdsConfig config;
  config.domain = kDomain + 2;
  config.profile_file = path;
  try {
    imp::dds::Node node(config);
    FAIL() << "a participant was created from a profile file without an 'imp' profile";
  } catch (const imp::config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("participant profile named \"imp\""), std::string::npos)
        << e.what();
  }
}

}  // namespace

namespace {

// Hostile input: the generated key code threw for a key longer than 255 characters (one such
// sample killed the service that read it). Ids are string<N> now: a typed sample cannot hold
// an over-long key at all, and the decoder refuses one that arrives on the wire.
TEST(GuardedTypes, AnOverlongKeyOrATruncatedPayloadIsRefusedNotThrown) {
  msg::EpisodeRequest request;
  request.worker_id(std::string(300, 'x'));
  EXPECT_EQ(request.worker_id().size(), 128u) << "the setter no longer cuts: the key code can "
                                                 "overflow again";
  eprosima::fastrtps::rtps::InstanceHandle_t handle;
  imp::dds::GuardedPubSub<msg::EpisodeRequestPubSubType> guarded;
  ASSERT_TRUE(guarded.getKey(&request, &handle, false));
  // 304 characters on the wire, as a rogue writes them: refused when decoded, never thrown.
  const auto fits = imp::test::wire<msg::EpisodeRequestPubSubType>(request);
  const auto long_key = imp::test::grow_string(fits, 128, 'x', 176);
  msg::EpisodeRequest decoded;
  EXPECT_FALSE(guarded.deserialize(long_key.get(), &decoded)) << "an id over its bound was taken";

  msg::EpisodeResult result;
  result.learner_id("learner");
  result.results().resize(1);
  result.results()[0].message(std::string(1000, 'm'));
  imp::dds::GuardedPubSub<msg::EpisodeResultPubSubType> results;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(results.getSerializedSizeProvider(&result)());
  ASSERT_TRUE(results.serialize(&result, &payload));
  payload.length = 40;  // cut inside the message string
  msg::EpisodeResult out;
  EXPECT_FALSE(results.deserialize(&payload, &out));
}

// A reader's gate runs in the receive thread: what it refuses never reaches wait_take (and
// never wakes the thread waiting there), and is counted. The worker's gate drops requests for
// other workers and a flood over its share this way.
// Waits (until `until`) for `writer` to match, then writes requests 1..20, the odd ones to
// worker "mine" and the even ones to "other": what the gate and consumer tests filter.
::testing::AssertionResult write_mine_and_others(
    imp::dds::Writer<msg::EpisodeRequestPubSubType, msg::EpisodeRequest>& writer,
    Clock::time_point until) {
  while (writer.matched() == 0 && Clock::now() < until) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (writer.matched() == 0) return ::testing::AssertionFailure() << "the writer never matched the reader";
  for (std::uint64_t b = 1; b <= 20; ++b) {
    msg::EpisodeRequest m;
    m.worker_id(b % 2 ? "mine" : "other");
    m.batch(b);
    if (!writer.write(m)) return ::testing::AssertionFailure() << "request " << b << " was not written";
  }
  return ::testing::AssertionSuccess();
}

TEST(ReaderGate, RefusedSamplesAreDroppedOnArrivalAndCounted) {
  imp::dds::DdsConfig c{kDomain + 1, "", "gate-test"};
  imp::dds::Node node(c);
  imp::dds::Reader<msg::EpisodeRequestPubSubType, msg::EpisodeRequest> reader(
      node, imp::dds::topic::episode_request, imp::dds::TopicKind::stream);
  std::atomic<int> asked{0};
  reader.set_gate([&](const msg::EpisodeRequest& m, const std::string& writer) {
    ++asked;
    EXPECT_EQ(writer.size(), 32u);
    return m.worker_id() == "mine";
  });
  imp::dds::Writer<msg::EpisodeRequestPubSubType, msg::EpisodeRequest> writer(
      node, imp::dds::topic::episode_request, imp::dds::TopicKind::stream);
  const auto until = Clock::now() + std::chrono::seconds(10);
  ASSERT_TRUE(write_mine_and_others(writer, until));
  std::vector<std::uint64_t> batches;
  while (batches.size() < 10 && Clock::now() < until) {
    for (const auto& m : reader.wait_take(std::chrono::milliseconds(50))) {
      EXPECT_EQ(m.worker_id(), "mine");
      batches.push_back(m.batch());
    }
  }
  EXPECT_EQ(batches, (std::vector<std::uint64_t>{1, 3, 5, 7, 9, 11, 13, 15, 17, 19}));
  while (reader.gated() < 10 && Clock::now() < until) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(reader.gated(), 10u);
  EXPECT_EQ(asked.load(), 20);
}

// A consumer takes what passes the gate on arrival (the worker's requests, so that an idle slot
// starts one without a hop through the poll thread): nothing reaches the queue, order is kept,
// and once the consumer is unset nothing more reaches it. (Here writer and reader share a
// process, so Fast DDS delivers in the writing thread; across processes it is the receive
// thread.)
TEST(ReaderConsumer, SamplesThatPassTheGateGoToTheConsumerInOrderAndNotToTheQueue) {
  imp::dds::DdsConfig c{kDomain + 2, "", "consumer-test"};
  imp::dds::Node node(c);
  imp::dds::Reader<msg::EpisodeRequestPubSubType, msg::EpisodeRequest> reader(
      node, imp::dds::topic::episode_request, imp::dds::TopicKind::stream);
  reader.set_gate([](const msg::EpisodeRequest& m, const std::string&) {
    return m.worker_id() == "mine";
  });
  std::mutex mutex;
  std::vector<std::uint64_t> consumed;
  reader.set_consumer([&](msg::EpisodeRequest&& m, const std::string& writer) {
    EXPECT_EQ(writer.size(), 32u);
    std::lock_guard<std::mutex> lock(mutex);
    consumed.push_back(m.batch());
  });
  imp::dds::Writer<msg::EpisodeRequestPubSubType, msg::EpisodeRequest> writer(
      node, imp::dds::topic::episode_request, imp::dds::TopicKind::stream);
  const auto until = Clock::now() + std::chrono::seconds(10);
  ASSERT_TRUE(write_mine_and_others(writer, until));
  auto count = [&] {
    std::lock_guard<std::mutex> lock(mutex);
    return consumed.size();
  };
  while (count() < 10 && Clock::now() < until) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  {
    std::lock_guard<std::mutex> lock(mutex);
    EXPECT_EQ(consumed, (std::vector<std::uint64_t>{1, 3, 5, 7, 9, 11, 13, 15, 17, 19}));
  }
  EXPECT_TRUE(reader.wait_take(std::chrono::milliseconds(100)).empty()) << "nothing queued";
  EXPECT_EQ(reader.gated(), 10u);

  reader.set_consumer(nullptr);  // back to the queue
  msg::EpisodeRequest m;
  m.worker_id("mine");
  m.batch(21);
  ASSERT_TRUE(writer.write(m));
  std::vector<msg::EpisodeRequest> queued;
  while (queued.empty() && Clock::now() < until) queued = reader.wait_take(std::chrono::milliseconds(50));
  ASSERT_EQ(queued.size(), 1u);
  EXPECT_EQ(queued[0].batch(), 21u);
  EXPECT_EQ(count(), 10u);
}

}  // namespace
