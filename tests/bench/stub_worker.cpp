// Benchmark helper (not a test): an episode worker that answers every candidate at once,
// without physics, so that a learner's dispatch rate is measured alone (tests/bench/
// dds_throughput.sh, "stub worker" row). It answers in the middleware's receive thread, as
// imp-physics takes its requests, and speaks the real contract: status with the
// handshake, one result sample per request; the value is -sum(w^2) (a smooth problem, so the
// optimizer commits a realistic share of its asks), and a speculative candidate is answered
// moot, as imp-physics answers it, once an earlier one of its chain did better
// (physics::SpeculationChains). With --forge VALUE it is the rogue of
// tests/integration/scripts/forged_results.sh: every answer carries VALUE (and, since VALUE
// beats every chain, the rest of each chain is answered moot: forged too).
//   stub_worker [--domain D] [--id NAME] [--slots K] [--forge VALUE]
#include "imp/dds/endpoints.hpp"
#include "imp/dds/service_runtime.hpp"
#include "imp/dds/topics.hpp"
#include "imp/physics/speculation_chains.hpp"

#include <CLI/CLI.hpp>
#include <imp/msg/impPubSubTypes.h>

#include <atomic>
#include <chrono>
#include <iostream>
#include <mutex>
#include <thread>

namespace msg = imp::msg;

int main(int argc, char** argv) {
  CLI::App app{"stub_worker: answers every episode request at once (benchmark helper)"};
  imp::dds::ServiceOptions options;
  imp::dds::add_service_options(app, options);
  unsigned slots = 1;
  app.add_option("--slots", slots, "Slots to announce")->check(CLI::Range(1, 64));
  double forge = 0.0;
  auto* forge_option = app.add_option("--forge", forge, "Answer every candidate with this value");
  if (auto code = imp::dds::parse_service_command_line(app, argc, argv)) return *code;
  try {
    imp::dds::ServiceRuntime rt("physics", options);
    imp::dds::Writer<msg::EpisodeResultPubSubType, msg::EpisodeResult> results(
        rt.node(), imp::dds::topic::episode_result, imp::dds::TopicKind::stream);
    // Requests are answered in the middleware's receive thread (Reader::set_consumer), the way
    // imp-physics takes them: a hand-over to a second thread would add a wake-up per request
    // that the real worker does not pay, and this bench is about the learner's cost. The reader
    // is declared last, so it goes first: no delivery outlives what the consumer uses.
    std::mutex answering;  // the chains, if Fast DDS delivers from more than one thread
    imp::physics::SpeculationChains chains;
    std::atomic<std::uint64_t> completed{0};
    const std::string own_id = rt.id();
    imp::dds::Reader<msg::EpisodeRequestPubSubType, msg::EpisodeRequest> requests(
        rt.node(), imp::dds::topic::episode_request, imp::dds::TopicKind::stream);
    requests.set_consumer([&](msg::EpisodeRequest&& r, const std::string& writer) {
      if (r.worker_id() != own_id) return;
      std::lock_guard<std::mutex> lock(answering);
      msg::EpisodeResult out;  // a request's answers in one sample, as imp-physics sends them
      out.learner_id(r.learner_id());
      out.incarnation(r.incarnation());
      out.batch(r.batch());
      out.worker_id(own_id);
      for (const auto& c : r.candidates()) {
        double v = 0.0;
        for (double w : c.weights()) v -= w * w;
        if (*forge_option) v = forge;
        imp::physics::WorkItem item;
        item.source = writer.substr(0, 24);
        item.learner_id = r.learner_id().to_string();
        item.incarnation = r.incarnation();
        item.candidate = c.candidate();
        item.chain = c.chain();
        item.chain_beat = c.chain_beat();
        item.chain_maximize = c.chain_maximize();
        msg::CandidateResult a;
        a.candidate(c.candidate());
        a.attempt(c.attempt());
        if (chains.moot(item)) {
          a.status(5);
        } else {
          imp::physics::WorkResult done = imp::physics::answer_to(item);
          done.status = imp::physics::WorkStatus::ok;
          done.value = v;
          chains.finished(item, done);
          a.status(0);
          a.value(v);
        }
        out.results().push_back(std::move(a));
        ++completed;
      }
      results.write(out);
    });
    auto last_status = std::chrono::steady_clock::now() - std::chrono::seconds(1);
    std::vector<std::string> announced;
    while (!rt.stopping()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      auto matched = requests.matched_writers();
      if (std::chrono::steady_clock::now() - last_status > std::chrono::milliseconds(500) ||
          matched != announced) {
        rt.publish_status("idle", slots, 0, completed.load(), matched);
        announced = std::move(matched);
        last_status = std::chrono::steady_clock::now();
      }
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "stub_worker: " << e.what() << "\n";
    return 1;
  }
}
