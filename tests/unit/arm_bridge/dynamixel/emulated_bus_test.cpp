// The emulator's servo logic without a pty or real time: error codes of DYNAMIXEL-FACTS.md §8,
// who answers what, the wire-time model, the mode-5 loop and the Bus Watchdog.
#include "imp/arm_emulator/emulated_bus.hpp"
#include "imp/dynamixel/control_table.hpp"
#include "imp/dynamixel/errors.hpp"
#include "imp/dynamixel/stream_parser.hpp"
#include "imp/physics/scene_file.hpp"

#include <gtest/gtest.h>

namespace imp::arm_emulator {
namespace {

namespace dxl = imp::dynamixel;
using dxl::Bytes;

EmulatorConfig config(int baud = 1000000, int rdt_us = 0) {
  EmulatorConfig c;
  c.scene = imp::physics::load_scene(std::string(IMP_SOURCE_DIR) + "/deploy/scenes/openmanipulator-x.json");
  c.ids = {1, 2, 3};
  c.baud = baud;
  c.return_delay_us = rdt_us;
  return c;
}

// Sends one instruction packet's bytes and returns the status packets of the replies.
std::vector<dxl::Status> send(EmulatedBus& bus, const Bytes& wire, double t, std::vector<Reply>* raw = nullptr) {
  std::vector<dxl::Status> out;
  dxl::StreamParser in;
  std::vector<dxl::Packet> packets;
  in.feed(wire.data(), wire.size(), [&](const dxl::Packet& p) { packets.push_back(p); });
  EXPECT_EQ(packets.size(), 1u);
  for (const auto& p : packets) {
    auto replies = bus.handle(p, wire.size(), t);
    for (const Reply& r : replies) {
      dxl::StreamParser host(dxl::ParserOptions{true, dxl::kMaxPacketLength});
      host.feed(r.bytes.data(), r.bytes.size(), [&](const dxl::Packet& q) { out.push_back(*dxl::as_status(q)); });
    }
    if (raw) *raw = replies;
  }
  return out;
}

Bytes le(std::int64_t v, std::size_t n) {
  Bytes b;
  dxl::put_le(b, v, n);
  return b;
}

TEST(EmulatedBus, ErrorCodesOfTheFactsSheet) {
  EmulatedBus bus(config());
  namespace e = dxl::status_error;
  auto write = [&](std::uint16_t addr, const Bytes& d) { return send(bus, dxl::make_write(1, addr, d), 0.0).at(0).error; };
  EXPECT_EQ(write(11, {5}), e::none);                       // mode 5, torque off: fine
  EXPECT_EQ(write(64, {1}), e::none);                       // torque on
  EXPECT_EQ(write(11, {0}), e::access);                     // EEPROM while torque on
  EXPECT_EQ(write(38, le(1000, 2)), e::access);
  EXPECT_EQ(write(132, le(5, 4)), e::access);               // read-only item
  EXPECT_EQ(write(66, {0}), e::access);                     // undefined address
  EXPECT_EQ(write(116, le(5, 2)), e::data_length);          // 2 bytes to a 4-byte item
  EXPECT_EQ(write(102, le(1194, 2)), e::data_range);        // beyond the item's range
  EXPECT_EQ(write(64, {0}), e::none);
  EXPECT_EQ(write(38, le(500, 2)), e::none);                // Current Limit 500
  EXPECT_EQ(write(102, le(600, 2)), e::data_limit);         // Goal Current above Current Limit
  EXPECT_EQ(write(102, le(-400, 2)), e::none);
  EXPECT_EQ(write(11, {2}), e::data_range);                 // no Operating Mode 2
  EXPECT_EQ(write(98, {128}), e::data_range);               // watchdog 1..127 only
  // A read beyond the table is refused.
  EXPECT_EQ(send(bus, dxl::make_read(1, 140, 20), 0.0).at(0).error, e::access);
}

TEST(EmulatedBus, ModeSwitchResetsGainsAndGoalCurrent) {
  EmulatedBus bus(config());
  send(bus, dxl::make_write(1, 84, le(1500, 2)), 0.0);
  send(bus, dxl::make_write(1, 80, le(300, 2)), 0.0);
  send(bus, dxl::make_write(1, 38, le(700, 2)), 0.0);
  send(bus, dxl::make_write(1, 11, {5}), 0.0);
  const auto s = send(bus, dxl::make_read(1, 80, 6), 0.0).at(0);
  EXPECT_EQ(dxl::get_u16(s.data.data()), 0);        // D back to default
  EXPECT_EQ(dxl::get_u16(s.data.data() + 4), 800);  // P back to default
  EXPECT_EQ(dxl::get_signed(send(bus, dxl::make_read(1, 102, 2), 0.0).at(0).data.data(), 2), 700);
}

TEST(EmulatedBus, WhoAnswers) {
  EmulatedBus bus(config());
  EXPECT_EQ(send(bus, dxl::make_ping(0xFE), 0.0).size(), 3u);           // broadcast ping: all
  EXPECT_EQ(send(bus, dxl::make_read(0xFE, 132, 4), 0.0).size(), 0u);   // broadcast read: none
  EXPECT_EQ(send(bus, dxl::make_write(0xFE, 65, {1}), 0.0).size(), 0u); // broadcast write: none
  EXPECT_EQ(send(bus, dxl::make_sync_write(65, 1, {{1, {0}}, {2, {0}}}), 0.0).size(), 0u);
  EXPECT_EQ(send(bus, dxl::make_read(7, 132, 4), 0.0).size(), 0u);      // no servo 7
  const auto sr = send(bus, dxl::make_sync_read(132, 4, {3, 1}), 0.0);  // in the order asked
  ASSERT_EQ(sr.size(), 2u);
  EXPECT_EQ(sr[0].id, 3);
  EXPECT_EQ(sr[1].id, 1);
  EXPECT_EQ(dxl::get_signed(sr[0].data.data(), 4), 2048);  // q = 0 rad
  // Status Return Level 0: only Ping answered; 1: Ping and Read.
  send(bus, dxl::make_write(2, 68, {0}), 0.0);
  EXPECT_EQ(send(bus, dxl::make_write(2, 65, {1}), 0.0).size(), 0u);
  EXPECT_EQ(send(bus, dxl::make_read(2, 65, 1), 0.0).size(), 0u);
  EXPECT_EQ(send(bus, dxl::make_ping(2), 0.0).size(), 1u);
  send(bus, dxl::make_write(0xFE, 68, {1}), 0.0);  // broadcast: all to level 1
  EXPECT_EQ(send(bus, dxl::make_read(2, 65, 1), 0.0).size(), 1u);
  EXPECT_EQ(send(bus, dxl::make_write(2, 65, {1}), 0.0).size(), 0u);
  // Unemulated instructions answer Instruction Error.
  send(bus, dxl::make_write(0xFE, 68, {2}), 0.0);
  EXPECT_EQ(send(bus, dxl::make_action(1), 0.0).at(0).error, dxl::status_error::instruction);
}

TEST(EmulatedBus, RepliesAreDueAfterTheirWireTimeAndReturnDelay) {
  for (int baud : {1000000, 4000000}) {
    EmulatedBus bus(config(baud, 100));
    const Bytes req = dxl::make_sync_read(126, 10, {1, 2, 3});
    std::vector<Reply> raw;
    send(bus, req, 1.0, &raw);
    ASSERT_EQ(raw.size(), 3u);
    const double byte = 10.0 / baud;
    double t = 1.0 + static_cast<double>(req.size()) * byte;
    for (const Reply& r : raw) {
      EXPECT_EQ(r.bytes.size(), 21u);  // 11 + 10 data bytes
      t += 100e-6 + 21 * byte;
      EXPECT_NEAR(r.due, t, 1e-9);
    }
    // The facts sheet's Sync Read size for N = 3, D = 10: (14 + 3) + 3 (11 + 10) = 80 bytes.
    EXPECT_EQ(req.size() + 3 * 21, 80u);
  }
}

TEST(EmulatedBus, ModeFiveHoldsAGoalAndModeZeroFollowsCurrent) {
  EmulatedBus bus(config());
  for (std::uint8_t id = 1; id <= 3; ++id) {
    send(bus, dxl::make_write(id, 11, {5}), 0.0);
    send(bus, dxl::make_write(id, 80, le(2000, 2)), 0.0);
    send(bus, dxl::make_write(id, 102, le(400, 2)), 0.0);
    send(bus, dxl::make_write(id, 116, le(dxl::units::position_to_tick(0.3), 4)), 0.0);
    send(bus, dxl::make_write(id, 64, {1}), 0.0);
  }
  bus.advance(2.0);
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_NEAR(bus.joint_position(j), 0.3, 0.06) << j;  // gravity leaves a small offset
    EXPECT_NEAR(bus.joint_velocity(j), 0.0, 0.05) << j;
  }
  // Mode 0: a constant current on the wrist turns it against its limit.
  EmulatedBus free(config());
  send(free, dxl::make_write(3, 11, {0}), 0.0);
  send(free, dxl::make_write(3, 64, {1}), 0.0);
  send(free, dxl::make_write(3, 102, le(100, 2)), 0.0);  // 0.27 A -> 0.48 N m
  free.advance(0.3);
  EXPECT_GT(free.joint_position(2), 0.2);
  const auto s = send(free, dxl::make_read(3, 126, 2), 0.3).at(0);
  EXPECT_EQ(dxl::get_signed(s.data.data(), 2), 100);  // Present Current = what drives it
}

TEST(EmulatedBus, BusWatchdogTripsLatchesAndRecovers) {
  EmulatedBus bus(config());
  send(bus, dxl::make_write(1, 11, {5}), 0.0);
  send(bus, dxl::make_write(1, 98, {5}), 0.0);  // 100 ms
  send(bus, dxl::make_write(1, 64, {1}), 0.0);
  bus.advance(0.09);
  EXPECT_FALSE(bus.servo(0).watchdog_tripped());
  bus.advance(0.2);
  EXPECT_TRUE(bus.servo(0).watchdog_tripped());
  const auto wd = send(bus, dxl::make_read(1, 98, 1), 0.2).at(0);
  EXPECT_EQ(static_cast<std::int8_t>(wd.data[0]), -1);
  EXPECT_EQ(send(bus, dxl::make_write(1, 116, le(2100, 4)), 0.2).at(0).error, dxl::status_error::data_range);
  EXPECT_EQ(send(bus, dxl::make_write(1, 98, {0}), 0.2).at(0).error, 0);
  EXPECT_EQ(send(bus, dxl::make_write(1, 116, le(2100, 4)), 0.2).at(0).error, 0);
}

TEST(EmulatedBus, HardwareErrorSetsTheAlertBitAndTorqueOffUntilReboot) {
  EmulatedBus bus(config());
  send(bus, dxl::make_write(2, 64, {1}), 0.0);
  bus.raise_hardware_error(2, dxl::hardware_error::overload);
  const auto s = send(bus, dxl::make_read(2, 64, 7), 0.0).at(0);
  EXPECT_EQ(s.error, 0x80);
  EXPECT_EQ(s.data[0], 0);     // torque off (Shutdown has the overload bit)
  EXPECT_EQ(s.data[6], 0x20);  // Hardware Error Status
  EXPECT_EQ(send(bus, dxl::make_write(2, 64, {1}), 0.0).at(0).error, 0x80 | dxl::status_error::result_fail);
  send(bus, dxl::make_reboot(2), 0.0);
  EXPECT_EQ(send(bus, dxl::make_read(2, 70, 1), 0.0).at(0).error, 0);
}

TEST(EmulatedBus, ByteFaultsAreDeterministicForASeed) {
  auto faulty = [](std::uint32_t seed) {
    EmulatorConfig c = config();
    c.faults.drop_probability = 0.05;
    c.faults.corrupt_probability = 0.05;
    c.faults.seed = seed;
    EmulatedBus bus(c);
    Bytes all;
    for (int i = 0; i < 50; ++i) {
      Bytes b = dxl::make_status(1, 0, {1, 2, 3, 4, 5, 6, 7, 8});
      bus.apply_byte_faults(b);
      all.insert(all.end(), b.begin(), b.end());
    }
    return all;
  };
  EXPECT_EQ(faulty(7), faulty(7));
  EXPECT_NE(faulty(7), faulty(8));
  EXPECT_LT(faulty(7).size(), 50u * 19u);  // 19 bytes each without faults
}

TEST(EmulatedBus, BadConfigurationsAreRefusedByName) {
  EmulatorConfig c = config();
  c.ids = {1, 2};
  EXPECT_THROW({ EmulatedBus b(c); }, std::invalid_argument);
  c = config();
  c.baud = 12345;
  EXPECT_THROW({ EmulatedBus b(c); }, std::invalid_argument);
  c = config();
  c.ids = {1, 1, 2};
  EXPECT_THROW({ EmulatedBus b(c); }, std::invalid_argument);
}

}  // namespace
}  // namespace imp::arm_emulator
