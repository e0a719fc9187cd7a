// A Writer made with track_matches knows which participants' readers it has matched: the
// learner's half of the worker handshake (a worker listing our request writer is not enough;
// our writer sends nothing to a reader it has not matched itself). Real Fast DDS participants.
#include "imp/dds/endpoints.hpp"
#include "imp/dds/security.hpp"
#include "imp/dds/topics.hpp"
#include "imp/msg/impPubSubTypes.h"
#include "imp_test_support.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <string>

namespace imp::dds {
namespace {

using test::wait_until;

TEST(WriterMatches, ATrackingWriterKnowsTheParticipantsWhoseReadersItMatched) {
  DdsConfig config;
  config.domain = 49;
  config.name = "matches-writer";
  Node writer_node(config);
  config.name = "matches-reader";
  Node reader_node(config);
  config.name = "matches-bystander";
  Node bystander(config);
  const std::string reader_prefix = prefix_hex(reader_node.participant()->guid().guidPrefix);
  const std::string bystander_prefix = prefix_hex(bystander.participant()->guid().guidPrefix);
  ASSERT_EQ(reader_prefix.size(), 24u);

  Writer<msg::EpisodeRequestPubSubType, msg::EpisodeRequest> writer(
      writer_node, topic::episode_request, TopicKind::stream, /*track_matches=*/true);
  EXPECT_FALSE(writer.matched_participant(reader_prefix));
  auto reader = std::make_unique<Reader<msg::EpisodeRequestPubSubType, msg::EpisodeRequest>>(
      reader_node, topic::episode_request, TopicKind::stream);
  ASSERT_TRUE(wait_until([&] { return writer.matched_participant(reader_prefix); }));
  // A participant without a reader on the topic is not matched, though it is discovered.
  EXPECT_FALSE(writer.matched_participant(bystander_prefix));
  EXPECT_FALSE(writer.matched_participant(reader_prefix.substr(0, 23) + "x"));
  reader.reset();
  EXPECT_TRUE(wait_until([&] { return !writer.matched_participant(reader_prefix); }))
      << "a reader deleted is unmatched";
}

}  // namespace
}  // namespace imp::dds
