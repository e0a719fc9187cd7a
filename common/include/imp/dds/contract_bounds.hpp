#pragma once
// The contract's size bounds (idl/imp.idl and idl/live.idl state each in its type, and why),
// enforced where every sample enters a service: imp::dds::GuardedPubSub drops a payload larger
// than its type's largest sample before decoding it, and a decoded sample whose sequences
// exceed their bounds (no generated decoder checks those; a false return makes Fast DDS drop
// the sample; the drop is counted). Strings are refused by the patched decoders
// (idl/bounded_strings.cmake) when longer than their string<N> or holding a NUL; the checks
// below hold them too, for a sample built in this process.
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
// idl/live.idl bounds its sequences in the type, but fastddsgen's decoder does not check them
// (a 17-element sequence<double, 16> decodes as 17): these do. Its string<N> fields are
// refused by the patched decoder when longer than N or holding a NUL.
bool within_contract(const msg::ArmState& s);
bool within_contract(const msg::ImpedanceCommand& s);
bool within_contract(const msg::Setpoint& s);
bool within_contract(const msg::ArmStatus& s);
bool within_contract(const msg::PartnerState& s);

}  // namespace imp::dds
