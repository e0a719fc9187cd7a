// imp-physics, the real service on loopback DDS: a malformed or out-of-range request gets an
// error result and the worker keeps serving; a valid request's value equals the in-process
// evaluation bit for bit. Also: the project's participants are loopback-only by default.
#include "imp/common/hash.hpp"
#include "imp/dds/endpoints.hpp"
#include "imp/dds/service_runtime.hpp"
#include "imp/dds/topics.hpp"
#include "imp/generator/trajectory_message.hpp"
#include "imp/learner/experiment.hpp"
#include "imp_test_support.hpp"

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <gtest/gtest.h>
#include <imp/msg/impPubSubTypes.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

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
    trajectories_ = std::make_unique<TrajectoryWriter>(rt_->node(), imp::dds::topic::trajectory,
                                                       imp::dds::TopicKind::state);
    requests_ = std::make_unique<RequestWriter>(rt_->node(), imp::dds::topic::episode_request,
                                                imp::dds::TopicKind::stream);
    results_ = std::make_unique<ResultReader>(rt_->node(), imp::dds::topic::episode_result,
                                              imp::dds::TopicKind::stream);
    worker_pid_ = start_worker(worker_);
    // Wait until the worker's reader matched our request writer.
    const auto until = Clock::now() + std::chrono::seconds(15);
    while (requests_->matched() == 0 && Clock::now() < until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ASSERT_GT(requests_->matched(), 0) << "imp-physics did not show up";
  }
  void TearDown() override {
    kill(worker_pid_, SIGTERM);
    int status = 0;
    waitpid(worker_pid_, &status, 0);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "worker did not stop cleanly";
  }

  msg::EpisodeRequest request(const std::string& id) {
    msg::EpisodeRequest r;
    r.request_id(id);
    r.learner_id(rt_->id());
    r.worker_id(worker_);
    return r;
  }
  // The result of `request_id`, waiting up to `seconds`; results for other requests that
  // arrive meanwhile are kept for later calls.
  std::optional<msg::EpisodeResult> result_of(const std::string& request_id, double seconds) {
    const auto until = Clock::now() + std::chrono::duration<double>(seconds);
    for (;;) {
      auto it = received_.find(request_id);
      if (it != received_.end()) return it->second;
      if (Clock::now() >= until) return std::nullopt;
      for (auto& r : results_->wait_take(std::chrono::milliseconds(50))) {
        received_[r.request_id()] = r;
      }
    }
  }
  std::map<std::string, msg::EpisodeResult> received_;

  using SceneWriter = imp::dds::Writer<msg::ScenePubSubType, msg::Scene>;
  using TrajectoryWriter = imp::dds::Writer<msg::TrajectoryPubSubType, msg::Trajectory>;
  using RequestWriter = imp::dds::Writer<msg::EpisodeRequestPubSubType, msg::EpisodeRequest>;
  using ResultReader = imp::dds::Reader<msg::EpisodeResultPubSubType, msg::EpisodeResult>;
  std::unique_ptr<imp::dds::ServiceRuntime> rt_;
  std::unique_ptr<SceneWriter> scenes_;
  std::unique_ptr<TrajectoryWriter> trajectories_;
  std::unique_ptr<RequestWriter> requests_;
  std::unique_ptr<ResultReader> results_;
  std::string worker_ = "worker-under-test";
  pid_t worker_pid_ = -1;
};

TEST_F(WorkerService, BadRequestsGetErrorResultsAndTheWorkerKeepsServing) {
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
  const std::vector<double> weights(setup.policy().weight_count(), 0.25);

  auto valid = [&](const std::string& id) {
    msg::EpisodeRequest r = request(id);
    r.scene_hash(scene_hash);
    r.trajectory_id("traj-1");
    r.policy_json(policy_json);
    r.weights(weights);
    r.steps(360);
    return r;
  };

  msg::EpisodeRequest unknown = valid("bad/unknown-scene");
  unknown.scene_hash("0000000000000000");
  msg::EpisodeRequest nan = valid("bad/nan");
  std::vector<double> nan_weights = weights;
  nan_weights[0] = std::nan("");
  nan.weights(nan_weights);
  msg::EpisodeRequest size = valid("bad/size");
  size.weights({1.0, 2.0});
  msg::EpisodeRequest policy = valid("bad/policy");
  policy.policy_json("{\"policy\": {\"outputs\": []}, \"objective\": \"mean_elastic_energy\"}");
  msg::EpisodeRequest steps = valid("bad/steps");
  steps.steps(100000);
  for (auto* r : {&nan, &size, &policy, &steps, &unknown}) requests_->write(*r);

  const std::string size_message =
      "expected " + std::to_string(setup.policy().weight_count()) + " weights, got 2";
  const struct {
    const char* id;
    const char* message;
  } expected[] = {{"bad/nan", "non-finite"},
                  {"bad/size", size_message.c_str()},
                  {"bad/policy", "expected a non-empty array of outputs"},
                  {"bad/steps", "exceeds the scene's"},
                  {"bad/unknown-scene", "unknown scene 0000000000000000"}};
  for (const auto& e : expected) {
    const auto r = result_of(e.id, 10.0);
    ASSERT_TRUE(r) << "no result for " << e.id;
    EXPECT_EQ(r->status(), 3) << e.id;
    EXPECT_NE(r->message().find(e.message), std::string::npos) << e.id << ": " << r->message();
    EXPECT_TRUE(std::isnan(r->value()));
  }

  // Still serving, and bit-identical to the in-process evaluation.
  requests_->write(valid("good/1"));
  const auto good = result_of("good/1", 10.0);
  ASSERT_TRUE(good) << "the worker stopped serving";
  EXPECT_EQ(good->status(), 0) << good->message();
  EXPECT_EQ(good->value(), setup.evaluate(weights).value);
  EXPECT_EQ(good->worker_id(), worker_);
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
