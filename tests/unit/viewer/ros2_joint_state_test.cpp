// The JointState as ROS 2 Humble serializes it: type name, field layout in classic CDR
// (little endian, alignment from after the 4-byte encapsulation header), bytes checked by hand.
#include "imp/ros2/joint_state.hpp"

#include "imp/dds/endpoints.hpp"

#include <gtest/gtest.h>

#include <cstring>

namespace {

std::vector<std::uint8_t> serialize(sensor_msgs::msg::JointState& m) {
  sensor_msgs::msg::JointStatePubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&m)());
  EXPECT_TRUE(type.serialize(&m, &payload));
  return {payload.data, payload.data + payload.length};
}

template <class T>
T at(const std::vector<std::uint8_t>& b, std::size_t offset) {
  T v;
  std::memcpy(&v, &b.at(offset), sizeof v);
  return v;
}

TEST(Ros2JointState, TypeNameIsRos2s) {
  sensor_msgs::msg::JointStatePubSubType type;
  EXPECT_STREQ(type.getName(), "sensor_msgs::msg::dds_::JointState_");
  EXPECT_STREQ(imp::ros2::joint_state_type, "sensor_msgs::msg::dds_::JointState_");
  EXPECT_STREQ(imp::ros2::joint_states_topic, "rt/joint_states");
}

TEST(Ros2JointState, StampSplitsIntoSecondsAndNanoseconds) {
  auto m = imp::ros2::joint_state({"a"}, {1}, {2}, {3}, 1700000000123456789LL);
  EXPECT_EQ(m.header().stamp().sec(), 1700000000);
  EXPECT_EQ(m.header().stamp().nanosec(), 123456789u);
  m = imp::ros2::joint_state({"a"}, {1}, {2}, {3}, -1);
  EXPECT_EQ(m.header().stamp().sec(), -1);
  EXPECT_EQ(m.header().stamp().nanosec(), 999999999u);
  EXPECT_TRUE(m.header().frame_id().size() == 0);
}

TEST(Ros2JointState, ArraysOfAnotherLengthThanTheNamesAreSentEmpty) {
  const auto m = imp::ros2::joint_state({"a", "b"}, {1, 2}, {3}, {}, 0);
  EXPECT_EQ(m.position(), (std::vector<double>{1, 2}));
  EXPECT_TRUE(m.velocity().empty());
  EXPECT_TRUE(m.effort().empty());
}

TEST(Ros2JointState, CdrLayoutIsHumbles) {
  auto m = imp::ros2::joint_state({"j2", "j3"}, {0.5, -1.25}, {0.0, 2.0}, {0.125, 3.0}, 5000000007LL);
  const auto b = serialize(m);
  // Encapsulation CDR_LE, options 0.
  ASSERT_GE(b.size(), 4u);
  EXPECT_EQ(b[0], 0x00);
  EXPECT_EQ(b[1], 0x01);
  // Offsets from the start of the payload (body = offset - 4).
  EXPECT_EQ(at<std::int32_t>(b, 4), 5);              // stamp.sec
  EXPECT_EQ(at<std::uint32_t>(b, 8), 7u);            // stamp.nanosec
  EXPECT_EQ(at<std::uint32_t>(b, 12), 1u);           // frame_id: "" = length 1 (the NUL)
  EXPECT_EQ(b[16], 0);
  EXPECT_EQ(at<std::uint32_t>(b, 20), 2u);           // name: 2 strings (body 16, aligned to 4)
  EXPECT_EQ(at<std::uint32_t>(b, 24), 3u);           // "j2\0"
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(&b[28]), 2), "j2");
  EXPECT_EQ(at<std::uint32_t>(b, 32), 3u);           // "j3\0" (body 28, aligned to 4)
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(&b[36]), 2), "j3");
  EXPECT_EQ(at<std::uint32_t>(b, 40), 2u);           // position: 2 doubles (body 36)
  EXPECT_EQ(at<double>(b, 44), 0.5);                 // body 40: 8-aligned already
  EXPECT_EQ(at<double>(b, 52), -1.25);
  EXPECT_EQ(at<std::uint32_t>(b, 60), 2u);           // velocity (body 56)
  EXPECT_EQ(at<double>(b, 68), 0.0);                 // body 60 -> padded to 64
  EXPECT_EQ(at<double>(b, 76), 2.0);
  EXPECT_EQ(at<std::uint32_t>(b, 84), 2u);           // effort (body 80)
  EXPECT_EQ(at<double>(b, 92), 0.125);               // body 84 -> 88
  EXPECT_EQ(at<double>(b, 100), 3.0);
  EXPECT_EQ(b.size(), 108u);
}

TEST(Ros2JointState, QosIsRos2sDefaultProfile) {
  using namespace eprosima::fastdds::dds;
  const auto w = imp::ros2::writer_qos();
  EXPECT_EQ(w.reliability().kind, RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(w.durability().kind, VOLATILE_DURABILITY_QOS);
  EXPECT_EQ(w.history().kind, KEEP_LAST_HISTORY_QOS);
  EXPECT_EQ(w.history().depth, 10);
  const auto r = imp::ros2::reader_qos();
  EXPECT_EQ(r.reliability().kind, RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(r.history().depth, 10);
}

}  // namespace

namespace {

// ROS 2 leaves JointState unbounded; ours bounds it (16 joints, names of 255 characters) and a
// reader refuses a rogue's sample past the bounds instead of sizing its vectors from the wire.
TEST(Ros2JointState, AReaderRefusesASamplePastTheBounds) {
  imp::dds::GuardedPubSub<sensor_msgs::msg::JointStatePubSubType> reader;
  sensor_msgs::msg::JointStatePubSubType plain;
  auto decodes = [&](const sensor_msgs::msg::JointState& m) {
    sensor_msgs::msg::JointState copy = m;
    eprosima::fastrtps::rtps::SerializedPayload_t p(plain.getSerializedSizeProvider(&copy)());
    EXPECT_TRUE(plain.serialize(&copy, &p));
    sensor_msgs::msg::JointState out;
    return reader.deserialize(&p, &out);
  };
  const std::vector<std::string> names(16, "joint");
  sensor_msgs::msg::JointState m =
      imp::ros2::joint_state(names, std::vector<double>(16, 0.1), {}, {}, 1);
  EXPECT_TRUE(decodes(m));
  m.position(std::vector<double>(17, 0.1));  // the setter does not check; the reader does
  EXPECT_FALSE(decodes(m));
  m.position({});
  m.name().emplace_back("seventeenth");
  EXPECT_FALSE(decodes(m));
}

}  // namespace
