#include "imp/physics/worker_node.hpp"

#include "imp/common/printable.hpp"
#include "imp/dds/endpoints.hpp"
#include "imp/dds/topics.hpp"
#include "imp/generator/trajectory_message.hpp"
#include "imp/physics/summary_message.hpp"

#include <imp/msg/impPubSubTypes.h>

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace imp::physics {
namespace {

using Clock = std::chrono::steady_clock;
constexpr std::size_t max_candidates_per_request = 256;

WorkItem item_from(const msg::EpisodeRequest& m, const msg::CandidateRequest& c) {
  WorkItem i;
  i.learner_id = m.learner_id();
  i.incarnation = m.incarnation();
  i.batch = m.batch();
  i.scene_hash = m.scene_hash();
  i.trajectory_id = m.trajectory_id();
  i.policy_hash = m.policy_hash();
  i.steps = m.steps();
  i.candidate = c.candidate();
  i.attempt = c.attempt();
  i.weights = c.weights();
  i.received = Clock::now();
  i.chain = c.chain();
  i.chain_beat = c.chain_beat();
  i.chain_maximize = c.chain_maximize();
  return i;
}

msg::CandidateResult to_message(const WorkResult& r) {
  msg::CandidateResult m;
  m.candidate(r.candidate);
  m.attempt(r.attempt);
  m.status(static_cast<std::int32_t>(r.status));
  m.message(r.message.substr(0, 4096));  // the contract's bound (idl/imp.idl)
  m.value(r.value);
  m.summary(physics::to_message(r.summary));
  m.run_time_s(r.run_time_s);
  m.queue_s(r.queue_s);
  return m;
}

msg::EpisodeResult to_message(const ResultGroup& g, const std::string& worker_id) {
  msg::EpisodeResult m;
  m.learner_id(g.learner_id);
  m.incarnation(g.incarnation);
  m.batch(g.batch);
  m.worker_id(worker_id);
  m.results().reserve(g.results.size());
  for (const WorkResult& r : g.results) m.results().push_back(to_message(r));
  return m;
}

}  // namespace

WorkResult refusal(const WorkItem& i, WorkStatus status, std::string why) {
  WorkResult r = answer_to(i);
  r.status = status;
  r.message = std::move(why);
  r.summary.status = EpisodeStatus::invalid_input;
  r.summary.reason = r.message;
  return r;
}

struct WorkerNode::Endpoints {
  using SceneReader = dds::Reader<msg::ScenePubSubType, msg::Scene>;
  using PolicyReader = dds::Reader<msg::PolicyPubSubType, msg::Policy>;
  using TrajectoryReader = dds::Reader<msg::TrajectoryPubSubType, msg::Trajectory>;
  using RequestReader = dds::Reader<msg::EpisodeRequestPubSubType, msg::EpisodeRequest>;
  using ResultWriter = dds::Writer<msg::EpisodeResultPubSubType, msg::EpisodeResult>;
  // Requests are filtered on worker_id: those for other workers are dropped undecoded.
  Endpoints(dds::Node& node, const std::string& worker_id)
      : scenes(node, dds::topic::scene, dds::TopicKind::state),
        policies(node, dds::topic::policy, dds::TopicKind::state),
        trajectories(node, dds::topic::trajectory, dds::TopicKind::state),
        requests(node, dds::topic::episode_request, dds::TopicKind::stream,
                 dds::FieldFilter{"worker_id", worker_id}),
        results(node, dds::topic::episode_result, dds::TopicKind::stream) {}
  SceneReader scenes;
  PolicyReader policies;
  TrajectoryReader trajectories;
  RequestReader requests;
  ResultWriter results;
};

WorkerNode::WorkerNode(dds::ServiceRuntime& rt, WorkerCatalog& catalog, WorkQueue& queue,
                       std::uint32_t slots)
    : rt_(rt),
      slots_(slots),
      catalog_(catalog),
      queue_(queue),
      endpoints_(std::make_unique<Endpoints>(rt.node(), rt.id())),
      last_status_(Clock::now() - std::chrono::seconds(1)) {
  endpoints_->requests.set_gate([this](const msg::EpisodeRequest& m, const std::string& writer) {
    return worth_waking_for(m, writer);
  });
  endpoints_->requests.set_consumer([this](msg::EpisodeRequest&& m, const std::string& writer) {
    take_request(m, writer);
  });
  if (!endpoints_->requests.filtered()) {
    rt_.log().warn("requests are read unfiltered (every worker's reach this one): the middleware "
                   "refused the content filter on the id '{}'",
                   text::printable(rt_.id(), 256));
  }
}

bool WorkerNode::worth_waking_for(const msg::EpisodeRequest& m, const std::string& writer) {
  if (m.worker_id() != rt_.id()) {
    ++others_requests_;
    return false;
  }
  const std::string source = writer.substr(0, 24);
  const std::size_t n = std::min(m.candidates().size(), max_candidates_per_request);
  if (queue_.admits(source, m.learner_id().to_string(), n)) return true;
  std::lock_guard<std::mutex> lock(gate_mutex_);
  const auto now = Clock::now();
  if (gate_passed_.size() > 256) {  // bounded: sources not refused for 10 s are forgotten
    for (auto it = gate_passed_.begin(); it != gate_passed_.end();) {
      it = now - it->second > std::chrono::seconds(10) ? gate_passed_.erase(it) : std::next(it);
    }
    if (gate_passed_.size() > 256) return false;
  }
  auto [it, first] = gate_passed_.try_emplace(source, now);
  if (!first && now - it->second < std::chrono::seconds(1)) return false;
  it->second = now;
  return true;  // the poll thread answers it (refuse_over_share), or takes it if room came
}

WorkerNode::~WorkerNode() {
  // The request reader's gate calls into this object from the receive thread: the endpoints
  // go first, while every member the gate uses is still alive.
  endpoints_->requests.set_consumer(nullptr);
  endpoints_->requests.set_gate(nullptr);
  endpoints_.reset();
}

WorkResult WorkerNode::run(EpisodeWorker& worker, const WorkItem& item) {
  if (chains_.moot(item)) return moot_answer(item);
  // A speculation may become moot while it runs (a notice of a success on another worker):
  // it is stopped then, instead of running to the end for a value the learner will discard.
  std::function<bool()> keep_going;
  if (item.chain != 0) keep_going = [&] { return !chains_.became_moot(item); };
  WorkResult r = worker.run(item, std::move(keep_going));
  if (r.status == WorkStatus::moot) chains_.count_stopped();
  chains_.finished(item, r);
  return r;
}

void WorkerNode::send(const WorkResult& r) { write(batcher_.add(r, queue_.size() <= slots_)); }

void WorkerNode::write(const std::vector<ResultGroup>& groups) {
  if (groups.empty()) return;
  std::lock_guard<std::mutex> lock(results_mutex_);
  const auto now = Clock::now();
  for (const ResultGroup& g : groups) {
    if (!endpoints_->results.write(to_message(g, rt_.id()))) {
      rt_.log().error("could not send {} result(s) of request {} to {}", g.results.size(),
                      g.batch, text::printable(g.learner_id, 256));
    }
    result_instances_[g.learner_id] = now;
  }
  retire_result_instances();
}

void WorkerNode::retire_result_instances() {
  // Past `high`, the least recently answered learners' instances are unregistered down to
  // `low` (a learner answered again later simply registers anew; what it was sent stays sent).
  constexpr std::size_t high = 128, low = 96;
  if (result_instances_.size() <= high) return;
  std::vector<std::pair<Clock::time_point, std::string>> by_age;
  by_age.reserve(result_instances_.size());
  for (const auto& [learner, last] : result_instances_) by_age.emplace_back(last, learner);
  std::sort(by_age.begin(), by_age.end());
  const std::size_t retire = result_instances_.size() - low;
  for (std::size_t i = 0; i < retire; ++i) {
    msg::EpisodeResult key;
    key.learner_id(by_age[i].second);
    endpoints_->results.unregister(key);
    result_instances_.erase(by_age[i].second);
  }
}

void WorkerNode::refuse_over_share(const std::string& source, const msg::EpisodeRequest& m) {
  const auto now = Clock::now();
  if (refusals_.size() > 1024) {  // bounded: forget sources not refused for a while
    for (auto it = refusals_.begin(); it != refusals_.end();) {
      it = now - it->second.last_answer > std::chrono::seconds(10) ? refusals_.erase(it) : std::next(it);
    }
  }
  OverShare& o = refusals_[source];
  ++o.refused;
  // One answer a second per source: it tells a real learner that overran its share why its
  // requests go unanswered; answering every request of a flood would flood the learners.
  if (o.last_answer != Clock::time_point{} && now - o.last_answer < std::chrono::seconds(1)) return;
  o.last_answer = now;
  ResultGroup g;
  g.learner_id = m.learner_id();
  g.incarnation = m.incarnation();
  g.batch = m.batch();
  const std::size_t n = std::min(m.candidates().size(), max_candidates_per_request);
  for (std::size_t i = 0; i < n; ++i) {
    WorkItem item = item_from(m, m.candidates()[i]);
    item.source = source;
    g.results.push_back(refusal(item, WorkStatus::not_ready,
                                "worker queue full for this requester (its share of the queue is "
                                "used up; requests over it are dropped, one answered a second)"));
  }
  write({g});
  if (o.last_log != Clock::time_point{} && now - o.last_log < std::chrono::seconds(10)) return;
  o.last_log = now;
  rt_.log().warn("requester {} is over its share of the queue: {} request(s) refused so far, "
                 "{} of its items evicted to make room for others; {} request(s) of over-share "
                 "sources or for other workers dropped on arrival",
                 source, o.refused, evicted_, endpoints_->requests.gated());
}

void WorkerNode::take_request(const msg::EpisodeRequest& m, const std::string& writer) {
  auto ready = [&](const WorkItem& i) { return catalog_.missing(i).empty(); };
  std::lock_guard<std::mutex> lock(requests_mutex_);
  if (m.worker_id() != rt_.id()) return;
  // The sending participant (the writer GUID's prefix): the queue's unit of fairness, and
  // the scope of a learner id's incarnation, so that another participant naming the same
  // learner id with a huge incarnation cannot drop or shadow that learner's requests.
  const std::string source = writer.substr(0, 24);
  auto& newest = incarnations_[source + "/" + m.learner_id().to_string()];
  if (m.incarnation() < newest) return;  // a dead incarnation's late request
  if (m.incarnation() > newest) {
    if (newest != 0) {
      const std::size_t n = queue_.drop_learner(source, m.learner_id().to_string(), m.incarnation());
      write(batcher_.forget(source, m.learner_id().to_string(), m.incarnation()));
      rt_.log().info("learner {} restarted: dropped {} item(s) of its old run",
                     text::printable(m.learner_id().to_string(), 256), n);
    }
    newest = m.incarnation();
  }
  if (m.moot_chain() != 0) {  // a chain's success elsewhere (docs/services.md rule 10)
    WorkItem scope;
    scope.source = source;
    scope.learner_id = m.learner_id().to_string();
    scope.incarnation = m.incarnation();
    chains_.notice(scope, m.moot_chain(), m.moot_after());
    if (m.candidates().empty()) return;
  }
  rt_.log().debug("request {}/{} from {}: {} candidate(s)", m.incarnation(), m.batch(),
                  text::printable(m.learner_id().to_string(), 256), m.candidates().size());
  const std::size_t wanted = std::min(m.candidates().size(), max_candidates_per_request);
  if (!queue_.admits(source, m.learner_id().to_string(), wanted)) {
    refuse_over_share(source, m);
    return;
  }
  batcher_.expect(source, m.learner_id().to_string(), m.incarnation(), m.batch(),
                  m.candidates().size(), m.answer_whole());
  std::size_t index = 0;
  std::vector<WorkItem> evicted;
  for (const auto& c : m.candidates()) {
    WorkItem item = item_from(m, c);
    item.source = source;
    if (++index > max_candidates_per_request) {
      send(refusal(item, WorkStatus::bad_request,
                   "more than " + std::to_string(max_candidates_per_request) +
                       " candidates in one request"));
      continue;
    }
    const bool is_ready = ready(item);
    if (!is_ready && !item_parked_) {  // the poll thread rechecks it as the catalog fills
      item_parked_ = true;
      request_cv_.notify_one();
    }
    if (!queue_.push(item, is_ready, Clock::now(), &evicted)) {
      send(refusal(item, WorkStatus::not_ready, "worker queue full"));
    }
  }
  // Items of the largest source that made room for this one: unanswered (that source is
  // over its share, and answering each would be a flood of our own), only counted.
  for (const WorkItem& e : evicted) write(batcher_.abandon(e));
  evicted_ += evicted.size();
}

void WorkerNode::poll(std::chrono::milliseconds wait) {
  Endpoints& e = *endpoints_;
  for (const auto& s : e.scenes.take()) {
    const std::string why = catalog_.add_scene(s.scene_hash().to_string(), s.json());
    if (!why.empty()) rt_.log().error("rejected scene: {}", why);
  }
  for (const auto& p : e.policies.take()) {
    const std::string why = catalog_.add_policy(p.policy_hash().to_string(), p.json());
    if (!why.empty()) rt_.log().error("rejected policy: {}", why);
  }
  for (const auto& t : e.trajectories.take()) {
    if (!t.error().empty()) continue;
    try {
      catalog_.add_trajectory(t.trajectory_id().to_string(), gen::from_message(t));
    } catch (const std::invalid_argument& ex) {
      rt_.log().error("rejected trajectory {}: {}", text::printable(t.trajectory_id().to_string(), 256),
                      ex.what());
    }
  }
  auto ready = [&](const WorkItem& i) { return catalog_.missing(i).empty(); };
  // A request that arrived before the constructor set the consumer sits in the reader's queue
  // (none should: learners wait for the handshake, which comes later; a rogue need not).
  for (const auto& from : e.requests.wait_take_from(std::chrono::milliseconds(0))) {
    take_request(from.sample, from.writer);
  }
  {
    // Requests are taken in the receive thread (take_request); this thread wakes early only
    // for an item parked for a scene, policy or trajectory still on its way (a wake-up per
    // request would compete with the slot that runs it for the cores).
    std::unique_lock<std::mutex> lock(requests_mutex_);
    request_cv_.wait_for(lock, wait, [&] { return item_parked_; });
    item_parked_ = false;
  }
  for (const auto& item : queue_.recheck(ready)) {
    send(refusal(item, WorkStatus::not_ready, catalog_.missing(item)));
  }
  // A source whose participant left is owed nothing: its items and incarnations are freed, so
  // that a flood's damage ends when the flooder does.
  for (const auto& gone : queue_.drop_absent(
           [&](const std::string& s) { return rt_.node().participant_present(s); })) {
    std::lock_guard<std::mutex> lock(requests_mutex_);
    incarnations_.erase(incarnations_.lower_bound(gone + "/"), incarnations_.lower_bound(gone + "0"));
    rt_.log().info("requester {} left: dropped its queued items", gone);
    batcher_.forget(gone);  // nobody is left to read what it held
  }
  write(batcher_.take_stale());
}

void WorkerNode::heartbeat(const std::string& state, std::uint32_t slots, std::uint32_t in_flight,
                           std::uint64_t completed) {
  // A newly matched learner is told at once (the handshake), not at the next tick.
  auto matched = endpoints_->requests.matched_writers();
  if (Clock::now() - last_status_ >= std::chrono::milliseconds(500) || matched != announced_) {
    rt_.publish_status(state, slots, in_flight, completed, matched);
    announced_ = std::move(matched);
    last_status_ = Clock::now();
  }
}

void WorkerNode::announce_stopping(std::uint32_t slots, std::uint32_t in_flight,
                                   std::uint64_t completed) {
  rt_.publish_status("stopping", slots, in_flight, completed,
                     endpoints_->requests.matched_writers());
}

void WorkerNode::wait_results_acknowledged(std::chrono::milliseconds timeout) {
  write(batcher_.take_all());
  endpoints_->results.wait_acknowledged(timeout);
}

}  // namespace imp::physics
