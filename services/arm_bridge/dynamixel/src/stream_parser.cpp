#include "imp/dynamixel/stream_parser.hpp"

#include "imp/dynamixel/crc16.hpp"

#include <algorithm>
#include <cstring>

namespace imp::dynamixel {

const char* to_string(BadPacket reason) {
  switch (reason) {
    case BadPacket::bad_crc: return "bad CRC";
    case BadPacket::bad_length: return "bad length";
    case BadPacket::bad_header: return "bad header/reserved";
    case BadPacket::oversize: return "oversize";
    case BadPacket::truncated: return "truncated";
  }
  return "?";
}

std::string ParserStats::describe_bad() const {
  if (bad_total() == 0) return "no bad packets";
  std::string out = std::to_string(bad_total()) + (bad_total() == 1 ? " bad packet (" : " bad packets (");
  bool first = true;
  auto add = [&](std::uint64_t n, BadPacket r) {
    if (n == 0) return;
    out += (first ? "" : ", ") + std::string(to_string(r)) + " " + std::to_string(n);
    first = false;
  };
  add(bad_crc, BadPacket::bad_crc);
  add(bad_length, BadPacket::bad_length);
  add(bad_header, BadPacket::bad_header);
  add(oversize, BadPacket::oversize);
  add(truncated, BadPacket::truncated);
  return out + ")";
}

ParserStats operator-(const ParserStats& b, const ParserStats& a) {
  ParserStats d;
  d.packets = b.packets - a.packets;
  d.bad_crc = b.bad_crc - a.bad_crc;
  d.bad_length = b.bad_length - a.bad_length;
  d.bad_header = b.bad_header - a.bad_header;
  d.oversize = b.oversize - a.oversize;
  d.truncated = b.truncated - a.truncated;
  d.noise_bytes = b.noise_bytes - a.noise_bytes;
  return d;
}

StreamParser::StreamParser(ParserOptions options) : options_(options) {
  options_.max_length = std::clamp<std::size_t>(options_.max_length, 4, kMaxPacketLength);
  buf_.resize(2 * (options_.max_length + kHeaderSize));
}

void StreamParser::feed(const std::uint8_t* data, std::size_t n, const Sink& sink) {
  while (n > 0) {
    if (start_ > 0 && size_ + n > buf_.size()) {  // compact: live bytes to the front
      std::memmove(buf_.data(), buf_.data() + start_, size_ - start_);
      size_ -= start_;
      start_ = 0;
    }
    const std::size_t take = std::min(n, buf_.size() - size_);
    std::memcpy(buf_.data() + size_, data, take);
    size_ += take;
    data += take;
    n -= take;
    parse(sink);
  }
}

void StreamParser::finish() {
  if (size_ > start_) {
    // Bytes that start with a header are a packet in progress; anything else is noise.
    const std::uint8_t* p = buf_.data() + start_;
    const std::size_t have = size_ - start_;
    const bool header = have >= 3 && p[0] == 0xFF && p[1] == 0xFF && p[2] == 0xFD;
    if (header) {
      if (!in_bad_run_) ++stats_.truncated;
    } else {
      stats_.noise_bytes += have;
    }
  }
  start_ = size_ = scanned_ = 0;
  in_bad_run_ = false;
}

void StreamParser::drop(std::size_t n) {
  start_ += n;
  scanned_ = 0;
  if (start_ == size_) start_ = size_ = 0;
}

void StreamParser::reject(BadPacket reason, std::size_t n) {
  if (!in_bad_run_) {
    switch (reason) {
      case BadPacket::bad_crc: ++stats_.bad_crc; break;
      case BadPacket::bad_length: ++stats_.bad_length; break;
      case BadPacket::bad_header: ++stats_.bad_header; break;
      case BadPacket::oversize: ++stats_.oversize; break;
      case BadPacket::truncated: ++stats_.truncated; break;
    }
    in_bad_run_ = true;
  }
  drop(n);
}

namespace {
// A real header at p: FF FF FD followed by a byte that is not FD (p[3] must exist).
inline bool header_at(const std::uint8_t* p) {
  return p[0] == 0xFF && p[1] == 0xFF && p[2] == 0xFD && p[3] != 0xFD;
}
}  // namespace

void StreamParser::parse(const Sink& sink) {
  for (;;) {
    const std::uint8_t* p = buf_.data() + start_;
    const std::size_t have = size_ - start_;
    // 1. Find a header. Keep the last 3 bytes: they may begin one.
    std::size_t h = 0;
    bool found = false;
    for (; h + 4 <= have; ++h) {
      if (header_at(p + h)) {
        found = true;
        break;
      }
    }
    if (!found) {
      const std::size_t keep = std::min<std::size_t>(have, 3);
      // Inside a bad run the skipped bytes belong to the bad packet, not to noise.
      if (!in_bad_run_) stats_.noise_bytes += have - keep;
      drop(have - keep);
      return;
    }
    if (h > 0) {
      if (!in_bad_run_) stats_.noise_bytes += h;
      drop(h);
      continue;
    }
    // 2. The fixed part: FF FF FD RSV ID LEN_L LEN_H (INST).
    if (have < kHeaderSize) return;
    if (p[3] != 0x00 || p[4] == 0xFD || p[4] == 0xFF) {
      reject(BadPacket::bad_header, 1);
      continue;
    }
    const std::size_t length = static_cast<std::size_t>(p[5]) | (static_cast<std::size_t>(p[6]) << 8);
    if (length > options_.max_length) {
      reject(BadPacket::oversize, 1);
      continue;
    }
    if (length < (options_.status_only ? 4u : 3u)) {
      reject(BadPacket::bad_length, 1);
      continue;
    }
    if (options_.status_only && have > kHeaderSize && p[7] != instruction::status) {
      reject(BadPacket::bad_header, 1);
      continue;
    }
    // 3. A header whose FD lies inside the stuffed field (offsets 7 .. length+4) cannot occur
    //    in a valid packet (stuffing puts FD after every FF FF FD there): this one was cut short.
    const std::size_t total = length + kHeaderSize;
    const std::size_t scan_end = std::min(have, total);  // exclusive end of bytes to look at
    std::size_t q = std::max<std::size_t>(scanned_, 7);
    bool cut = false;
    for (; q + 2 <= length + 4 && q + 4 <= scan_end; ++q) {
      if (header_at(p + q)) {
        cut = true;
        break;
      }
    }
    if (cut) {
      reject(BadPacket::truncated, q);
      continue;
    }
    scanned_ = q;
    if (have < total) return;  // wait for the rest
    // 4. CRC over the packet as received (stuffing included).
    const std::uint16_t crc = crc16(p, total - 2);
    if (crc != get_u16(p + total - 2)) {
      // A header near the end (in the CRC bytes) also means a packet that was cut short.
      std::size_t r = 7;
      while (r + 4 <= total && !header_at(p + r)) ++r;
      if (r + 4 <= total) {
        reject(BadPacket::truncated, r);
      } else {
        reject(BadPacket::bad_crc, 1);
      }
      continue;
    }
    Packet packet;
    packet.id = p[4];
    const Bytes field = unstuff(Bytes(p + 7, p + total - 2));
    packet.instruction = field[0];
    packet.params.assign(field.begin() + 1, field.end());
    drop(total);
    in_bad_run_ = false;
    ++stats_.packets;
    sink(packet);
  }
}

}  // namespace imp::dynamixel
