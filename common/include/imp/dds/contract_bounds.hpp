#pragma once
// The contract's size bounds for idl/imp.idl, enforced where every sample enters a service:
// imp::dds::GuardedPubSub drops a payload larger than its type's bound before decoding it, and
// a decoded sample whose strings or sequences exceed the bounds below (a false return makes
// Fast DDS drop the sample; the drop is counted). Ids, hashes, kinds and hosts are string<N> in
// the IDL, whose generated decoder refuses a longer one (idl/bounded_strings.cmake); the rest
// state their bound as "[<= N]" (idl/imp.idl says why they are not bounded in the type).
//
// Bounds, and why (tests/unit/common/idl_bounds_test.cpp reads the IDL and holds the decoders
// and these functions to it):
//   128  service, learner and worker ids   (ServiceRuntime refuses longer ids)
//    64  hashes and trajectory ids          (16 hex digits today)
//    32  kinds, states, levels, algorithms  (short words)
//   255  host names                         (the DNS limit for a name)
//  4096  messages, reasons, errors, paths   (writers cut them to this)
//  1 MiB scene, policy and trajectory-spec documents (workers refuse larger ones)
//  1024  request writers listed in one status (learners a worker has matched)
//   256  candidates per request, answers per result; 10^4 weights per candidate (a policy's most)
//    16  per-joint values
//  Trajectory: arrays of at most (10^6 + 1) x 16 doubles (scenes have at most 10^6 steps).

#include <imp/msg/imp.h>
#include <imp/msg/live.h>

#include <cstddef>
#include <cstdint>

namespace imp::dds {

/// The most bytes a serialized sample of `T` may take (encapsulation header included).
template <class T>
constexpr std::uint32_t max_payload_bytes() {
  return 1u << 20;  // types without documents or arrays are far below this
}
template <>
constexpr std::uint32_t max_payload_bytes<msg::Scene>() { return (1u << 20) + 4096; }
template <>
constexpr std::uint32_t max_payload_bytes<msg::Policy>() { return (1u << 20) + 4096; }
template <>
constexpr std::uint32_t max_payload_bytes<msg::TrajectoryRequest>() { return (1u << 20) + 4096; }
template <>
constexpr std::uint32_t max_payload_bytes<msg::EpisodeRequest>() {
  return 256u * (10000u * 8u + 64u) + 4096u;  // 256 candidates of 10^4 weights
}
template <>
constexpr std::uint32_t max_payload_bytes<msg::EpisodeResult>() {
  return 256u * (2u * 4096u + 512u) + 4096u;  // 256 answers, message and reason at their bound
}
template <>
constexpr std::uint32_t max_payload_bytes<msg::Trajectory>() {
  return 5u * (1000001u * 16u * 8u + 8u) + 8192u;  // five arrays, the largest scene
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
