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
    case TopicKind::log:
      r.max_instances = 256;
      r.max_samples_per_instance = 1000;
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
  }
  set_limits(q, kind);
  return q;
}

}  // namespace

DataWriterQos writer_qos(TopicKind kind) {
  DataWriterQos q = common_qos(DATAWRITER_QOS_DEFAULT, kind);
  if (kind == TopicKind::state) {
    // Liveliness lease 2 s: readers see a writer's instances lose their writer when its
    // process dies (the learner's own check is the status heartbeat's age).
    q.liveliness().kind = AUTOMATIC_LIVELINESS_QOS;
    q.liveliness().lease_duration = eprosima::fastrtps::Duration_t(2, 0);
    q.liveliness().announcement_period = eprosima::fastrtps::Duration_t(0, 500000000);
  }
  return q;
}

DataReaderQos reader_qos(TopicKind kind) { return common_qos(DATAREADER_QOS_DEFAULT, kind); }

}  // namespace imp::dds
