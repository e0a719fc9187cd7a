#pragma once
// The live contract's types (idl/live.idl) as JSON, as msg_json.hpp does for idl/imp.idl:
// every field under its IDL name, sequences as arrays, octets as numbers.

#include <imp/msg/live.h>
#include <nlohmann/json.hpp>

namespace imp::logger {

nlohmann::json to_json(const imp::msg::ArmState& s);
nlohmann::json to_json(const imp::msg::ImpedanceCommand& s);
nlohmann::json to_json(const imp::msg::Setpoint& s);
nlohmann::json to_json(const imp::msg::EStop& s);
nlohmann::json to_json(const imp::msg::ArmStatus& s);
nlohmann::json to_json(const imp::msg::PartnerState& s);

}  // namespace imp::logger
