#pragma once
// Protocol 2.0 packets (DYNAMIXEL-FACTS.md §1, §3): the pure codec, no I/O.
//
// Wire layout: FF FF FD 00 | ID | LEN_L LEN_H | INST | params (stuffed) | CRC_L CRC_H, where
// Length = stuffed instruction + params + 2 and the CRC covers everything before it, stuffing
// included. A status packet is the same with INST = 0x55 and params[0] = the error byte.
//
// Stuffing: every FF FF FD in the instruction+params field gets an extra FD. This encoder stuffs
// every packet; the SDK skips packets with fewer than 5 parameters, which only differs for a
// short packet whose parameters contain FF FF FD (none of the builders here makes one).

#include "imp/dynamixel/bytes.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace imp::dynamixel {

constexpr std::uint8_t kBroadcastId = 0xFE;
constexpr std::uint8_t kMaxId = 0xFC;                 // 252
constexpr std::size_t kMaxPacketLength = 1024;        // largest Length field (RXPACKET_MAX_LEN)
constexpr std::size_t kHeaderSize = 7;                // FF FF FD 00 ID LEN_L LEN_H
constexpr std::size_t kStatusMinSize = 11;            // a status packet without data

namespace instruction {
constexpr std::uint8_t ping = 0x01;
constexpr std::uint8_t read = 0x02;
constexpr std::uint8_t write = 0x03;
constexpr std::uint8_t reg_write = 0x04;
constexpr std::uint8_t action = 0x05;
constexpr std::uint8_t factory_reset = 0x06;
constexpr std::uint8_t reboot = 0x08;
constexpr std::uint8_t clear = 0x10;
constexpr std::uint8_t status = 0x55;
constexpr std::uint8_t sync_read = 0x82;
constexpr std::uint8_t sync_write = 0x83;
constexpr std::uint8_t bulk_read = 0x92;
constexpr std::uint8_t bulk_write = 0x93;
}  // namespace instruction

/// Name of an instruction code ("Sync Read"), or "unknown 0x.." .
std::string instruction_name(std::uint8_t code);

/// A decoded packet, either direction: params are unstuffed. For a status packet
/// (instruction 0x55) params[0] is the error byte and the rest is the data.
struct Packet {
  std::uint8_t id = 0;
  std::uint8_t instruction = 0;
  Bytes params;
  bool operator==(const Packet& o) const {
    return id == o.id && instruction == o.instruction && params == o.params;
  }
};

/// Stuffing of the instruction+params field (§1.4) and its inverse.
Bytes stuff(const Bytes& field);
Bytes unstuff(const Bytes& field);

/// The whole packet on the wire: header, stuffing, Length, CRC.
Bytes encode(const Packet& packet);
Bytes encode(std::uint8_t id, std::uint8_t instruction, const Bytes& params);

// ---- Instruction packets (host to servo) ----
Bytes make_ping(std::uint8_t id);
Bytes make_read(std::uint8_t id, std::uint16_t address, std::uint16_t length);
Bytes make_write(std::uint8_t id, std::uint16_t address, const Bytes& data);
Bytes make_reg_write(std::uint8_t id, std::uint16_t address, const Bytes& data);
Bytes make_action(std::uint8_t id);
Bytes make_factory_reset(std::uint8_t id, std::uint8_t option);
Bytes make_reboot(std::uint8_t id);
Bytes make_clear_multi_turn(std::uint8_t id);
Bytes make_sync_read(std::uint16_t address, std::uint16_t length, const std::vector<std::uint8_t>& ids);

struct SyncWriteEntry {
  std::uint8_t id = 0;
  Bytes data;  // exactly the Sync Write's length
};
Bytes make_sync_write(std::uint16_t address, std::uint16_t length,
                      const std::vector<SyncWriteEntry>& entries);

struct BulkReadEntry {
  std::uint8_t id = 0;
  std::uint16_t address = 0;
  std::uint16_t length = 0;
};
Bytes make_bulk_read(const std::vector<BulkReadEntry>& entries);
struct BulkWriteEntry {
  std::uint8_t id = 0;
  std::uint16_t address = 0;
  Bytes data;
};
Bytes make_bulk_write(const std::vector<BulkWriteEntry>& entries);

// ---- Status packets (servo to host) ----
Bytes make_status(std::uint8_t id, std::uint8_t error, const Bytes& data = {});
Bytes make_ping_status(std::uint8_t id, std::uint16_t model_number, std::uint8_t firmware);

/// A status packet's fields; nullopt when the packet is not a status packet.
struct Status {
  std::uint8_t id = 0;
  std::uint8_t error = 0;  // alert bit 0x80 | error number (errors.hpp)
  Bytes data;
};
std::optional<Status> as_status(const Packet& packet);

struct PingInfo {
  std::uint16_t model_number = 0;
  std::uint8_t firmware = 0;
};
/// The model and firmware of a Ping reply; nullopt when the data is not 3 bytes.
std::optional<PingInfo> as_ping_info(const Status& status);

// ---- Decoders of instruction parameters (what a servo or the emulator reads) ----
// Each returns nullopt when the parameters have the wrong size for the instruction.
struct ReadRequest {
  std::uint16_t address = 0;
  std::uint16_t length = 0;
};
std::optional<ReadRequest> decode_read(const Bytes& params);
struct WriteRequest {
  std::uint16_t address = 0;
  Bytes data;
};
std::optional<WriteRequest> decode_write(const Bytes& params);
struct SyncReadRequest {
  std::uint16_t address = 0;
  std::uint16_t length = 0;
  std::vector<std::uint8_t> ids;
};
std::optional<SyncReadRequest> decode_sync_read(const Bytes& params);
struct SyncWriteRequest {
  std::uint16_t address = 0;
  std::uint16_t length = 0;
  std::vector<SyncWriteEntry> entries;
};
std::optional<SyncWriteRequest> decode_sync_write(const Bytes& params);

}  // namespace imp::dynamixel
