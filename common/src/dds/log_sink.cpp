#include "imp/dds/log_sink.hpp"

#include "imp/dds/service_runtime.hpp"
#include "imp/dds/topics.hpp"

#include <algorithm>
#include <unistd.h>

#include <chrono>

namespace imp::dds {

DdsLogSink::DdsLogSink(Node& node, std::string service, std::string service_id)
    : writer_(node, topic::log, TopicKind::log),
      service_(std::move(service)),
      service_id_(std::move(service_id)),
      host_(host_name()),
      pid_(static_cast<unsigned>(::getpid())) {}

void DdsLogSink::sink_it_(const spdlog::details::log_msg& msg) {
  imp::msg::LogRecord r;
  r.service(service_);
  r.service_id(service_id_);
  r.host(host_);
  r.pid(pid_);
  // spdlog says "warning"; the IDL's level names are short: "warn".
  const auto level = spdlog::level::to_string_view(msg.level);
  const std::string name(level.data(), level.size());
  r.level(name == "warning" ? "warn" : name);
  r.time_ns(std::chrono::duration_cast<std::chrono::nanoseconds>(msg.time.time_since_epoch()).count());
  // imp/log bounds a message to 4096 characters (idl/imp.idl); a longer one is cut, not lost.
  r.message(std::string(msg.payload.data(), std::min<std::size_t>(msg.payload.size(), 4096)));
  // sink_it_ runs under the sink's mutex: the numbers are 1, 2, 3... in the order written.
  r.seq(++seq_);
  writer_.write(r);
}

}  // namespace imp::dds
