#pragma once
// A content filter on a message's leading string member, read straight from the serialized
// sample: "is EpisodeRequest.worker_id this worker's id", "is EpisodeResult.learner_id this
// learner's id". Fast DDS's own DDS-SQL filter needs type objects, which the contract does not
// generate (idl/CMakeLists.txt); this one needs only the CDR layout of the first member (a
// uint32 length, then the characters and a NUL). Every participant registers it (Node): a
// reader on a filtered topic then drops the samples addressed to others in the receive thread,
// before they are decoded or queued. (Writers do not filter for readers: writer_qos() turns it
// off, as Fast DDS 2.9 then fails to send fragmented samples.)
//
// A writer that filtered would evaluate the filters remote readers announce, so the factory
// checks its input as from the bus: only the types and members below, one parameter of at most
// 128 characters. A sample it cannot read (short, another encapsulation) passes: the reader's
// own check (its gate) decides then.

#include <fastdds/dds/topic/IContentFilter.hpp>
#include <fastdds/dds/topic/IContentFilterFactory.hpp>

#include <cstddef>
#include <cstdint>
#include <string>

namespace imp::dds {

/// The filter class name peers use for it (ContentFilteredTopic and discovery data).
inline constexpr const char* leading_string_filter_class = "IMP_LEADING_STRING";

/// The leading string member of a type this filter serves ("" when it serves none).
std::string leading_string_member(const std::string& type_name);

/// Whether the CDR payload's leading string equals `value`; true when the payload cannot be
/// read as plain CDR (see the file comment).
bool leading_string_matches(const std::uint8_t* data, std::size_t length, const std::string& value);

class LeadingStringFilter final : public eprosima::fastdds::dds::IContentFilter {
 public:
  explicit LeadingStringFilter(std::string value) : value_(std::move(value)) {}
  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo& info,
                const GUID_t& reader) const override;
  const std::string& value() const { return value_; }

 private:
  std::string value_;
};

class LeadingStringFilterFactory final : public eprosima::fastdds::dds::IContentFilterFactory {
 public:
  /// The expression names the leading member of `type_name`; one parameter, the value.
  ReturnCode_t create_content_filter(const char* filter_class_name, const char* type_name,
                                     const eprosima::fastdds::dds::TopicDataType* data_type,
                                     const char* filter_expression,
                                     const ParameterSeq& filter_parameters,
                                     eprosima::fastdds::dds::IContentFilter*& filter_instance) override;
  ReturnCode_t delete_content_filter(const char* filter_class_name,
                                     eprosima::fastdds::dds::IContentFilter* filter_instance) override;
};

}  // namespace imp::dds
