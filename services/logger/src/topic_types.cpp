#include "imp/logger/topic_types.hpp"

#include <functional>
#include <map>

namespace imp::logger {

namespace detail {
extern const char* const imp_idl_text;   // generated at build time from idl/imp.idl
extern const char* const live_idl_text;  // ... and idl/live.idl
}  // namespace detail

const std::string& idl_text(const std::string& name) {
  static const std::string imp = detail::imp_idl_text;
  static const std::string live = detail::live_idl_text;
  if (name == "imp") return imp;
  if (name == "live") return live;
  throw std::invalid_argument("no embedded IDL named '" + name + "' (expected imp or live)");
}

std::string schema_text(const std::string& name) {
  const std::string& idl = idl_text(name);
  std::string out;
  std::size_t pos = 0;
  while (pos < idl.size()) {
    std::size_t end = idl.find('\n', pos);
    if (end == std::string::npos) end = idl.size();
    std::string line = idl.substr(pos, end - pos);
    pos = end + 1;
    // The IDL has no string literals, so "//" always starts a comment.
    const std::size_t comment = line.find("//");
    if (comment != std::string::npos) line.erase(comment);
    while (!line.empty() && (line.back() == ' ' || line.back() == '\t' || line.back() == '\r'))
      line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    out += line;
    out += '\n';
  }
  return out;
}

namespace {

using Decoder = std::function<nlohmann::json(const std::uint8_t*, std::size_t)>;

std::map<std::string, Decoder> make_decoders() {
  std::map<std::string, Decoder> out;
  for_each_topic([&](const TopicInfo&, auto tag) {
    using Tag = decltype(tag);
    typename Tag::pubsub type;
    const std::string name = type.getName();
    out[name] = [name](const std::uint8_t* data, std::size_t size) {
      typename Tag::pubsub support;
      eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
      std::copy(data, data + size, payload.data);
      payload.length = static_cast<std::uint32_t>(size);
      typename Tag::data sample;
      bool ok = false;
      try {
        ok = support.deserialize(&payload, &sample);
      } catch (const std::exception& e) {
        throw std::invalid_argument(name + ": not a valid CDR sample (" + e.what() + ")");
      } catch (...) {
      }
      if (!ok) throw std::invalid_argument(name + ": not a valid CDR sample");
      return to_json(sample);
    };
  });
  return out;
}

}  // namespace

nlohmann::json decode_cdr_json(const std::string& type_name, const std::uint8_t* data,
                               std::size_t size) {
  static const auto decoders = make_decoders();
  const auto it = decoders.find(type_name);
  if (it == decoders.end())
    throw std::invalid_argument("unknown type '" + type_name + "' (not in idl/imp.idl or idl/live.idl)");
  if (size < 4 || size > max_cdr_sample_bytes)
    throw std::invalid_argument(type_name + ": " + std::to_string(size) +
                                " bytes (expected 4 .. " + std::to_string(max_cdr_sample_bytes) +
                                ")");
  return it->second(data, size);
}

}  // namespace imp::logger
