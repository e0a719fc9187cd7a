// imp::dds::GuardedPubSub drops samples beyond the contract's bounds (contract_bounds.hpp):
// an over-long string or sequence decoded from a well-formed payload, and a payload larger
// than its type's bound before it is decoded. Both are counted.
#include "imp/dds/endpoints.hpp"

#include <imp/msg/impPubSubTypes.h>

#include <gtest/gtest.h>

#include <cstring>
#include <string>

namespace imp::dds {
namespace {

using Guarded = GuardedPubSub<msg::ServiceStatusPubSubType>;

// Serialized by the generated type support, which has no bounds: what a rogue would send.
eprosima::fastrtps::rtps::SerializedPayload_t wire(msg::ServiceStatus s) {
  msg::ServiceStatusPubSubType plain;
  eprosima::fastrtps::rtps::SerializedPayload_t p(plain.getSerializedSizeProvider(&s)());
  EXPECT_TRUE(plain.serialize(&s, &p));
  return p;
}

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
  auto long_id = wire(status(std::string(129, 'a')));
  EXPECT_FALSE(guarded.deserialize(&long_id, &out));
  auto long_host = status("w1");
  long_host.host(std::string(256, 'h'));
  auto p2 = wire(long_host);
  EXPECT_FALSE(guarded.deserialize(&p2, &out));
  auto many_writers = status("w1");
  many_writers.request_writers(std::vector<std::string>(1025, std::string(32, '0')));
  auto p3 = wire(many_writers);
  EXPECT_FALSE(guarded.deserialize(&p3, &out));
  EXPECT_EQ(Guarded::rejected(), before + 3);
}

TEST(ContractBounds, APayloadLargerThanItsTypesBoundIsDroppedBeforeDecoding) {
  Guarded guarded;
  const auto before = Guarded::rejected();
  auto s = status("w1");
  s.build_id(std::string(2u << 20, 'b'));  // 2 MiB: above ServiceStatus's 1 MiB payload bound
  auto p = wire(s);
  msg::ServiceStatus out;
  EXPECT_FALSE(guarded.deserialize(&p, &out));
  EXPECT_EQ(Guarded::rejected(), before + 1);
  EXPECT_TRUE(out.build_id().empty());  // not decoded at all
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
  msg::LogRecord log;
  log.level(std::string(33, 'l'));
  EXPECT_FALSE(within_contract(log));
  msg::Scene scene;
  scene.json(std::string((1u << 20) + 1, ' '));
  EXPECT_FALSE(within_contract(scene));
}

}  // namespace
}  // namespace imp::dds
