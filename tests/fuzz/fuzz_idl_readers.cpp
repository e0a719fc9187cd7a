// libFuzzer target: every IDL type's reader, as a service's DataReader runs it — random bytes
// as a received payload through imp::dds::GuardedPubSub (fastddsgen's type support with the
// exceptions turned into a refused sample). Any payload must be refused or give a sample that
// serializes again and whose key can be computed (or refused); an exception escaping, a
// crash or a sanitizer report is a finding. The first input byte picks the type.
#include "imp/dds/endpoints.hpp"

#include <imp/msg/impPubSubTypes.h>
#if __has_include(<imp/msg/livePubSubTypes.h>)
#include <imp/msg/livePubSubTypes.h>
#define IMP_FUZZ_LIVE 1
#endif

#include <cstdint>
#include <cstring>
#include <functional>
#include <vector>

namespace {

using eprosima::fastrtps::rtps::InstanceHandle_t;
using eprosima::fastrtps::rtps::SerializedPayload_t;

template <class PubSub>
void read_as(const std::uint8_t* data, std::size_t size) {
  imp::dds::GuardedPubSub<PubSub> type;
  SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  if (size > 0) std::memcpy(payload.data, data, size);  // an empty payload has no buffer
  payload.length = static_cast<std::uint32_t>(size);
  void* sample = type.createData();
  if (type.deserialize(&payload, sample)) {
    InstanceHandle_t handle;
    (void)type.getKey(sample, &handle, false);
    const std::uint32_t bound = type.getSerializedSizeProvider(sample)();
    SerializedPayload_t out(bound);
    (void)type.serialize(sample, &out);
  }
  type.deleteData(sample);
}

using Reader = void (*)(const std::uint8_t*, std::size_t);
const std::vector<Reader> kReaders = {
    read_as<imp::msg::ServiceStatusPubSubType>,   read_as<imp::msg::ScenePubSubType>,
    read_as<imp::msg::PolicyPubSubType>,          read_as<imp::msg::TrajectoryRequestPubSubType>,
    read_as<imp::msg::TrajectoryPubSubType>,      read_as<imp::msg::CandidateRequestPubSubType>,
    read_as<imp::msg::EpisodeRequestPubSubType>,  read_as<imp::msg::EpisodeSummaryPubSubType>,
    read_as<imp::msg::EpisodeResultPubSubType>,   read_as<imp::msg::LearnerProgressPubSubType>,
    read_as<imp::msg::CandidateResultPubSubType>,
    read_as<imp::msg::LogRecordPubSubType>,
#ifdef IMP_FUZZ_LIVE
    read_as<imp::msg::ArmStatePubSubType>,        read_as<imp::msg::ImpedanceCommandPubSubType>,
    read_as<imp::msg::SetpointPubSubType>,        read_as<imp::msg::EStopPubSubType>,
    read_as<imp::msg::ArmStatusPubSubType>,       read_as<imp::msg::PartnerStatePubSubType>,
#endif
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1 || size > (1u << 20)) return 0;
  kReaders[data[0] % kReaders.size()](data + 1, size - 1);
  return 0;
}
