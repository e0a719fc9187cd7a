#include "imp/dds/endpoints.hpp"

namespace imp::dds {

using namespace eprosima::fastdds::dds;

namespace {

// Fast DDS's default of 10 instances per endpoint is too few for keyed topics that gain a key
// per service or learner over a long session (imp ps, the logger): allow many, bounded.
template <class Qos>
void set_limits(Qos& q, TopicKind kind) {
  auto& r = q.resource_limits();
  switch (kind) {
    case TopicKind::state:  // a sample per service, scene, trajectory, learner
      r.max_instances = 4096;
      r.max_samples_per_instance = 1;
      break;
    case TopicKind::stream:  // keyed by worker or learner
      r.max_instances = 256;
      r.max_samples_per_instance = 5000;
      break;
    case TopicKind::log:  // imp/log keyed by sender, imp/learner/progress by learner
      // A reader does not free the instance of a sender whose writer is still alive: once
      // max_instances exist, records of any new sender are refused (measured with 256: a rogue
      // writing under 1000 ids locked a learner started after it out of the logger, all 8
      // of its records lost, unseen). 4096 live senders per reader; instances cost memory
      // only when used (allocated_samples below), records only until taken.
      r.max_instances = 4096;
      r.max_samples_per_instance = 1000;
      break;
    case TopicKind::sample:  // keyed by arm
    case TopicKind::command:
      r.max_instances = 64;
      r.max_samples_per_instance = 1;
      break;
  }
  r.max_samples = r.max_instances * r.max_samples_per_instance;  // Fast DDS checks this
  r.allocated_samples = 64;
}


// What writers and readers of a topic kind share.
template <class Qos>
Qos common_qos(Qos q, TopicKind kind) {
  q.reliability().kind = RELIABLE_RELIABILITY_QOS;
  switch (kind) {
    case TopicKind::state:
      q.durability().kind = TRANSIENT_LOCAL_DURABILITY_QOS;
      q.history().kind = KEEP_LAST_HISTORY_QOS;
      q.history().depth = 1;
      break;
    case TopicKind::stream:
      q.durability().kind = VOLATILE_DURABILITY_QOS;
      q.history().kind = KEEP_ALL_HISTORY_QOS;
      break;
    case TopicKind::log:
      q.durability().kind = TRANSIENT_LOCAL_DURABILITY_QOS;
      q.history().kind = KEEP_LAST_HISTORY_QOS;
      q.history().depth = 1000;
      break;
    case TopicKind::sample:
      q.reliability().kind = BEST_EFFORT_RELIABILITY_QOS;
      q.durability().kind = VOLATILE_DURABILITY_QOS;
      q.history().kind = KEEP_LAST_HISTORY_QOS;
      q.history().depth = 1;
      break;
    case TopicKind::command: {
      q.durability().kind = VOLATILE_DURABILITY_QOS;
      q.history().kind = KEEP_LAST_HISTORY_QOS;
      q.history().depth = 1;
      const auto ms = command_deadline.count();
      q.deadline().period = eprosima::fastrtps::Duration_t(
          static_cast<int32_t>(ms / 1000), static_cast<uint32_t>((ms % 1000) * 1000000));
      break;
    }
  }
  set_limits(q, kind);
  return q;
}

}  // namespace

DataWriterQos lossless_writer_qos(TopicKind kind) {
  DataWriterQos q = writer_qos(kind);
  if (kind == TopicKind::stream) {
    q.history().kind = KEEP_ALL_HISTORY_QOS;
    q.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(5, 0);
  }
  return q;
}

DataWriterQos writer_qos(TopicKind kind) {
  DataWriterQos q = common_qos(DATAWRITER_QOS_DEFAULT, kind);
  if (kind == TopicKind::stream) {
    // A keep-all writer keeps every sample until each matched reader acknowledged it, and
    // blocks (then fails) once an instance holds max_samples_per_instance: one reader that
    // stops acknowledging — stuck, or a rogue that never takes (imp-rogue silent-readers) —
    // stalled every learner and worker on the topic (measured: 4306 of 8000 evaluations in
    // 90 s instead of 8000 in 20 s). Keep-last never blocks: past `stream_writer_depth`
    // samples of an instance the oldest goes, which the readers that keep up have long had
    // (a request or result is acknowledged within a heartbeat, 25 ms).
    q.history().kind = KEEP_LAST_HISTORY_QOS;
    q.history().depth = stream_writer_depth;
  }
  // A reliable writer repairs a lost sample when a reader NACKs it, and a reader NACKs in
  // answer to a heartbeat: with Fast DDS's default 3 s heartbeat period, a lost last packet
  // of a burst (a request, a result) waited seconds. A short period makes a loss cost tens
  // of milliseconds; the heartbeat is a few dozen bytes per matched reader.
  auto& times = q.reliable_writer_qos().times;
  const eprosima::fastrtps::Duration_t heartbeat =
      kind == TopicKind::stream ? eprosima::fastrtps::Duration_t(0, 25000000)
                                : eprosima::fastrtps::Duration_t(0, 100000000);
  times.heartbeatPeriod = heartbeat;
  times.nackResponseDelay = eprosima::fastrtps::Duration_t(0, 1000000);
  // After each sample sent, the writer arms a NACK-suppression timer per reader; at Fast DDS's
  // default of 0 it fires at once, a wake-up of the event thread (and a lock on the writer)
  // for every request and result (measured, docs/services-measurements.md: DHC on 2 real
  // workers, 5 ms instead of 0 took the learner's context switches from 15.3k to 11.6-12.7k
  // per 3000 episodes). As long as the heartbeat period, it expires together with the heartbeat the
  // same sample armed, and one wake-up of the event thread serves both: learner context
  // switches per committed episode 1.69 -> 1.48 (DHC, 2 workers; CMA-ES of population 96,
  // with a few messages per generation, within the noise), the same rate. The price: a NACK
  // that comes within a heartbeat period of its sample's sending (after a heartbeat armed by
  // an earlier sample) is answered after the next heartbeat instead, at most one period
  // (25 ms) later.
  times.nackSupressionDuration = heartbeat;
  // No filtering for readers at the writer: readers filter on arrival (Node::filtered_topic).
  // Fast DDS 2.9 cannot send a fragmented sample to a reader it filters for: every such
  // sample failed with "Cannot add RTPS submesage to the CDRMessage. Buffer too small" and
  // never arrived (results over 1472 bytes on a namespace link, integration.netns_link_cut:
  // the learner waited for ever); large requests and results fragment on loopback too.
  q.writer_resource_limits().reader_filters_allocation =
      eprosima::fastrtps::ResourceLimitedContainerConfig(0, 0, 0);
  // Liveliness stays Fast DDS's default (automatic, no lease): nothing here reads a writer's
  // liveliness. A dead service is noticed by its status heartbeat's age (the learner's loss
  // rule, imp ps's freshness) and its participant by the participant lease. A 2 s lease on
  // the state writers (until the twenty-first session) made every participant assert it to
  // every other one every 0.5 s, each a reliable message with its heartbeat and ACKNACK:
  // 28 packets sent and 19 received a second at a learner among 3 services, a sixth of its
  // CPU while idle.
  return q;
}

DataReaderQos reader_qos(TopicKind kind) {
  DataReaderQos q = common_qos(DATAREADER_QOS_DEFAULT, kind);
  q.reliable_reader_qos().times.heartbeatResponseDelay = eprosima::fastrtps::Duration_t(0, 1000000);
  q.reliable_reader_qos().times.initialAcknackDelay = eprosima::fastrtps::Duration_t(0, 1000000);
  return q;
}

std::string handle_hex(const eprosima::fastrtps::rtps::InstanceHandle_t& handle) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  out.reserve(32);
  for (std::size_t i = 0; i < 16; ++i) {
    const unsigned byte = handle.value[i];
    out += digits[(byte >> 4) & 0xF];
    out += digits[byte & 0xF];
  }
  return out;
}

}  // namespace imp::dds
