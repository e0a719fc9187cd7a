#pragma once
// A spdlog sink that publishes every log record on imp/log (service, id, host, pid, level,
// time, message, and seq: 1, 2, 3... per sink, i.e. per process), so that `imp tail` and the logger see all services' logs.

#include "imp/dds/endpoints.hpp"

#include <imp/msg/impPubSubTypes.h>
#include <spdlog/sinks/base_sink.h>

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

namespace imp::dds {

class DdsLogSink final : public spdlog::sinks::base_sink<std::mutex> {
 public:
  DdsLogSink(Node& node, std::string service, std::string service_id);
  /// Waits (bounded) until the readers have the records written so far.
  void wait_acknowledged(std::chrono::milliseconds timeout) { writer_.wait_acknowledged(timeout); }

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override;
  void flush_() override {}

 private:
  Writer<imp::msg::LogRecordPubSubType, imp::msg::LogRecord> writer_;
  std::string service_, service_id_, host_;
  unsigned pid_;
  std::uint64_t seq_ = 0;  ///< records written so far (LogRecord.seq of the last one)
};

}  // namespace imp::dds
