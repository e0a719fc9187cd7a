#include "imp/dynamixel/packet.hpp"

#include "imp/dynamixel/crc16.hpp"

#include <cstdio>

namespace imp::dynamixel {

std::string instruction_name(std::uint8_t code) {
  switch (code) {
    case instruction::ping: return "Ping";
    case instruction::read: return "Read";
    case instruction::write: return "Write";
    case instruction::reg_write: return "Reg Write";
    case instruction::action: return "Action";
    case instruction::factory_reset: return "Factory Reset";
    case instruction::reboot: return "Reboot";
    case instruction::clear: return "Clear";
    case instruction::status: return "Status";
    case instruction::sync_read: return "Sync Read";
    case instruction::sync_write: return "Sync Write";
    case instruction::bulk_read: return "Bulk Read";
    case instruction::bulk_write: return "Bulk Write";
    default: break;
  }
  char buf[24];
  std::snprintf(buf, sizeof buf, "unknown 0x%02x", code);
  return buf;
}

Bytes stuff(const Bytes& field) {
  Bytes out;
  out.reserve(field.size() + field.size() / 3 + 1);
  for (std::size_t i = 0; i < field.size(); ++i) {
    out.push_back(field[i]);
    if (i >= 2 && field[i] == 0xFD && field[i - 1] == 0xFF && field[i - 2] == 0xFF) out.push_back(0xFD);
  }
  return out;
}

Bytes unstuff(const Bytes& field) {
  Bytes out;
  out.reserve(field.size());
  for (std::size_t i = 0; i < field.size(); ++i) {
    out.push_back(field[i]);
    // FF FF FD FD -> FF FF FD: skip the inserted FD (checked on the output, so that the
    // unstuffed FD of one triple can start nothing new).
    const std::size_t n = out.size();
    if (n >= 3 && out[n - 1] == 0xFD && out[n - 2] == 0xFF && out[n - 3] == 0xFF &&
        i + 1 < field.size() && field[i + 1] == 0xFD) {
      ++i;
    }
  }
  return out;
}

Bytes encode(std::uint8_t id, std::uint8_t inst, const Bytes& params) {
  Bytes field;
  field.reserve(params.size() + 1);
  field.push_back(inst);
  field.insert(field.end(), params.begin(), params.end());
  const Bytes stuffed = stuff(field);
  Bytes out{0xFF, 0xFF, 0xFD, 0x00, id};
  out.reserve(stuffed.size() + 9);
  put_u16(out, static_cast<std::uint16_t>(stuffed.size() + 2));
  out.insert(out.end(), stuffed.begin(), stuffed.end());
  put_u16(out, crc16(out.data(), out.size()));
  return out;
}

Bytes encode(const Packet& packet) { return encode(packet.id, packet.instruction, packet.params); }

Bytes make_ping(std::uint8_t id) { return encode(id, instruction::ping, {}); }

Bytes make_read(std::uint8_t id, std::uint16_t address, std::uint16_t length) {
  Bytes p;
  put_u16(p, address);
  put_u16(p, length);
  return encode(id, instruction::read, p);
}

static Bytes address_and_data(std::uint16_t address, const Bytes& data) {
  Bytes p;
  put_u16(p, address);
  p.insert(p.end(), data.begin(), data.end());
  return p;
}

Bytes make_write(std::uint8_t id, std::uint16_t address, const Bytes& data) {
  return encode(id, instruction::write, address_and_data(address, data));
}
Bytes make_reg_write(std::uint8_t id, std::uint16_t address, const Bytes& data) {
  return encode(id, instruction::reg_write, address_and_data(address, data));
}
Bytes make_action(std::uint8_t id) { return encode(id, instruction::action, {}); }
Bytes make_factory_reset(std::uint8_t id, std::uint8_t option) {
  return encode(id, instruction::factory_reset, {option});
}
Bytes make_reboot(std::uint8_t id) { return encode(id, instruction::reboot, {}); }
Bytes make_clear_multi_turn(std::uint8_t id) {
  return encode(id, instruction::clear, {0x01, 0x44, 0x58, 0x4C, 0x22});
}

Bytes make_sync_read(std::uint16_t address, std::uint16_t length, const std::vector<std::uint8_t>& ids) {
  Bytes p;
  put_u16(p, address);
  put_u16(p, length);
  p.insert(p.end(), ids.begin(), ids.end());
  return encode(kBroadcastId, instruction::sync_read, p);
}

Bytes make_sync_write(std::uint16_t address, std::uint16_t length,
                      const std::vector<SyncWriteEntry>& entries) {
  Bytes p;
  put_u16(p, address);
  put_u16(p, length);
  for (const auto& e : entries) {
    p.push_back(e.id);
    p.insert(p.end(), e.data.begin(), e.data.end());
  }
  return encode(kBroadcastId, instruction::sync_write, p);
}

Bytes make_bulk_read(const std::vector<BulkReadEntry>& entries) {
  Bytes p;
  for (const auto& e : entries) {
    p.push_back(e.id);
    put_u16(p, e.address);
    put_u16(p, e.length);
  }
  return encode(kBroadcastId, instruction::bulk_read, p);
}

Bytes make_bulk_write(const std::vector<BulkWriteEntry>& entries) {
  Bytes p;
  for (const auto& e : entries) {
    p.push_back(e.id);
    put_u16(p, e.address);
    put_u16(p, static_cast<std::uint16_t>(e.data.size()));
    p.insert(p.end(), e.data.begin(), e.data.end());
  }
  return encode(kBroadcastId, instruction::bulk_write, p);
}

Bytes make_status(std::uint8_t id, std::uint8_t error, const Bytes& data) {
  Bytes p;
  p.reserve(data.size() + 1);
  p.push_back(error);
  p.insert(p.end(), data.begin(), data.end());
  return encode(id, instruction::status, p);
}

Bytes make_ping_status(std::uint8_t id, std::uint16_t model_number, std::uint8_t firmware) {
  Bytes d;
  put_u16(d, model_number);
  d.push_back(firmware);
  return make_status(id, 0, d);
}

std::optional<Status> as_status(const Packet& packet) {
  if (packet.instruction != instruction::status || packet.params.empty()) return std::nullopt;
  Status s;
  s.id = packet.id;
  s.error = packet.params[0];
  s.data.assign(packet.params.begin() + 1, packet.params.end());
  return s;
}

std::optional<PingInfo> as_ping_info(const Status& status) {
  if (status.data.size() != 3) return std::nullopt;
  return PingInfo{get_u16(status.data.data()), status.data[2]};
}

std::optional<ReadRequest> decode_read(const Bytes& params) {
  if (params.size() != 4) return std::nullopt;
  return ReadRequest{get_u16(params.data()), get_u16(params.data() + 2)};
}

std::optional<WriteRequest> decode_write(const Bytes& params) {
  if (params.size() < 3) return std::nullopt;
  WriteRequest w;
  w.address = get_u16(params.data());
  w.data.assign(params.begin() + 2, params.end());
  return w;
}

std::optional<SyncReadRequest> decode_sync_read(const Bytes& params) {
  if (params.size() < 5) return std::nullopt;
  SyncReadRequest r;
  r.address = get_u16(params.data());
  r.length = get_u16(params.data() + 2);
  r.ids.assign(params.begin() + 4, params.end());
  return r;
}

std::optional<SyncWriteRequest> decode_sync_write(const Bytes& params) {
  if (params.size() < 4) return std::nullopt;
  SyncWriteRequest w;
  w.address = get_u16(params.data());
  w.length = get_u16(params.data() + 2);
  const std::size_t block = static_cast<std::size_t>(w.length) + 1;
  const std::size_t rest = params.size() - 4;
  if (w.length == 0 || rest == 0 || rest % block != 0) return std::nullopt;
  for (std::size_t off = 4; off < params.size(); off += block) {
    SyncWriteEntry e;
    e.id = params[off];
    e.data.assign(params.begin() + static_cast<std::ptrdiff_t>(off + 1),
                  params.begin() + static_cast<std::ptrdiff_t>(off + block));
    w.entries.push_back(std::move(e));
  }
  return w;
}

}  // namespace imp::dynamixel
