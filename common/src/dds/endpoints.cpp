#include "imp/dds/endpoints.hpp"

namespace imp::dds {

using namespace eprosima::fastdds::dds;

DataWriterQos writer_qos(TopicKind kind) {
  DataWriterQos q = DATAWRITER_QOS_DEFAULT;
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
  return q;
}

DataReaderQos reader_qos(TopicKind kind) {
  DataReaderQos q = DATAREADER_QOS_DEFAULT;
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
  return q;
}

}  // namespace imp::dds
