#pragma once
// Topic names, in one place (DESIGN.md's topic table). Types are in idl/imp.idl and idl/live.idl.

namespace imp::dds::topic {

inline constexpr const char* service_status = "imp/service/status";
inline constexpr const char* scene = "imp/scene";
inline constexpr const char* policy = "imp/policy";
inline constexpr const char* trajectory_request = "imp/trajectory/request";
inline constexpr const char* trajectory = "imp/trajectory";
inline constexpr const char* episode_request = "imp/episode/request";
inline constexpr const char* episode_result = "imp/episode/result";
inline constexpr const char* learner_progress = "imp/learner/progress";
inline constexpr const char* log = "imp/log";

// The live contract (idl/live.idl): the arm bridge and imp-physics' live role.
inline constexpr const char* arm_state = "imp/arm/state";
inline constexpr const char* arm_command = "imp/arm/command";
inline constexpr const char* arm_setpoint = "imp/arm/setpoint";
inline constexpr const char* arm_estop = "imp/arm/estop";
inline constexpr const char* arm_status = "imp/arm/status";
inline constexpr const char* arm_partner = "imp/arm/partner";  // PartnerState, where a partner is modelled

}  // namespace imp::dds::topic
