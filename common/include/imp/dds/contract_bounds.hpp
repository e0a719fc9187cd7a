#pragma once
// The contract's size bounds (idl/imp.idl and idl/live.idl state each in its type, and why),
// enforced where every sample enters a service: imp::dds::GuardedPubSub drops a payload larger
// than its type's largest sample before decoding it; the decoders, patched at build time
// (idl/bounded_strings.cmake), refuse a string longer than its string<N> or holding a NUL and
// a sequence count over its bound before sizing anything; and within_contract checks the
// decoded sample once more (a false return makes Fast DDS drop it; the drop is counted): a
// second line that also holds a sample built in this process, should a patch stop matching
// what a newer fastddsgen generates.
// tests/unit/common/idl_bounds_test.cpp reads the IDL and holds the decoders and these
// functions to it.

#include <imp/msg/imp.h>
#include <imp/msg/live.h>

#include <cstddef>
#include <cstdint>

namespace imp::dds {

/// The most bytes a serialized sample of `T` may take (encapsulation header included): that
/// of the largest sample the IDL's bounds allow, as fastddsgen computes it.
template <class T>
std::uint32_t max_payload_bytes() {
  static const std::uint32_t bytes = static_cast<std::uint32_t>(T::getMaxCdrSerializedSize() + 4u);
  return bytes;
}

/// Whether a decoded sample fits the bounds above. Types without a check fit.
template <class T>
bool within_contract(const T&) {
  return true;
}
bool within_contract(const msg::ServiceStatus& s);
bool within_contract(const msg::Scene& s);
bool within_contract(const msg::Policy& s);
bool within_contract(const msg::TrajectoryRequest& s);
bool within_contract(const msg::Trajectory& s);
bool within_contract(const msg::EpisodeRequest& s);
bool within_contract(const msg::EpisodeResult& s);
bool within_contract(const msg::LearnerProgress& s);
bool within_contract(const msg::LogRecord& s);
// idl/live.idl: fastddsgen's own decoder would take a 17-element sequence<double, 16> (the
// patched one refuses it); these check the decoded sample again.
bool within_contract(const msg::ArmState& s);
bool within_contract(const msg::ImpedanceCommand& s);
bool within_contract(const msg::Setpoint& s);
bool within_contract(const msg::ArmStatus& s);
bool within_contract(const msg::PartnerState& s);

}  // namespace imp::dds
