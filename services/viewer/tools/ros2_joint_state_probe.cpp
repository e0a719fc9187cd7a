// imp-ros2-probe: what a ROS 2 subscriber of /joint_states would see, checked against the live
// arm state. Two subscribers of rt/joint_states with ROS 2's default QoS (reliable, volatile,
// keep-last 10), each on its own participant:
//   typed  the JointState type generated from idl/ros2/sensor_msgs.idl, registered under
//          "sensor_msgs::msg::dds_::JointState_" (it only matches a writer of that name);
//   raw    the bytes of each sample under the same type name, decoded here by hand following
//          ROS 2 Humble's CDR layout (encapsulation CDR_LE, Header{Time{int32, uint32},
//          string}, string[], float64[] x 3), independent of the generated code.
// Every sample's names must be --names, and its positions exactly (bit for bit) the q of the
// imp/arm/state sample with the same stamp (header.stamp = time_ns); typed and raw must decode
// alike. A sample whose state never arrived counts only where a state was lost.
// Exit 0 when --count samples passed, 1 on a mismatch or when too few arrived in --duration.
#include "imp/common/version.hpp"
#include "imp/dds/domain.hpp"
#include "imp/dds/endpoints.hpp"
#include "imp/dds/topics.hpp"
#include "imp/ros2/joint_state.hpp"

#include <CLI/CLI.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <imp/msg/livePubSubTypes.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

namespace {

using eprosima::fastrtps::rtps::SerializedPayload_t;
using Bytes = std::vector<std::uint8_t>;

// A type that keeps a sample's serialized bytes as they came.
class RawJointStateType : public eprosima::fastdds::dds::TopicDataType {
 public:
  RawJointStateType() {
    setName(imp::ros2::joint_state_type);
    m_typeSize = 1u << 20;
    m_isGetKeyDefined = false;
  }
  bool serialize(void*, SerializedPayload_t*) override { return false; }
  bool deserialize(SerializedPayload_t* payload, void* data) override {
    auto* out = static_cast<Bytes*>(data);
    out->assign(payload->data, payload->data + payload->length);
    return true;
  }
  std::function<uint32_t()> getSerializedSizeProvider(void*) override {
    return [] { return 0u; };
  }
  void* createData() override { return new Bytes(); }
  void deleteData(void* data) override { delete static_cast<Bytes*>(data); }
  bool getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) override { return false; }
};

// ROS 2 Humble's JointState in classic CDR, by hand. Throws std::runtime_error naming the field.
struct Decoded {
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
  std::string frame_id;
  std::vector<std::string> name;
  std::vector<double> position, velocity, effort;
};

class CdrReader {
 public:
  explicit CdrReader(const Bytes& b) : b_(b) {
    if (b_.size() < 4 || b_[0] != 0x00 || b_[1] != 0x01) {
      throw std::runtime_error("encapsulation: expected CDR_LE (00 01), got another header");
    }
  }
  std::uint32_t u32(const char* what) {
    align(4);
    need(4, what);
    std::uint32_t v;
    std::memcpy(&v, &b_[pos_], 4);
    pos_ += 4;
    return v;
  }
  double f64(const char* what) {
    align(8);
    need(8, what);
    double v;
    std::memcpy(&v, &b_[pos_], 8);
    pos_ += 8;
    return v;
  }
  std::string str(const char* what) {
    const std::uint32_t n = u32(what);
    if (n == 0) throw std::runtime_error(std::string(what) + ": string length 0 (no terminator)");
    need(n, what);
    if (b_[pos_ + n - 1] != 0) throw std::runtime_error(std::string(what) + ": no NUL terminator");
    std::string s(reinterpret_cast<const char*>(&b_[pos_]), n - 1);
    pos_ += n;
    return s;
  }
  std::vector<double> doubles(const char* what) {
    const std::uint32_t n = u32(what);
    if (n > 4096) throw std::runtime_error(std::string(what) + ": " + std::to_string(n) + " elements");
    std::vector<double> v;
    for (std::uint32_t i = 0; i < n; ++i) v.push_back(f64(what));
    return v;
  }

 private:
  // Alignment counts from the end of the 4-byte encapsulation header.
  void align(std::size_t a) { pos_ = 4 + ((pos_ - 4 + a - 1) / a) * a; }
  void need(std::size_t n, const char* what) const {
    if (pos_ + n > b_.size()) throw std::runtime_error(std::string(what) + ": sample too short");
  }
  const Bytes& b_;
  std::size_t pos_ = 4;
};

Decoded decode(const Bytes& b) {
  CdrReader r(b);
  Decoded d;
  d.sec = static_cast<std::int32_t>(r.u32("header.stamp.sec"));
  d.nanosec = r.u32("header.stamp.nanosec");
  d.frame_id = r.str("header.frame_id");
  const std::uint32_t n = r.u32("name.length");
  if (n > 64) throw std::runtime_error("name: " + std::to_string(n) + " names");
  for (std::uint32_t i = 0; i < n; ++i) d.name.push_back(r.str("name[]"));
  d.position = r.doubles("position");
  d.velocity = r.doubles("velocity");
  d.effort = r.doubles("effort");
  return d;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ",") + x;
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"imp-ros2-probe: subscribes to rt/joint_states as a ROS 2 node would and checks "
               "it against imp/arm/state (a test helper)"};
  int domain = 0;
  std::size_t count = 50;
  double duration = 20.0;
  std::string names_arg;
  imp::dds::add_domain_option(app, domain);  // else $IMP_DOMAIN, else $ROS_DOMAIN_ID
  app.set_version_flag("--version", imp::version_line("imp-ros2-probe"));
  app.add_option("--count", count, "JointState samples to check")->capture_default_str();
  app.add_option("--duration", duration, "Give up after this many seconds")->capture_default_str();
  app.add_option("--names", names_arg, "Expected joint names, comma-separated")->required();
  CLI11_PARSE(app, argc, argv);
  std::vector<std::string> expected_names;
  {
    std::stringstream ss(names_arg);
    for (std::string n; std::getline(ss, n, ',');) expected_names.push_back(n);
  }
  using namespace eprosima::fastdds::dds;
  try {
    imp::dds::Node typed_node(imp::dds::DdsConfig{domain, {}, "imp-ros2-probe-typed"});
    imp::dds::Node raw_node(imp::dds::DdsConfig{domain, {}, "imp-ros2-probe-raw"});
    imp::dds::Reader<imp::msg::ArmStatePubSubType, imp::msg::ArmState> states(
        typed_node, imp::dds::topic::arm_state, imp::dds::TopicKind::sample);
    TypeSupport typed_type(new sensor_msgs::msg::JointStatePubSubType());
    if (typed_type.get_type_name() != imp::ros2::joint_state_type) {
      std::cerr << "imp-ros2-probe: the generated type is named '" << typed_type.get_type_name()
                << "', not '" << imp::ros2::joint_state_type << "'\n";
      return 1;
    }
    auto* typed_topic = typed_node.topic(imp::ros2::joint_states_topic, typed_type);
    DataReader* typed = typed_node.subscriber()->create_datareader(typed_topic, imp::ros2::reader_qos());
    auto* raw_topic = raw_node.topic(imp::ros2::joint_states_topic, TypeSupport(new RawJointStateType()));
    DataReader* raw = raw_node.subscriber()->create_datareader(raw_topic, imp::ros2::reader_qos());
    if (!typed || !raw) throw std::runtime_error("cannot create the rt/joint_states readers");

    // Every imp/arm/state sample by its stamp: a JointState's header.stamp is the time_ns of
    // the state it was made from, so each JointState names the one state it must equal.
    std::map<std::int64_t, std::vector<double>> state_q;
    std::uint64_t first_seq = UINT64_MAX, last_seq = 0, states_received = 0;
    struct Position {
      std::int64_t stamp_ns;
      std::vector<double> q;
    };
    std::vector<Position> pending_typed, pending_raw;
    std::vector<std::vector<double>> typed_positions, raw_positions;
    std::size_t failures = 0, checked = 0;
    auto fail = [&](const std::string& why) {
      if (failures++ < 5) std::cerr << "imp-ros2-probe: " << why << "\n";
    };
    auto stamp_ns = [](std::int32_t sec, std::uint32_t nanosec) {
      return static_cast<std::int64_t>(sec) * 1000000000 + static_cast<std::int64_t>(nanosec);
    };
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(duration);
    while (checked < count && std::chrono::steady_clock::now() < end) {
      for (const auto& s : states.take()) {
        state_q[s.time_ns()] = s.q();
        ++states_received;
        first_seq = std::min(first_seq, s.sequence_number());
        last_seq = std::max(last_seq, s.sequence_number());
      }
      SampleInfo info;
      sensor_msgs::msg::JointState js;
      while (typed->take_next_sample(&js, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        std::vector<std::string> names;
        for (const auto& n : js.name()) names.push_back(n.to_string());
        if (names != expected_names) fail("typed: names " + join(names) + ", expected " + names_arg);
        if (js.velocity().size() != js.name().size() || js.effort().size() != js.name().size()) {
          fail("typed: velocity/effort not one per joint");
        }
        if (js.header().stamp().nanosec() >= 1000000000u) fail("typed: nanosec out of range");
        pending_typed.push_back({stamp_ns(js.header().stamp().sec(), js.header().stamp().nanosec()),
                                 js.position()});
      }
      Bytes bytes;
      while (raw->take_next_sample(&bytes, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        try {
          const Decoded d = decode(bytes);
          if (d.name != expected_names) fail("raw: names " + join(d.name) + ", expected " + names_arg);
          if (!d.frame_id.empty()) fail("raw: frame_id '" + d.frame_id + "', expected empty");
          pending_raw.push_back({stamp_ns(d.sec, d.nanosec), d.position});
        } catch (const std::exception& e) {
          fail(std::string("raw: ") + e.what());
        }
      }
      // A position is checked once the state with its stamp has arrived (they travel apart):
      // then it must equal that state's q bit for bit.
      auto settle = [&](const char* reader, std::vector<Position>& pending,
                        std::vector<std::vector<double>>& done) {
        for (auto it = pending.begin(); it != pending.end();) {
          const auto state = state_q.find(it->stamp_ns);
          if (state == state_q.end()) {
            ++it;
            continue;
          }
          if (state->second != it->q) {
            fail(std::string(reader) + ": the positions stamped " + std::to_string(it->stamp_ns) +
                 " differ from the q of imp/arm/state with that time_ns");
          } else {
            done.push_back(it->q);
          }
          it = pending.erase(it);
        }
      };
      settle("typed", pending_typed, typed_positions);
      settle("raw", pending_raw, raw_positions);
      checked = std::min(typed_positions.size(), raw_positions.size());
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    // What is still pending met no imp/arm/state sample with its stamp. imp/arm/state is
    // best-effort keep-last 1, so states are lost (gaps in its sequence numbers) and its reader
    // may match the writer later or earlier than the JointState readers: a stamp outside the
    // span of the states received is not evidence, one inside it is excused only by a lost state.
    const std::uint64_t states_lost = states_received == 0 ? 0 : (last_seq - first_seq + 1) - states_received;
    auto unexplained = [&](const std::vector<Position>& pending) {
      std::size_t n = 0;
      if (state_q.empty()) return pending.size();
      for (const auto& p : pending) {
        n += p.stamp_ns > state_q.begin()->first && p.stamp_ns < state_q.rbegin()->first;
      }
      return n;
    };
    const std::size_t typed_unexplained = unexplained(pending_typed);
    const std::size_t raw_unexplained = unexplained(pending_raw);
    if (typed_unexplained > states_lost || raw_unexplained > states_lost) {
      fail(std::to_string(typed_unexplained) + " typed and " + std::to_string(raw_unexplained) +
           " raw samples carry a stamp between imp/arm/state samples received, but only " +
           std::to_string(states_lost) + " states were lost");
    }
    // The two readers match the writer at slightly different times, so their first samples may
    // differ; past that they get the same samples (reliable): the sets must overlap but for a few.
    const std::size_t allowed = std::max<std::size_t>(10, checked / 10);
    const std::set<std::vector<double>> typed_set(typed_positions.begin(), typed_positions.end());
    std::size_t common = 0;
    for (const auto& p : raw_positions) common += typed_set.count(p);
    const std::size_t smaller = std::min(typed_positions.size(), raw_positions.size());
    if (common + allowed < smaller) {
      fail("typed and raw readers share only " + std::to_string(common) + " of " +
           std::to_string(smaller) + " positions");
    }
    std::set<std::vector<double>> distinct_q;
    for (const auto& [stamp, q] : state_q) distinct_q.insert(q);
    std::cout << "imp-ros2-probe: " << typed_positions.size() << " typed and " << raw_positions.size()
              << " raw JointState samples equal to the imp/arm/state of their stamp ("
              << states_received << " states received, " << states_lost << " lost, "
              << distinct_q.size() << " distinct), " << failures << " problems\n";
    if (failures > 0) return 1;
    if (checked < count) {
      std::cerr << "imp-ros2-probe: only " << checked << " of " << count << " samples in " << duration << " s\n";
      return 1;
    }
    typed_node.subscriber()->delete_datareader(typed);
    raw_node.subscriber()->delete_datareader(raw);
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "imp-ros2-probe: " << e.what() << "\n";
    return 1;
  }
}
