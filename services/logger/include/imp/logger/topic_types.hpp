#pragma once
// Every topic imp-logger records, with its IDL type, QoS kind and the IDL file that defines it
// (idl/imp.idl, idl/live.idl), and the CDR <-> type conversions of the recording. The list is
// the one place a new topic is added: the logger's readers, `imp replay`'s writers and
// `imp log-read`'s decoding are all made from it. Data types and type supports only, no DDS
// entity (the QoS kind mirrors imp::dds::TopicKind; the DDS side maps it).

#include "imp/dds/topics.hpp"
#include "imp/logger/live_json.hpp"
#include "imp/logger/msg_json.hpp"

#include <imp/msg/impPubSubTypes.h>
#include <imp/msg/livePubSubTypes.h>
#include <fastdds/rtps/common/SerializedPayload.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace imp::logger {

enum class TopicQos { state, stream, log, sample, command };

struct TopicInfo {
  const char* topic;
  TopicQos qos;
  const char* idl;  ///< the IDL file (without .idl) that defines the type
};

template <class PubSub, class Data>
struct TopicTag {
  using pubsub = PubSub;
  using data = Data;
};

/// Calls f(TopicInfo, TopicTag<PubSub, Data>{}) for every recorded topic, in a fixed order
/// (the MCAP channel ids follow it).
template <class F>
void for_each_topic(F&& f) {
  namespace t = imp::dds::topic;
  namespace m = imp::msg;
  f(TopicInfo{t::log, TopicQos::log, "imp"}, TopicTag<m::LogRecordPubSubType, m::LogRecord>{});
  f(TopicInfo{t::service_status, TopicQos::state, "imp"},
    TopicTag<m::ServiceStatusPubSubType, m::ServiceStatus>{});
  f(TopicInfo{t::scene, TopicQos::state, "imp"}, TopicTag<m::ScenePubSubType, m::Scene>{});
  f(TopicInfo{t::policy, TopicQos::state, "imp"}, TopicTag<m::PolicyPubSubType, m::Policy>{});
  f(TopicInfo{t::trajectory_request, TopicQos::state, "imp"},
    TopicTag<m::TrajectoryRequestPubSubType, m::TrajectoryRequest>{});
  f(TopicInfo{t::trajectory, TopicQos::state, "imp"},
    TopicTag<m::TrajectoryPubSubType, m::Trajectory>{});
  f(TopicInfo{t::episode_request, TopicQos::stream, "imp"},
    TopicTag<m::EpisodeRequestPubSubType, m::EpisodeRequest>{});
  f(TopicInfo{t::episode_result, TopicQos::stream, "imp"},
    TopicTag<m::EpisodeResultPubSubType, m::EpisodeResult>{});
  f(TopicInfo{t::learner_progress, TopicQos::log, "imp"},
    TopicTag<m::LearnerProgressPubSubType, m::LearnerProgress>{});
  f(TopicInfo{t::arm_state, TopicQos::sample, "live"},
    TopicTag<m::ArmStatePubSubType, m::ArmState>{});
  f(TopicInfo{t::arm_command, TopicQos::command, "live"},
    TopicTag<m::ImpedanceCommandPubSubType, m::ImpedanceCommand>{});
  f(TopicInfo{t::arm_setpoint, TopicQos::command, "live"},
    TopicTag<m::SetpointPubSubType, m::Setpoint>{});
  f(TopicInfo{t::arm_estop, TopicQos::state, "live"}, TopicTag<m::EStopPubSubType, m::EStop>{});
  f(TopicInfo{t::arm_status, TopicQos::state, "live"},
    TopicTag<m::ArmStatusPubSubType, m::ArmStatus>{});
  f(TopicInfo{t::arm_partner, TopicQos::sample, "live"},
    TopicTag<m::PartnerStatePubSubType, m::PartnerState>{});
}

/// The text of idl/<name>.idl as it was when the program was built ("imp", "live"); throws
/// std::invalid_argument for another name.
const std::string& idl_text(const std::string& name);

/// The schema text of the recording: idl_text(name) without its comments and blank lines (the
/// type definitions as written; the comments, with units, stay in idl/).
std::string schema_text(const std::string& name);

/// `sample` serialized by its type support as it travels: the 4-byte encapsulation header
/// (CDR, little-endian), then the CDR body. Throws std::runtime_error when it cannot be.
template <class PubSub, class Data>
std::vector<std::uint8_t> encode_cdr(const Data& sample, PubSub& type) {
  Data& d = const_cast<Data&>(sample);  // the type support's API takes a non-const pointer
  const std::uint32_t size = type.getSerializedSizeProvider(&d)();
  eprosima::fastrtps::rtps::SerializedPayload_t payload(size);
  if (!type.serialize(&d, &payload))
    throw std::runtime_error(std::string("cannot serialize a ") + type.getName());
  return {payload.data, payload.data + payload.length};
}

/// Decodes `size` bytes of CDR (as encode_cdr writes them) of the IDL type `type_name`
/// (e.g. "imp::msg::EpisodeResult") with the project's type supports into the JSON of
/// msg_json.hpp / live_json.hpp. Throws std::invalid_argument naming the type when the type is
/// unknown or the bytes are not a valid sample of it.
nlohmann::json decode_cdr_json(const std::string& type_name, const std::uint8_t* data,
                               std::size_t size);

/// The largest CDR sample decode_cdr_json accepts (64 MiB): a recording is outside input.
inline constexpr std::size_t max_cdr_sample_bytes = 64u << 20;

}  // namespace imp::logger
