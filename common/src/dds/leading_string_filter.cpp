#include "imp/dds/leading_string_filter.hpp"

#include <cstring>

namespace imp::dds {

using eprosima::fastdds::dds::IContentFilter;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {
constexpr std::size_t max_value = 128;  // the contract's bound on service ids (idl/imp.idl)
}

std::string leading_string_member(const std::string& type_name) {
  if (type_name == "imp::msg::EpisodeRequest") return "worker_id";
  if (type_name == "imp::msg::EpisodeResult") return "learner_id";
  return "";
}

bool leading_string_matches(const std::uint8_t* data, std::size_t length, const std::string& value) {
  // The encapsulation header: 0x00 0x00 big-endian CDR, 0x00 0x01 little-endian; then options.
  if (data == nullptr || length < 8 || data[0] != 0 || data[1] > 1) return true;
  const bool little = data[1] == 1;
  const std::uint8_t* n = data + 4;
  const std::uint32_t size = little ? (std::uint32_t{n[0]} | std::uint32_t{n[1]} << 8 |
                                       std::uint32_t{n[2]} << 16 | std::uint32_t{n[3]} << 24)
                                    : (std::uint32_t{n[3]} | std::uint32_t{n[2]} << 8 |
                                       std::uint32_t{n[1]} << 16 | std::uint32_t{n[0]} << 24);
  // The length counts the terminating NUL; one that runs past the payload is not ours to judge.
  if (size == 0 || size > length - 8) return true;
  return size - 1 == value.size() && std::memcmp(data + 8, value.data(), value.size()) == 0;
}

bool LeadingStringFilter::evaluate(const SerializedPayload& payload, const FilterSampleInfo&,
                                   const GUID_t&) const {
  return leading_string_matches(payload.data, payload.length, value_);
}

ReturnCode_t LeadingStringFilterFactory::create_content_filter(
    const char* filter_class_name, const char* type_name,
    const eprosima::fastdds::dds::TopicDataType*, const char* filter_expression,
    const ParameterSeq& filter_parameters, IContentFilter*& filter_instance) {
  if (filter_class_name == nullptr || std::strcmp(filter_class_name, leading_string_filter_class) != 0 ||
      type_name == nullptr) {
    return ReturnCode_t::RETCODE_BAD_PARAMETER;
  }
  const std::string member = leading_string_member(type_name);
  if (member.empty()) return ReturnCode_t::RETCODE_BAD_PARAMETER;
  // A parameter update comes without an expression; the filter then stays on its member.
  if (filter_expression == nullptr && filter_instance == nullptr) return ReturnCode_t::RETCODE_BAD_PARAMETER;
  if (filter_expression != nullptr && member != filter_expression) return ReturnCode_t::RETCODE_BAD_PARAMETER;
  if (filter_parameters.length() != 1 || filter_parameters[0] == nullptr) {
    return ReturnCode_t::RETCODE_BAD_PARAMETER;
  }
  const std::size_t n = ::strnlen(filter_parameters[0], max_value + 1);
  if (n == 0 || n > max_value) return ReturnCode_t::RETCODE_BAD_PARAMETER;
  // An update replaces the instance (ours: made here), only once the new one is valid.
  delete static_cast<LeadingStringFilter*>(filter_instance);
  filter_instance = new LeadingStringFilter(std::string(filter_parameters[0], n));
  return ReturnCode_t::RETCODE_OK;
}

ReturnCode_t LeadingStringFilterFactory::delete_content_filter(const char* filter_class_name,
                                                               IContentFilter* filter_instance) {
  if (filter_class_name == nullptr || std::strcmp(filter_class_name, leading_string_filter_class) != 0) {
    return ReturnCode_t::RETCODE_BAD_PARAMETER;
  }
  delete static_cast<LeadingStringFilter*>(filter_instance);
  return ReturnCode_t::RETCODE_OK;
}

}  // namespace imp::dds
