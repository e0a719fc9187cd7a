// imp::dds::GuardedPubSub drops samples beyond the contract's bounds (contract_bounds.hpp):
// an over-long string or sequence decoded from a well-formed payload, and a payload larger
// than its type's bound before it is decoded. Both are counted.
#include "imp/dds/endpoints.hpp"

#include "wire_payload.hpp"

#include <imp/msg/impPubSubTypes.h>
#include <imp/msg/livePubSubTypes.h>

#include <gtest/gtest.h>

#include <cstring>
#include <sys/resource.h>
#include <string>

namespace imp::dds {
namespace {

using Guarded = GuardedPubSub<msg::ServiceStatusPubSubType>;
using Writers = std::remove_reference_t<decltype(msg::ServiceStatus().request_writers())>;

// Serialized by the generated type support, which checks no bounds: what a rogue would send.
test::Payload wire(const msg::ServiceStatus& s) { return test::wire<msg::ServiceStatusPubSubType>(s); }

msg::ServiceStatus status(const std::string& id) {
  msg::ServiceStatus s;
  s.service_id(id);
  s.kind("physics");
  s.host("h1");
  s.state("idle");
  return s;
}

TEST(ContractBounds, AStatusWithinTheBoundsIsTaken) {
  Guarded guarded;
  auto p = wire(status(std::string(128, 'a')));
  msg::ServiceStatus out;
  EXPECT_TRUE(guarded.deserialize(&p, &out));
  EXPECT_EQ(out.service_id().size(), 128u);
}

TEST(ContractBounds, OverLongStringsAndSequencesAreDroppedAndCounted) {
  Guarded guarded;
  const auto before = Guarded::rejected();
  msg::ServiceStatus out;
  // service_id is string<128>: the struct holds no more, so the rogue's 136 characters are
  // written into the payload (8 more keep every later member aligned).
  const auto fits = wire(status(std::string(128, 'a')));
  auto long_id = test::grow_string(fits, 128, 'a', 8);
  EXPECT_FALSE(guarded.deserialize(long_id.get(), &out));
  auto long_host = status("w1");
  long_host.host(std::string(255, 'h'));
  const auto host_fits = wire(long_host);
  auto p2 = test::grow_string(host_fits, 255, 'h', 8);
  EXPECT_FALSE(guarded.deserialize(p2.get(), &out));
  auto many_writers = status("w1");
  many_writers.request_writers(Writers(1025, std::string(32, '0')));
  auto p3 = wire(many_writers);
  EXPECT_FALSE(guarded.deserialize(&p3, &out));
  EXPECT_EQ(Guarded::rejected(), before + 3);
}

TEST(ContractBounds, APayloadLargerThanItsTypesBoundIsDroppedBeforeDecoding) {
  Guarded guarded;
  const auto before = Guarded::rejected();
  auto s = status("w1");
  // 2 MiB: far above the largest ServiceStatus (1024 request writers of 32 digits: ~38 kB).
  s.request_writers(Writers(60000, std::string(32, '0')));
  auto p = wire(s);
  msg::ServiceStatus out;
  EXPECT_FALSE(guarded.deserialize(&p, &out));
  EXPECT_EQ(Guarded::rejected(), before + 1);
  EXPECT_TRUE(out.service_id().size() == 0 && out.request_writers().empty());  // not decoded at all
}

// A payload no encoder writes (cut short, or a string count past its end): refused by the
// decoder, and counted like a sample over the bounds, so that REJECTED in `imp ps` shows it.
TEST(ContractBounds, UndecodablePayloadsAreDroppedAndCounted) {
  Guarded guarded;
  const auto before = Guarded::rejected();
  msg::ServiceStatus out;
  auto cut = wire(status("w1"));
  cut.length = 9;  // the encapsulation and half the first string's length
  EXPECT_FALSE(guarded.deserialize(&cut, &out));
  auto lying = wire(status("w1"));
  const std::uint32_t huge = 0x7FFFFFFF;  // service_id's count, far past the payload's end
  std::memcpy(lying.data + 4, &huge, sizeof huge);
  EXPECT_FALSE(guarded.deserialize(&lying, &out));
  EXPECT_EQ(Guarded::rejected(), before + 2);
  auto fine = wire(status("w1"));
  EXPECT_TRUE(guarded.deserialize(&fine, &out));  // and a good one still decodes
  EXPECT_EQ(Guarded::rejected(), before + 2);
}

// Fast DDS 2.9 finds the key of a sample sent without one by decoding it into a key object
// and calling getKey on that object (whatever the decode returned); the take decodes it again.
// Both refuse a bad sample: it must still count once.
TEST(ContractBounds, ASampleDecodedForItsKeyAndThenTakenCountsOnce) {
  Guarded guarded;
  const auto before = Guarded::rejected();
  auto cut = wire(status("w1"));
  cut.length = 9;
  msg::ServiceStatus key_object, taken;
  eprosima::fastrtps::rtps::InstanceHandle_t handle;
  EXPECT_FALSE(guarded.deserialize(&cut, &key_object));  // the key path
  EXPECT_TRUE(guarded.getKey(&key_object, &handle, false));
  EXPECT_FALSE(guarded.deserialize(&cut, &taken));  // the take
  EXPECT_EQ(Guarded::rejected(), before + 1);
  // A refusal not followed by getKey on its object (a sample that carried its key) counts,
  // and a getKey on another object undoes nothing.
  EXPECT_FALSE(guarded.deserialize(&cut, &taken));
  EXPECT_TRUE(guarded.getKey(&key_object, &handle, false));
  EXPECT_EQ(Guarded::rejected(), before + 2);
  // A good decode in between forgets the refusal: its getKey undoes nothing.
  EXPECT_FALSE(guarded.deserialize(&cut, &key_object));
  auto fine = wire(status("w1"));
  EXPECT_TRUE(guarded.deserialize(&fine, &taken));
  EXPECT_TRUE(guarded.getKey(&key_object, &handle, false));
  EXPECT_EQ(Guarded::rejected(), before + 3);
}

// How much the process's peak memory (kB) grew during `f`: what a decode allocated and used.
template <class F>
long peak_growth_kb(F&& f) {
  rusage before{};
  getrusage(RUSAGE_SELF, &before);
  f();
  rusage after{};
  getrusage(RUSAGE_SELF, &after);
  return after.ru_maxrss - before.ru_maxrss;
}

// fastddsgen's reader for a sequence<string<N>, M> sizes the vector from the count on the
// wire before it reads an element: a 2^24 count in a small payload made it allocate and zero
// 16.7 M fixed_string<32> (550 MB) before the first string failed to decode. The patched
// reader refuses a count over M first (idl/bounded_strings.cmake): shown by the peak memory.
TEST(ContractBounds, ASequenceOfBoundedStringsRefusesACountOverItsBoundBeforeSizingIt) {
  Guarded guarded;
  auto s = status("w1");
  s.request_writers(Writers(1, std::string(32, 'Q')));
  auto lying = wire(s);
  const long at = test::find_string(lying, 32, 'Q');
  ASSERT_GT(at, 4);
  msg::ServiceStatus out;
  for (const std::uint32_t count : {1025u, 1u << 24}) {
    std::memcpy(lying.data + at - 4, &count, sizeof count);  // the sequence's count
    bool decoded = true;
    EXPECT_LT(peak_growth_kb([&] { decoded = guarded.deserialize(&lying, &out); }), 64 * 1024)
        << count << ": peak memory grew (kB)";
    EXPECT_FALSE(decoded) << count;
  }
  const std::uint32_t one = 1;
  std::memcpy(lying.data + at - 4, &one, sizeof one);
  EXPECT_TRUE(guarded.deserialize(&lying, &out));  // the untouched sample still decodes
  ASSERT_EQ(out.request_writers().size(), 1u);
  EXPECT_EQ(out.request_writers()[0].to_string(), std::string(32, 'Q'));
}

// Fast CDR's reader of a sequence refuses only a count larger than the bytes left, then sizes
// the vector from it: 4 MB of weights declaring 4 million candidates made it construct 4 million
// CandidateRequests (~300 MB) before failing. imp::msg::read_bounded refuses a count over the
// sequence's bound (256) first.
TEST(ContractBounds, ASequenceRefusesACountOverItsBoundBeforeSizingIt) {
  GuardedPubSub<msg::EpisodeRequestPubSubType> guarded;
  msg::EpisodeRequest r;
  r.worker_id("w1");
  r.steps(0xDEADBEEFu);  // a marker: the candidates' count follows it
  r.candidates().resize(52);
  for (auto& c : r.candidates()) c.weights(std::vector<double>(10000, 0.5));
  auto lying = test::wire<msg::EpisodeRequestPubSubType>(r);
  long at = -1;
  for (std::size_t i = 4; i + 8 <= lying.length; i += 4) {
    std::uint32_t v;
    std::memcpy(&v, lying.data + i, 4);
    if (v == 0xDEADBEEFu) at = static_cast<long>(i) + 4;
  }
  ASSERT_GT(at, 0);
  msg::EpisodeRequest out;
  EXPECT_TRUE(guarded.deserialize(&lying, &out));
  EXPECT_EQ(out.candidates().size(), 52u);
  for (const std::uint32_t count : {257u, 4000000u}) {
    std::memcpy(lying.data + at, &count, sizeof count);
    bool decoded = true;
    EXPECT_LT(peak_growth_kb([&] { decoded = guarded.deserialize(&lying, &out); }), 64 * 1024)
        << count << ": peak memory grew (kB)";
    EXPECT_FALSE(decoded) << count;
  }
}

// Every type is bounded in the IDL, so fastddsgen sizes it at its largest sample; Fast DDS
// would preallocate each payload at that size (640 MB for a Trajectory) and drop a larger
// payload itself, uncounted. GuardedPubSub says unbounded, starts payloads small, and keeps
// the largest size as the bound it checks.
TEST(ContractBounds, NoTypeIsPreallocatedAtItsLargestSample) {
  GuardedPubSub<msg::TrajectoryPubSubType> trajectory;
  GuardedPubSub<msg::EpisodeRequestPubSubType> request;
  GuardedPubSub<msg::ServiceStatusPubSubType> status_type;
  GuardedPubSub<msg::ArmStatePubSubType> arm_state;
  EXPECT_TRUE(msg::TrajectoryPubSubType().is_bounded());  // what fastddsgen says
  using Type = eprosima::fastdds::dds::TopicDataType;
  const std::vector<const Type*> types{&trajectory, &request, &status_type, &arm_state};
  for (const Type* t : types) {
    EXPECT_FALSE(t->is_bounded()) << t->getName();
    EXPECT_LE(t->m_typeSize, 64u * 1024u) << t->getName();
  }
  EXPECT_TRUE(trajectory.sized_by_sample());
  EXPECT_FALSE(arm_state.sized_by_sample());
  EXPECT_GT(max_payload_bytes<msg::Trajectory>(), 5u * 16000016u * 8u);  // five full arrays
  EXPECT_GT(max_payload_bytes<msg::EpisodeRequest>(), 256u * 10000u * 8u);
}

TEST(ContractBounds, EveryCheckedTypeHasItsBounds) {
  msg::EpisodeRequest r;
  r.worker_id("w1");
  r.candidates(std::vector<msg::CandidateRequest>(256));
  EXPECT_TRUE(within_contract(r));
  r.candidates(std::vector<msg::CandidateRequest>(257));
  EXPECT_FALSE(within_contract(r));
  msg::EpisodeResult res;
  res.results().resize(2);
  res.results()[1].message(std::string(4096, 'm'));
  EXPECT_TRUE(within_contract(res));
  res.results()[1].message(std::string(4097, 'm'));
  EXPECT_FALSE(within_contract(res));
  res.results()[1].message("");
  res.results()[0].summary().tracking_rmse(std::vector<double>(17));
  EXPECT_FALSE(within_contract(res));
  res.results() = std::vector<msg::CandidateResult>(257);
  EXPECT_FALSE(within_contract(res));
  msg::Scene scene;
  scene.json(std::string((1u << 20) + 1, ' '));
  EXPECT_FALSE(within_contract(scene));
}

// A bounded id is refused when it does not fit, not cut to one that does: without
// idl/bounded_strings.cmake the decoder kept the first 64 characters (or those before a NUL),
// so a commander id "<allowed id><anything>" or "<allowed id>\0x" decoded as the allowed one.
TEST(ContractBounds, AnIdLongerThanItsBoundOrWithANulIsRefusedNotCut) {
  using GuardedCommand = GuardedPubSub<msg::ImpedanceCommandPubSubType>;
  GuardedCommand reader;
  const auto before = GuardedCommand::rejected();
  msg::ImpedanceCommand command;
  command.arm_id("omx");
  command.commander_id(std::string(64, 'c'));
  const auto fits = test::wire<msg::ImpedanceCommandPubSubType>(command);
  auto as_written = test::grow_string(fits, 64, 'c', 0);
  msg::ImpedanceCommand out;
  ASSERT_TRUE(reader.deserialize(as_written.get(), &out));
  EXPECT_EQ(out.commander_id().to_string(), std::string(64, 'c'));
  auto longer = test::grow_string(fits, 64, 'c', 8);
  msg::ImpedanceCommand out2;
  EXPECT_FALSE(reader.deserialize(longer.get(), &out2));
  EXPECT_NE(out2.commander_id().to_string(), std::string(64, 'c'));  // never the cut value
  auto with_nul = test::nul_inside(fits, 64, 'c');
  EXPECT_FALSE(reader.deserialize(with_nul.get(), &out2));
  EXPECT_EQ(GuardedCommand::rejected(), before + 2);
}

}  // namespace
}  // namespace imp::dds
