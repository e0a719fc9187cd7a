// Every exact packet of DYNAMIXEL-FACTS.md §1.4, §2.2 and §2.3, both directions: the builders
// produce the bytes, and the parser turns the bytes back into the same fields.
#include "imp/dynamixel/crc16.hpp"
#include "imp/dynamixel/errors.hpp"
#include "imp/dynamixel/packet.hpp"
#include "imp/dynamixel/stream_parser.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <sstream>

namespace imp::dynamixel {
namespace {

Bytes hex(const std::string& text) {
  Bytes out;
  std::istringstream in(text);
  std::string tok;
  while (in >> tok) out.push_back(static_cast<std::uint8_t>(std::stoul(tok, nullptr, 16)));
  return out;
}

std::string to_hex(const Bytes& b) {
  std::string s;
  char buf[4];
  for (std::size_t i = 0; i < b.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%02X", b[i]);
    s += (i ? " " : "") + std::string(buf);
  }
  return s;
}

Bytes u32(std::uint32_t v) {
  Bytes b;
  put_u32(b, v);
  return b;
}
Bytes u16(std::uint16_t v) {
  Bytes b;
  put_u16(b, v);
  return b;
}

// Parses exactly one packet from the bytes (and nothing bad).
Packet parse_one(const Bytes& bytes, bool status_only) {
  StreamParser parser(ParserOptions{status_only, kMaxPacketLength});
  std::vector<Packet> got;
  parser.feed(bytes.data(), bytes.size(), [&](const Packet& p) { got.push_back(p); });
  EXPECT_EQ(got.size(), 1u) << to_hex(bytes);
  EXPECT_EQ(parser.stats().bad_total(), 0u);
  EXPECT_EQ(parser.buffered(), 0u);
  return got.empty() ? Packet{} : got.front();
}

struct Example {
  const char* name;
  Bytes built;       // what our builder makes from the fields
  const char* wire;  // the facts sheet's bytes
  Packet fields;     // what the parser must give back
};

std::vector<Example> instruction_examples() {
  using namespace instruction;
  return {
      {"Ping ID 1", make_ping(1), "FF FF FD 00 01 03 00 01 19 4E", {1, ping, {}}},
      {"Ping broadcast", make_ping(0xFE), "FF FF FD 00 FE 03 00 01 31 42", {0xFE, ping, {}}},
      {"Read ID 1 Present Position", make_read(1, 132, 4), "FF FF FD 00 01 07 00 02 84 00 04 00 1D 15",
       {1, read, {0x84, 0, 4, 0}}},
      {"Write ID 1 Goal Position 512", make_write(1, 116, u32(512)),
       "FF FF FD 00 01 09 00 03 74 00 00 02 00 00 CA 89", {1, write, {0x74, 0, 0, 2, 0, 0}}},
      {"Reg Write ID 1 Goal Velocity 200", make_reg_write(1, 104, u32(200)),
       "FF FF FD 00 01 09 00 04 68 00 C8 00 00 00 AE 8E", {1, reg_write, {0x68, 0, 0xC8, 0, 0, 0}}},
      {"Action ID 1", make_action(1), "FF FF FD 00 01 03 00 05 02 CE", {1, action, {}}},
      {"Factory Reset ID 1 option 1", make_factory_reset(1, 1), "FF FF FD 00 01 04 00 06 01 A1 E6",
       {1, factory_reset, {1}}},
      {"Reboot ID 1", make_reboot(1), "FF FF FD 00 01 03 00 08 2F 4E", {1, reboot, {}}},
      {"Clear ID 1", make_clear_multi_turn(1), "FF FF FD 00 01 08 00 10 01 44 58 4C 22 B1 DC",
       {1, clear, {0x01, 0x44, 0x58, 0x4C, 0x22}}},
      {"Sync Read 132 x4 IDs 1,2", make_sync_read(132, 4, {1, 2}),
       "FF FF FD 00 FE 09 00 82 84 00 04 00 01 02 CE FA", {0xFE, sync_read, {0x84, 0, 4, 0, 1, 2}}},
      {"Sync Write 116 x4 ID1=150 ID2=170", make_sync_write(116, 4, {{1, u32(150)}, {2, u32(170)}}),
       "FF FF FD 00 FE 11 00 83 74 00 04 00 01 96 00 00 00 02 AA 00 00 00 82 87",
       {0xFE, sync_write, {0x74, 0, 4, 0, 1, 0x96, 0, 0, 0, 2, 0xAA, 0, 0, 0}}},
      {"Bulk Read", make_bulk_read({{1, 144, 2}, {2, 146, 1}}),
       "FF FF FD 00 FE 0D 00 92 01 90 00 02 00 02 92 00 01 00 1A 05",
       {0xFE, bulk_read, {1, 0x90, 0, 2, 0, 2, 0x92, 0, 1, 0}}},
      {"Bulk Write", make_bulk_write({{1, 32, u16(160)}, {2, 31, {80}}}),
       "FF FF FD 00 FE 10 00 93 01 20 00 02 00 A0 00 02 1F 00 01 00 50 B7 68",
       {0xFE, bulk_write, {1, 0x20, 0, 2, 0, 0xA0, 0, 2, 0x1F, 0, 1, 0, 0x50}}},
      // §1.4 worked stuffing example: the data FF FF FD 00 gets an extra FD, Length 0x0A.
      {"Write with stuffing", make_write(1, 116, {0xFF, 0xFF, 0xFD, 0x00}),
       "FF FF FD 00 01 0A 00 03 74 00 FF FF FD FD 00 21 E7", {1, write, {0x74, 0, 0xFF, 0xFF, 0xFD, 0}}},
      // §2.3 extras.
      {"Torque Enable 1", make_write(1, 64, {1}), "FF FF FD 00 01 06 00 03 40 00 01 DB 66", {1, write, {0x40, 0, 1}}},
      {"Torque Enable 0", make_write(1, 64, {0}), "FF FF FD 00 01 06 00 03 40 00 00 DE E6", {1, write, {0x40, 0, 0}}},
      {"Operating Mode 5", make_write(1, 11, {5}), "FF FF FD 00 01 06 00 03 0B 00 05 5C E3", {1, write, {0x0B, 0, 5}}},
      {"Position P Gain 800", make_write(1, 84, u16(800)), "FF FF FD 00 01 07 00 03 54 00 20 03 48 0D",
       {1, write, {0x54, 0, 0x20, 0x03}}},
      {"Current Limit 1193", make_write(1, 38, u16(1193)), "FF FF FD 00 01 07 00 03 26 00 A9 04 44 D3",
       {1, write, {0x26, 0, 0xA9, 0x04}}},
      {"Goal Current 300", make_write(1, 102, u16(300)), "FF FF FD 00 01 07 00 03 66 00 2C 01 4E CD",
       {1, write, {0x66, 0, 0x2C, 0x01}}},
      {"Bus Watchdog 50", make_write(1, 98, {50}), "FF FF FD 00 01 06 00 03 62 00 32 D9 64", {1, write, {0x62, 0, 0x32}}},
      {"Read Hardware Error Status", make_read(1, 70, 1), "FF FF FD 00 01 07 00 02 46 00 01 00 3C A3",
       {1, read, {0x46, 0, 1, 0}}},
      {"Sync Write gains 80..85",
       make_sync_write(80, 6, {{1, {0, 0, 0, 0, 0x20, 0x03}}, {2, {0x64, 0, 0x0A, 0, 0x80, 0x02}}}),
       "FF FF FD 00 FE 15 00 83 50 00 06 00 01 00 00 00 00 20 03 02 64 00 0A 00 80 02 5B DC",
       {0xFE, sync_write, {0x50, 0, 6, 0, 1, 0, 0, 0, 0, 0x20, 0x03, 2, 0x64, 0, 0x0A, 0, 0x80, 0x02}}},
      {"Sync Read 126..135 IDs 1-4", make_sync_read(126, 10, {1, 2, 3, 4}),
       "FF FF FD 00 FE 0B 00 82 7E 00 0A 00 01 02 03 04 02 4C", {0xFE, sync_read, {0x7E, 0, 0x0A, 0, 1, 2, 3, 4}}},
      {"Sync Write Goal Position x3",
       make_sync_write(116, 4, {{1, u32(2048)}, {2, u32(1024)}, {3, u32(3072)}}),
       "FF FF FD 00 FE 16 00 83 74 00 04 00 01 00 08 00 00 02 00 04 00 00 03 00 0C 00 00 03 0B",
       {0xFE, sync_write, {0x74, 0, 4, 0, 1, 0, 8, 0, 0, 2, 0, 4, 0, 0, 3, 0, 0x0C, 0, 0}}},
  };
}

std::vector<Example> status_examples() {
  using namespace instruction;
  return {
      {"Ping ID 1 status (XM430-W210)", make_ping_status(1, 1030, 38), "FF FF FD 00 01 07 00 55 00 06 04 26 65 5D",
       {1, status, {0, 0x06, 0x04, 0x26}}},
      {"Ping broadcast status from ID 2", make_ping_status(2, 1030, 38), "FF FF FD 00 02 07 00 55 00 06 04 26 6F 6D",
       {2, status, {0, 0x06, 0x04, 0x26}}},
      {"Read status 166", make_status(1, 0, u32(166)), "FF FF FD 00 01 08 00 55 00 A6 00 00 00 8C C0",
       {1, status, {0, 0xA6, 0, 0, 0}}},
      {"Write status", make_status(1, 0), "FF FF FD 00 01 04 00 55 00 A1 0C", {1, status, {0}}},
      {"Sync Read ID 2 status 2079", make_status(2, 0, u32(2079)), "FF FF FD 00 02 08 00 55 00 1F 08 00 00 BA BE",
       {2, status, {0, 0x1F, 0x08, 0, 0}}},
      {"Bulk Read ID 1 voltage 119", make_status(1, 0, u16(119)), "FF FF FD 00 01 06 00 55 00 77 00 C3 69",
       {1, status, {0, 0x77, 0}}},
      {"Bulk Read ID 2 temperature 36", make_status(2, 0, {36}), "FF FF FD 00 02 05 00 55 00 24 8B A9",
       {2, status, {0, 0x24}}},
      {"Status 2048", make_status(1, 0, u32(2048)), "FF FF FD 00 01 08 00 55 00 00 08 00 00 1C 38",
       {1, status, {0, 0, 8, 0, 0}}},
      {"Status alert", make_status(1, 0x80), "FF FF FD 00 01 04 00 55 80 A2 8F", {1, status, {0x80}}},
      {"Status access error", make_status(1, 0x07), "FF FF FD 00 01 04 00 55 07 B0 8C", {1, status, {0x07}}},
      {"Status data range error", make_status(1, 0x04), "FF FF FD 00 01 04 00 55 04 BA 8C", {1, status, {0x04}}},
      {"Ping status XM430-W350", make_ping_status(1, 1020, 48), "FF FF FD 00 01 07 00 55 00 FC 03 30 59 43",
       {1, status, {0, 0xFC, 0x03, 0x30}}},
  };
}

TEST(Crc16, CheckValueAndBitwiseForm) {
  const std::string check = "123456789";
  EXPECT_EQ(crc16(reinterpret_cast<const std::uint8_t*>(check.data()), check.size()), 0xFEE8);
  // The table form equals the bitwise form of the facts sheet on every single byte and a run.
  auto bitwise = [](const Bytes& bytes) {
    unsigned crc = 0;
    for (std::uint8_t b : bytes) {
      crc ^= static_cast<unsigned>(b) << 8;
      for (int i = 0; i < 8; ++i) crc = (crc & 0x8000u) ? ((crc << 1) ^ 0x8005u) & 0xFFFFu : (crc << 1) & 0xFFFFu;
    }
    return static_cast<std::uint16_t>(crc);
  };
  Bytes all;
  for (int i = 0; i < 256; ++i) {
    const Bytes one{static_cast<std::uint8_t>(i)};
    EXPECT_EQ(crc16(one.data(), 1), bitwise(one)) << i;
    all.push_back(static_cast<std::uint8_t>(i));
  }
  EXPECT_EQ(crc16(all.data(), all.size()), bitwise(all));
}

TEST(CodecPackets, InstructionPacketsByteForByte) {
  for (const Example& e : instruction_examples()) {
    SCOPED_TRACE(e.name);
    EXPECT_EQ(to_hex(e.built), e.wire);
    EXPECT_EQ(to_hex(encode(e.fields)), e.wire);
    const Packet back = parse_one(hex(e.wire), /*status_only=*/false);
    EXPECT_EQ(back.id, e.fields.id);
    EXPECT_EQ(back.instruction, e.fields.instruction);
    EXPECT_EQ(to_hex(back.params), to_hex(e.fields.params));
  }
}

TEST(CodecPackets, StatusPacketsByteForByte) {
  for (const Example& e : status_examples()) {
    SCOPED_TRACE(e.name);
    EXPECT_EQ(to_hex(e.built), e.wire);
    const Packet back = parse_one(hex(e.wire), /*status_only=*/true);
    EXPECT_EQ(back, e.fields);
  }
}

TEST(CodecPackets, StatusFieldsAndPingInfo) {
  const Packet p = parse_one(hex("FF FF FD 00 01 07 00 55 00 FC 03 30 59 43"), true);
  const auto s = as_status(p);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->id, 1);
  EXPECT_EQ(s->error, 0);
  const auto info = as_ping_info(*s);
  ASSERT_TRUE(info);
  EXPECT_EQ(info->model_number, 1020);
  EXPECT_EQ(info->firmware, 48);
  const auto read = as_status(parse_one(hex("FF FF FD 00 02 08 00 55 00 1F 08 00 00 BA BE"), true));
  ASSERT_TRUE(read);
  EXPECT_EQ(get_signed(read->data.data(), 4), 2079);
  EXPECT_FALSE(as_status(Packet{1, instruction::ping, {}}));
}

TEST(CodecPackets, DecodersOfInstructionParameters) {
  const auto sr = decode_sync_read(parse_one(hex("FF FF FD 00 FE 0B 00 82 7E 00 0A 00 01 02 03 04 02 4C"), false).params);
  ASSERT_TRUE(sr);
  EXPECT_EQ(sr->address, 126);
  EXPECT_EQ(sr->length, 10);
  EXPECT_EQ(sr->ids, (std::vector<std::uint8_t>{1, 2, 3, 4}));
  const auto sw = decode_sync_write(
      parse_one(hex("FF FF FD 00 FE 11 00 83 74 00 04 00 01 96 00 00 00 02 AA 00 00 00 82 87"), false).params);
  ASSERT_TRUE(sw);
  EXPECT_EQ(sw->address, 116);
  ASSERT_EQ(sw->entries.size(), 2u);
  EXPECT_EQ(sw->entries[1].id, 2);
  EXPECT_EQ(get_u32(sw->entries[1].data.data()), 170u);
  const auto w = decode_write(parse_one(hex("FF FF FD 00 01 0A 00 03 74 00 FF FF FD FD 00 21 E7"), false).params);
  ASSERT_TRUE(w);
  EXPECT_EQ(w->address, 116);
  EXPECT_EQ(w->data, (Bytes{0xFF, 0xFF, 0xFD, 0x00}));
  const auto r = decode_read(Bytes{0x46, 0, 1, 0});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->address, 70);
  EXPECT_EQ(r->length, 1);
  // Wrong sizes are refused, not guessed.
  EXPECT_FALSE(decode_read(Bytes{1, 2, 3}));
  EXPECT_FALSE(decode_write(Bytes{1, 2}));
  EXPECT_FALSE(decode_sync_write(Bytes{0x74, 0, 4, 0, 1, 2, 3}));  // 3 bytes is not 1 + 4
  EXPECT_FALSE(decode_sync_write(Bytes{0x74, 0, 0, 0, 1}));        // zero length
  EXPECT_FALSE(decode_sync_read(Bytes{0x74, 0, 4, 0}));            // no ids
}

TEST(CodecErrors, StatusErrorNames) {
  EXPECT_EQ(status_error_to_string(0), "no error");
  EXPECT_EQ(status_error_to_string(0x01), "Result Fail");
  EXPECT_EQ(status_error_to_string(0x02), "Instruction Error");
  EXPECT_EQ(status_error_to_string(0x03), "CRC Error");
  EXPECT_EQ(status_error_to_string(0x04), "Data Range Error");
  EXPECT_EQ(status_error_to_string(0x05), "Data Length Error");
  EXPECT_EQ(status_error_to_string(0x06), "Data Limit Error");
  EXPECT_EQ(status_error_to_string(0x07), "Access Error");
  EXPECT_EQ(status_error_to_string(0x80), "Alert (hardware error)");
  EXPECT_EQ(status_error_to_string(0x87), "Alert (hardware error) + Access Error");
  EXPECT_EQ(status_error_to_string(0x0B), "unknown error 0x0b");
}

TEST(CodecErrors, HardwareErrorNames) {
  EXPECT_EQ(hardware_error_to_string(0), "none");
  EXPECT_EQ(hardware_error_to_string(0x20), "Overload Error");
  EXPECT_EQ(hardware_error_to_string(0x34), "Overheating Error, Electrical Shock Error, Overload Error");
  EXPECT_EQ(hardware_error_to_string(0x01), "Input Voltage Error");
  EXPECT_EQ(hardware_error_to_string(0x08), "Motor Encoder Error");
  EXPECT_EQ(hardware_error_to_string(0x42), "unused bits 0x42");
}

}  // namespace
}  // namespace imp::dynamixel
