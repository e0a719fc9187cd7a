#pragma once
// Topic names, in one place (DESIGN.md's topic table). Types are in idl/imp.idl.

namespace imp::dds::topic {

inline constexpr const char* service_status = "imp/service/status";
inline constexpr const char* scene = "imp/scene";
inline constexpr const char* trajectory_request = "imp/trajectory/request";
inline constexpr const char* trajectory = "imp/trajectory";
inline constexpr const char* episode_request = "imp/episode/request";
inline constexpr const char* episode_result = "imp/episode/result";
inline constexpr const char* learner_progress = "imp/learner/progress";
inline constexpr const char* log = "imp/log";

}  // namespace imp::dds::topic
