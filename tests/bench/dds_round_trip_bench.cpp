// Benchmark (not a test): request-to-result round trip of a zero-step episode through
// imp-physics, side by side with a bare Fast DDS ping-pong of the same payload (same types,
// same loopback participants, an echo process that answers at once). Target: ours <= 1.1x.
// imp-physics runs as deployed (an idle slot polls 200 us for the next request before it
// sleeps) and with --idle-spin-us 0 (the slot thread sleeps and the receive thread wakes it).
// The answering process's CPU time and context switches per ping are printed beside: they
// are its own cost, where the round trip also holds the kernel's and the pinger's. So is the
// asking process's (this one): a bare request-reply client, the floor of a learner's CPU per
// episode over Fast DDS.
//   dds_round_trip_bench [--pings N] [--warm-up W] [--rounds R] [--domain D] [--physics PATH]
#include "bench_options.hpp"
#include "imp/common/hash.hpp"
#include "imp/dds/endpoints.hpp"
#include "imp/dds/participant.hpp"
#include "imp/dds/topics.hpp"
#include "imp/generator/trajectory_message.hpp"
#include "imp/learner/experiment.hpp"

#include <imp/msg/impPubSubTypes.h>

#include <dirent.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace {

using namespace imp;
using Clock = std::chrono::steady_clock;
using RequestWriter = imp::dds::Writer<msg::EpisodeRequestPubSubType, msg::EpisodeRequest>;
using RequestReader = imp::dds::Reader<msg::EpisodeRequestPubSubType, msg::EpisodeRequest>;
using ResultWriter = imp::dds::Writer<msg::EpisodeResultPubSubType, msg::EpisodeResult>;
using ResultReader = imp::dds::Reader<msg::EpisodeResultPubSubType, msg::EpisodeResult>;

volatile sig_atomic_t echo_stop = 0;
void on_echo_term(int) { echo_stop = 1; }

// The bare peer: answers every request with a result carrying the same ids, nothing else.
// It leaves the domain cleanly on SIGTERM: a peer killed outright stays matched until its
// lease runs out, and every later write would still go to its dead shared-memory port
// (which cost ~250 us a write, and was most of the gap this benchmark once showed).
[[noreturn]] void echo_main(int domain, const std::string& worker_id) {
  std::signal(SIGTERM, on_echo_term);
  {
    imp::dds::DdsConfig c;
    c.domain = domain;
    c.name = "echo";
    imp::dds::Node node(c);
    RequestReader requests(node, imp::dds::topic::episode_request, imp::dds::TopicKind::stream);
    ResultWriter results(node, imp::dds::topic::episode_result, imp::dds::TopicKind::stream);
    while (!echo_stop) {
      for (const auto& r : requests.wait_take(std::chrono::milliseconds(100))) {
        msg::EpisodeResult out;  // one sample per request, as imp-physics answers
        out.learner_id(r.learner_id());
        out.incarnation(r.incarnation());
        out.batch(r.batch());
        out.worker_id(worker_id);
        for (const auto& asked : r.candidates()) {
          msg::CandidateResult a;
          a.candidate(asked.candidate());
          a.attempt(asked.attempt());
          out.results().push_back(std::move(a));
        }
        results.write(out);
      }
    }
  }
  std::_Exit(0);
}

// A later bare peer: this process now has middleware threads, so the child execs this program
// afresh (--echo-peer) instead of running on a forked copy of them.
pid_t fork_echo(int domain) {
  static char self[4096];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0) {
    std::fprintf(stderr, "dds_round_trip_bench: cannot find its own executable\n");
    std::exit(1);
  }
  self[n] = '\0';
  const std::string domain_text = std::to_string(domain);
  const pid_t pid = fork();
  if (pid == 0) {
    execl(self, self, "--echo-peer", domain_text.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

struct Stats {
  double median_us, p90_us;
  double worker_run_us, worker_queue_us;  // medians of what the worker reports in its results
  double peer_cpu_us, peer_switches;      // the answering process's, per ping
  double own_cpu_us, own_switches;        // this process's (the asking side), per ping
};

// What a process has used so far, all its threads: time on a CPU and context switches
// (voluntary and involuntary), from /proc: a process's own cost per ping, where the wall-clock
// round trip also holds the kernel's and the other process's share.
struct ProcessUsage {
  double cpu_s = 0.0;
  double switches = 0.0;
};

ProcessUsage usage_of(pid_t pid) {
  ProcessUsage u;
  const std::string base = "/proc/" + std::to_string(pid) + "/task";
  DIR* dir = opendir(base.c_str());
  if (!dir) return u;
  while (const dirent* e = readdir(dir)) {
    if (e->d_name[0] == '.') continue;
    const std::string task = base + "/" + e->d_name;
    // Nanoseconds on a CPU (the first field of schedstat): fine enough for a few hundred
    // pings, where utime and stime count in 10 ms ticks.
    std::ifstream schedstat(task + "/schedstat");
    double on_cpu_ns = 0;
    if (schedstat >> on_cpu_ns) u.cpu_s += 1e-9 * on_cpu_ns;
    std::string line;
    std::ifstream status(task + "/status");
    while (std::getline(status, line)) {
      if (line.rfind("voluntary_ctxt_switches:", 0) == 0 ||
          line.rfind("nonvoluntary_ctxt_switches:", 0) == 0) {
        u.switches += std::atof(line.substr(line.find(':') + 1).c_str());
      }
    }
  }
  closedir(dir);
  return u;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

/// The median over rounds of one field of their Stats.
double median_of(const std::vector<Stats>& rounds, double Stats::*field) {
  std::vector<double> v;
  v.reserve(rounds.size());
  for (const Stats& r : rounds) v.push_back(r.*field);
  return median(std::move(v));
}

Stats ping(RequestWriter& writer, ResultReader& reader, msg::EpisodeRequest request, int n,
           int warm_up, pid_t peer) {
  std::vector<double> rtt, run, queue;
  ProcessUsage before, own_before;
  for (int i = 0; i < n + warm_up; ++i) {
    if (i == warm_up) {
      before = usage_of(peer);
      own_before = usage_of(getpid());
    }
    request.batch(static_cast<std::uint64_t>(i));
    request.candidates()[0].candidate(static_cast<std::uint64_t>(i));
    const auto t0 = Clock::now();
    writer.write(request);
    bool got = false;
    while (!got) {
      for (const auto& r : reader.wait_take(std::chrono::milliseconds(1000))) {
        if (r.batch() != request.batch()) continue;
        got = true;
        if (i >= warm_up && !r.results().empty()) {
          run.push_back(r.results()[0].run_time_s() * 1e6);
          queue.push_back(r.results()[0].queue_s() * 1e6);
        }
      }
      if (Clock::now() - t0 > std::chrono::seconds(10)) {
        std::fprintf(stderr, "dds_round_trip_bench: no answer within 10 s\n");
        std::exit(1);
      }
    }
    if (i >= warm_up) rtt.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
  }
  const ProcessUsage after = usage_of(peer);
  const ProcessUsage own_after = usage_of(getpid());
  std::sort(rtt.begin(), rtt.end());
  const double pings = std::max(1, n);
  return {rtt[rtt.size() / 2], rtt[rtt.size() * 9 / 10], median(run), median(queue),
          1e6 * (after.cpu_s - before.cpu_s) / pings, (after.switches - before.switches) / pings,
          1e6 * (own_after.cpu_s - own_before.cpu_s) / pings,
          (own_after.switches - own_before.switches) / pings};
}

void wait_matched(RequestWriter& w, ResultReader& r) {
  const auto until = Clock::now() + std::chrono::seconds(15);
  while ((w.matched() == 0 || r.matched() == 0) && Clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
}

// Until the peer that left is no longer matched (bounded): see echo_main.
void wait_unmatched(RequestWriter& w, ResultReader& r) {
  const auto until = Clock::now() + std::chrono::seconds(10);
  while ((w.matched() != 0 || r.matched() != 0) && Clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (w.matched() != 0 || r.matched() != 0) {
    std::fprintf(stderr, "dds_round_trip_bench: the echo peer is still matched after 10 s\n");
  }
}

int int_option(const char* name, const char* text, long low, long high) {
  return static_cast<int>(bench::integer_option("dds_round_trip_bench", name, text, low, high));
}

}  // namespace

int main(int argc, char** argv) {
  int pings = 500;
  int warm_up = 20;
  int rounds = 3;
  int domain = 41;
  std::string physics = std::string(IMP_BINARY_DIR) + "/services/physics/imp-physics";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::printf("dds_round_trip_bench [--pings N] [--warm-up W] [--rounds R] [--domain D] "
                  "[--physics PATH]\n"
                  "Round trip of a zero-step episode through imp-physics vs a bare Fast DDS\n"
                  "ping-pong of the same messages, loopback, sequential pings (N measured, default\n"
                  "500, after W unmeasured, default 20); R rounds of bare, then imp-physics as\n"
                  "deployed, then imp-physics --idle-spin-us 0 (default 3), each with a fresh\n"
                  "peer. Also the CPU time and context switches per ping of\n"
                  "the answering process and of this one (all threads, from /proc).\n");
      return 0;
    } else if (a == "--pings" && i + 1 < argc) {
      pings = int_option("--pings", argv[++i], 1, 10000000);
    } else if (a == "--warm-up" && i + 1 < argc) {
      warm_up = int_option("--warm-up", argv[++i], 0, 10000000);
    } else if (a == "--rounds" && i + 1 < argc) {
      rounds = int_option("--rounds", argv[++i], 1, 1000);
    } else if (a == "--echo-peer" && i + 1 < argc) {
      echo_main(int_option("--echo-peer", argv[++i], 0, 232), "echo");  // an exec'ed bare peer (fork_echo)
    } else if (a == "--domain" && i + 1 < argc) {
      domain = int_option("--domain", argv[++i], 0, 232);
    } else if (a == "--physics" && i + 1 < argc) {
      physics = argv[++i];
    } else if (a == "--pings" || a == "--warm-up" || a == "--rounds" || a == "--domain" ||
               a == "--physics" || a == "--echo-peer") {
      std::fprintf(stderr, "dds_round_trip_bench: %s needs a value\n", argv[i]);
      return 2;
    } else {
      std::fprintf(stderr, "dds_round_trip_bench: unknown argument '%s' (see --help)\n", argv[i]);
      return 2;
    }
  }

  learn::ExperimentSpec spec = learn::load_experiment(
      std::string(IMP_SOURCE_DIR) + "/deploy/experiments/config1-kp.json");
  learn::ExperimentSetup setup(spec);
  const std::string scene_json = spec.scene.dump();
  msg::EpisodeRequest request;
  request.learner_id("bench");
  request.scene_hash(content_hash(scene_json));
  request.trajectory_id("bench-trajectory");
  const std::string policy_json =
      nlohmann::json{{"policy", learn::policy_to_json(spec.policy)},
                     {"objective", learn::objective_to_json(spec.objective)}}
          .dump();
  request.policy_hash(content_hash(policy_json));
  request.incarnation(1);
  msg::CandidateRequest candidate;
  candidate.attempt(1);
  candidate.weights(std::vector<double>(setup.policy().weight_count(), 0.1));
  request.candidates().push_back(candidate);
  request.steps(0);

  // Fork the first echo peer before this process creates any DDS entity: a fork copies no
  // middleware threads, and a participant factory copied mid-use could deadlock the child.
  // Later ones are exec'ed (fork_echo) for the same reason.
  const pid_t echo_first = fork();
  if (echo_first == 0) echo_main(domain, "echo");
  const std::string domain_text = std::to_string(domain);  // no allocation between fork and exec

  imp::dds::DdsConfig c;
  c.domain = domain;
  c.name = "bench-learner";
  imp::dds::Node node(c);
  RequestWriter writer(node, imp::dds::topic::episode_request, imp::dds::TopicKind::stream);
  ResultReader reader(node, imp::dds::topic::episode_result, imp::dds::TopicKind::stream);
  imp::dds::Writer<msg::ScenePubSubType, msg::Scene> scenes(node, imp::dds::topic::scene,
                                                            imp::dds::TopicKind::state);
  imp::dds::Writer<msg::TrajectoryPubSubType, msg::Trajectory> trajectories(
      node, imp::dds::topic::trajectory, imp::dds::TopicKind::state);
  imp::dds::Writer<msg::PolicyPubSubType, msg::Policy> policies(node, imp::dds::topic::policy,
                                                                imp::dds::TopicKind::state);

  // The scene, policy and trajectory imp-physics needs (transient-local: they reach each new
  // worker process).
  msg::Scene scene;
  scene.scene_hash(request.scene_hash());
  scene.json(scene_json);
  scenes.write(scene);
  trajectories.write(gen::to_message("bench-trajectory", setup.trajectory()));
  msg::Policy policy;
  policy.policy_hash(request.policy_hash());
  policy.json(policy_json);
  policies.write(policy);

  // Rounds of bare, then ours, each with a fresh peer: the machine's speed drifts by 10-20 %
  // between minutes on this virtual machine, and one block of each would compare two moments.
  // imp-physics runs twice a round: as deployed (its idle slot polls for the next request,
  // --idle-spin-us 200), and with the poll off (the slot thread sleeps and is woken).
  std::vector<Stats> bare_rounds, ours_rounds, sleeping_rounds;
  std::vector<double> ratios, sleeping_ratios;
  Stats ours{};
  auto ping_physics = [&](const char* idle_spin_us) {
    pid_t worker = fork();
    if (worker == 0) {
      execl(physics.c_str(), physics.c_str(), "--domain", domain_text.c_str(), "--id",
            "bench-worker", "--log-level", "warn", "--idle-spin-us", idle_spin_us,
            static_cast<char*>(nullptr));
      _exit(127);
    }
    request.worker_id("bench-worker");
    wait_matched(writer, reader);
    std::this_thread::sleep_for(std::chrono::milliseconds(1000));  // scene and trajectory arrive
    const Stats s = ping(writer, reader, request, pings, warm_up, worker);
    kill(worker, SIGTERM);
    waitpid(worker, nullptr, 0);
    wait_unmatched(writer, reader);
    return s;
  };
  pid_t echo = echo_first;
  for (int round = 0; round < rounds; ++round) {
    if (round > 0) {
      echo = fork_echo(domain);  // the first was forked before any DDS entity existed
    }
    request.worker_id("echo");
    wait_matched(writer, reader);
    const Stats bare = ping(writer, reader, request, pings, warm_up, echo);
    kill(echo, SIGTERM);
    waitpid(echo, nullptr, 0);
    wait_unmatched(writer, reader);

    ours = ping_physics("200");
    const Stats sleeping = ping_physics("0");
    std::printf("round %d: bare %.1f us, imp-physics %.1f us, without the idle poll %.1f us "
                "(medians), ratios %.2f and %.2f; the peer's CPU per ping: bare %.1f us (%.2f "
                "switches), imp-physics %.1f us (%.2f), without the poll %.1f us (%.2f)\n",
                round + 1, bare.median_us, ours.median_us, sleeping.median_us,
                ours.median_us / bare.median_us, sleeping.median_us / bare.median_us,
                bare.peer_cpu_us, bare.peer_switches, ours.peer_cpu_us, ours.peer_switches,
                sleeping.peer_cpu_us, sleeping.peer_switches);
    std::fflush(stdout);
    bare_rounds.push_back(bare);
    ours_rounds.push_back(ours);
    sleeping_rounds.push_back(sleeping);
    ratios.push_back(ours.median_us / bare.median_us);
    sleeping_ratios.push_back(sleeping.median_us / bare.median_us);
  }
  std::vector<Stats> both = bare_rounds;  // the asking side of either path
  both.insert(both.end(), ours_rounds.begin(), ours_rounds.end());

  std::printf("\nround trip of a zero-step episode, %d rounds of %d sequential pings, loopback (user data over UDP on 127.0.0.1)\n\n",
              rounds, pings);
  std::printf("| path | median of the rounds' medians (us) | the answering process per ping: CPU "
              "(us), context switches (medians of the rounds) |\n|---|---|---|\n");
  for (const auto& [label, path] : {std::pair{"bare Fast DDS ping-pong", &bare_rounds},
                                    std::pair{"imp-physics (idle poll 200 us, the default)", &ours_rounds},
                                    std::pair{"imp-physics --idle-spin-us 0", &sleeping_rounds}}) {
    std::printf("| %s | %.1f | %.1f, %.2f |\n", label, median_of(*path, &Stats::median_us),
                median_of(*path, &Stats::peer_cpu_us), median_of(*path, &Stats::peer_switches));
  }
  // The asking side is what a learner is to Fast DDS: one request written, one result taken
  // per episode. Its cost here is the floor of the learner's CPU per episode with one worker.
  std::printf("\nthe asking process (this one, a bare request-reply client) per ping: CPU %.1f us, "
              "%.2f context switches (medians of both paths' rounds)\n",
              median_of(both, &Stats::own_cpu_us), median_of(both, &Stats::own_switches));
  std::printf("\nimp-physics's own time per ping (median, last round): episode %.1f us, queued %.1f us\n",
              ours.worker_run_us, ours.worker_queue_us);
  std::printf("\nratio ours/bare (median of the rounds' ratios) = %.2f (target <= 1.1); without the idle "
              "poll %.2f\n", median(ratios), median(sleeping_ratios));
  return 0;
}
