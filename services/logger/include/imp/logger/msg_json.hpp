#pragma once
// The IDL types as JSON, for the recording (docs/logger.md): every field of the type under its
// IDL name, sequences as arrays. Data types only (<imp/msg/imp.h>): no DDS entity here.
// NaN and infinities have no JSON form and are written as null.

#include <imp/msg/imp.h>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>

namespace imp::logger {

nlohmann::json to_json(const imp::msg::ServiceStatus& s);
nlohmann::json to_json(const imp::msg::Scene& s);
nlohmann::json to_json(const imp::msg::Policy& s);
nlohmann::json to_json(const imp::msg::TrajectoryRequest& s);
nlohmann::json to_json(const imp::msg::Trajectory& s);
nlohmann::json to_json(const imp::msg::EpisodeRequest& s);
nlohmann::json to_json(const imp::msg::EpisodeSummary& s);
nlohmann::json to_json(const imp::msg::EpisodeResult& s);
nlohmann::json to_json(const imp::msg::LearnerProgress& s);
nlohmann::json to_json(const imp::msg::LogRecord& s);

/// A log record, independent of the middleware (the fields of imp::msg::LogRecord).
struct LogEntry {
  std::string service;  ///< kind, e.g. "physics"
  std::string service_id;
  std::string host;
  std::uint32_t pid = 0;
  std::string level;         ///< as sent: "trace" ... "critical" (spdlog sends "warning")
  std::int64_t time_ns = 0;  ///< sender's clock, ns since the Unix epoch
  std::string message;
};

LogEntry to_log_entry(const imp::msg::LogRecord& r);
/// From a recorded imp/log sample; missing or mistyped fields throw std::invalid_argument
/// naming the field.
LogEntry log_entry_from_json(const nlohmann::json& sample);

}  // namespace imp::logger
