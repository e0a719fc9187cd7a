// The content filter on a message's leading string (imp::dds::LeadingStringFilter): what it
// reads from serialized samples, which remote filters its factory accepts, and a real Fast DDS
// reader on a filtered topic that gets only its own samples.
#include "imp/dds/endpoints.hpp"
#include "imp/dds/leading_string_filter.hpp"
#include "imp/dds/topics.hpp"

#include "imp/msg/impPubSubTypes.h"
#include "imp_test_support.hpp"
#include "wire_payload.hpp"

#include <fastdds/dds/core/StackAllocatedSequence.hpp>

#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

namespace imp::dds {
namespace {

using Payload = eprosima::fastrtps::rtps::SerializedPayload_t;
using eprosima::fastdds::dds::IContentFilter;
using eprosima::fastrtps::types::ReturnCode_t;

Payload request_for(const std::string& worker) {
  msg::EpisodeRequest r;
  r.worker_id(worker);
  r.learner_id("learner-1");
  r.batch(7);
  return test::wire<msg::EpisodeRequestPubSubType>(r);
}

bool matches(const Payload& p, const std::string& value) {
  return leading_string_matches(p.data, p.length, value);
}

TEST(LeadingStringFilter, ReadsTheLeadingIdOfARequestAndAResult) {
  EXPECT_TRUE(matches(request_for("w1"), "w1"));
  EXPECT_FALSE(matches(request_for("w1"), "w2"));
  // A prefix is not a match, nor the other way round.
  EXPECT_FALSE(matches(request_for("w10"), "w1"));
  EXPECT_FALSE(matches(request_for("w1"), "w10"));
  msg::EpisodeResult r;
  r.learner_id("learner-a");
  r.worker_id("learner-b");  // the other string must not be read
  const Payload p = test::wire<msg::EpisodeResultPubSubType>(r);
  EXPECT_TRUE(matches(p, "learner-a"));
  EXPECT_FALSE(matches(p, "learner-b"));
}

TEST(LeadingStringFilter, ReadsBigEndianCdrToo) {
  Payload p = request_for("w1");
  ASSERT_EQ(p.data[1], 1);  // this machine writes little-endian
  p.data[1] = 0;
  std::swap(p.data[4], p.data[7]);
  std::swap(p.data[5], p.data[6]);
  EXPECT_TRUE(matches(p, "w1"));
  EXPECT_FALSE(matches(p, "w2"));
}

TEST(LeadingStringFilter, LeavesWhatItCannotReadToTheReader) {
  // Short, another encapsulation, a length past the end, a zero length: passed on, for the
  // reader's decoder and gate to refuse (a filter that dropped them would hide them uncounted).
  Payload p = request_for("w1");
  EXPECT_TRUE(leading_string_matches(p.data, 7, "w2"));
  EXPECT_TRUE(leading_string_matches(nullptr, 0, "w2"));
  Payload other = request_for("w1");
  other.data[1] = 3;  // PL_CDR_LE
  EXPECT_TRUE(matches(other, "w2"));
  Payload past = request_for("w1");
  past.data[4] = 0xFF;
  past.data[5] = 0xFF;
  EXPECT_TRUE(matches(past, "w2"));
  Payload zero = request_for("w1");
  std::fill(zero.data + 4, zero.data + 8, 0);
  EXPECT_TRUE(matches(zero, "w2"));
}

class Parameters {
 public:
  explicit Parameters(std::vector<const char*> values) {
    seq_.length(static_cast<eprosima::fastdds::dds::LoanableCollection::size_type>(values.size()));
    for (std::size_t i = 0; i < values.size(); ++i) {
      seq_[static_cast<eprosima::fastdds::dds::LoanableCollection::size_type>(i)] = values[i];
    }
  }
  const eprosima::fastdds::dds::IContentFilterFactory::ParameterSeq& seq() const { return seq_; }

 private:
  eprosima::fastdds::dds::StackAllocatedSequence<const char*, 4> seq_;
};

TEST(LeadingStringFilterFactory, AcceptsOnlyTheContractsLeadingIdsWithOneBoundedValue) {
  LeadingStringFilterFactory factory;
  auto make = [&](const char* cls, const char* type, const char* expr, std::vector<const char*> values,
                  IContentFilter*& out) {
    Parameters params(std::move(values));
    return factory.create_content_filter(cls, type, nullptr, expr, params.seq(), out);
  };
  IContentFilter* f = nullptr;
  ASSERT_EQ(make(leading_string_filter_class, "imp::msg::EpisodeRequest", "worker_id", {"w1"}, f),
            ReturnCode_t::RETCODE_OK);
  ASSERT_NE(f, nullptr);
  EXPECT_TRUE(f->evaluate(request_for("w1"), {}, {}));
  EXPECT_FALSE(f->evaluate(request_for("w2"), {}, {}));
  // A parameter update (no expression) replaces the value.
  {
    Parameters params({"w2"});
    ASSERT_EQ(factory.create_content_filter(leading_string_filter_class, "imp::msg::EpisodeRequest",
                                            nullptr, nullptr, params.seq(), f),
              ReturnCode_t::RETCODE_OK);
    EXPECT_TRUE(f->evaluate(request_for("w2"), {}, {}));
    EXPECT_FALSE(f->evaluate(request_for("w1"), {}, {}));
  }
  EXPECT_EQ(factory.delete_content_filter(leading_string_filter_class, f), ReturnCode_t::RETCODE_OK);

  // What a remote reader may announce that the factory refuses (the writer then sends it all).
  const std::string long_value(129, 'x');
  struct Case {
    const char* cls;
    const char* type;
    const char* expr;
    std::vector<const char*> values;
  };
  const std::vector<Case> refused = {
      {"DDSSQL", "imp::msg::EpisodeRequest", "worker_id", {"w1"}},
      {leading_string_filter_class, "imp::msg::ServiceStatus", "service_id", {"w1"}},
      {leading_string_filter_class, "imp::msg::EpisodeRequest", "learner_id", {"w1"}},
      {leading_string_filter_class, "imp::msg::EpisodeResult", "worker_id", {"w1"}},
      {leading_string_filter_class, "imp::msg::EpisodeRequest", "worker_id", {}},
      {leading_string_filter_class, "imp::msg::EpisodeRequest", "worker_id", {"w1", "w2"}},
      {leading_string_filter_class, "imp::msg::EpisodeRequest", "worker_id", {""}},
      {leading_string_filter_class, "imp::msg::EpisodeRequest", "worker_id", {long_value.c_str()}},
      {leading_string_filter_class, "imp::msg::EpisodeRequest", nullptr, {"w1"}},  // no instance
      {leading_string_filter_class, nullptr, "worker_id", {"w1"}},
  };
  for (const Case& c : refused) {
    IContentFilter* none = nullptr;
    EXPECT_EQ(make(c.cls, c.type, c.expr, c.values, none), ReturnCode_t::RETCODE_BAD_PARAMETER)
        << (c.type ? c.type : "(null)") << " " << (c.expr ? c.expr : "(null)");
    EXPECT_EQ(none, nullptr);
  }
}

TEST(LeadingStringFilterDds, AFilteredReaderGetsOnlyItsOwnSamples) {
  DdsConfig config;
  config.domain = 41;
  config.name = "filter-writer";
  Node writer_node(config);
  config.name = "filter-reader";
  Node reader_node(config);
  using RequestReader = Reader<msg::EpisodeRequestPubSubType, msg::EpisodeRequest>;
  RequestReader mine(reader_node, topic::episode_request, TopicKind::stream, FieldFilter{"worker_id", "w1"});
  RequestReader all(reader_node, topic::episode_request, TopicKind::stream);
  EXPECT_TRUE(mine.filtered());
  // A member other than the type's leading one is refused: that reader reads the whole topic.
  RequestReader wrong(reader_node, topic::episode_request, TopicKind::stream,
                      FieldFilter{"learner_id", "learner-1"});
  EXPECT_FALSE(wrong.filtered());
  Writer<msg::EpisodeRequestPubSubType, msg::EpisodeRequest> writer(writer_node, topic::episode_request,
                                                                     TopicKind::stream);
  test::wait_until([&] { return writer.matched() >= 3 && mine.matched() >= 1; });
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  ASSERT_GE(writer.matched(), 3);
  for (const char* w : {"w2", "w1", "w10", "w1"}) {
    msg::EpisodeRequest r;
    r.worker_id(w);
    r.learner_id("learner-1");
    ASSERT_TRUE(writer.write(r));
  }
  writer.wait_acknowledged(std::chrono::milliseconds(5000));
  std::vector<msg::EpisodeRequest> got, every, unfiltered;
  while ((every.size() < 4 || unfiltered.size() < 4) && std::chrono::steady_clock::now() < until) {
    for (auto& s : mine.wait_take(std::chrono::milliseconds(20))) got.push_back(std::move(s));
    for (auto& s : all.wait_take(std::chrono::milliseconds(20))) every.push_back(std::move(s));
    for (auto& s : wrong.wait_take(std::chrono::milliseconds(0))) unfiltered.push_back(std::move(s));
  }
  for (auto& s : mine.wait_take(std::chrono::milliseconds(200))) got.push_back(std::move(s));
  EXPECT_EQ(every.size(), 4u);
  EXPECT_EQ(unfiltered.size(), 4u);
  ASSERT_EQ(got.size(), 2u);
  for (const auto& s : got) EXPECT_EQ(s.worker_id(), "w1");
}

}  // namespace
}  // namespace imp::dds
