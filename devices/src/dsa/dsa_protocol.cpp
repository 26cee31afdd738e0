#include "telemanip/devices/dsa/dsa_protocol.hpp"

#include <algorithm>
#include <cstring>

namespace telemanip::devices::dsa {

namespace {
constexpr std::array<std::uint16_t, 256> make_crc_table() {
  std::array<std::uint16_t, 256> t{};
  // The DSACON32m's own (unusual) pairing: a table built MSB-first from polynomial 0x1021,
  // used with the reflected update crc = (crc >> 8) ^ T[(crc ^ byte) & 0xFF]. Neither
  // CRC-16/CCITT nor MCRF4XX: "123456789" gives 0x6EB4 (the test's vectors).
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i << 8;
    for (int k = 0; k < 8; ++k) c = (c & 0x8000u) ? (c << 1) ^ 0x1021u : c << 1;
    t[i] = static_cast<std::uint16_t>(c & 0xFFFFu);
  }
  return t;
}
constexpr auto kCrcTable = make_crc_table();
}  // namespace

std::uint16_t crc16(std::span<const std::uint8_t> bytes, std::uint16_t crc) {
  for (const std::uint8_t b : bytes) crc = static_cast<std::uint16_t>((crc >> 8) ^ kCrcTable[(crc ^ b) & 0xFF]);
  return crc;
}

std::size_t encode_packet(std::uint8_t id, std::span<const std::uint8_t> payload, std::span<std::uint8_t> out) {
  const std::size_t n = payload.size();
  std::uint8_t* p = out.data();
  p[0] = p[1] = p[2] = 0xAA;
  p[3] = id;
  put_u16(p + 4, static_cast<std::uint16_t>(n));
  if (n == 0) return kHeaderBytes;
  std::memcpy(p + kHeaderBytes, payload.data(), n);
  put_u16(p + kHeaderBytes + n, crc16(std::span<const std::uint8_t>(p + kPreambleBytes, 3 + n)));
  return kHeaderBytes + n + 2;
}

void PacketParser::drop_front(std::size_t n) {
  n = std::min(n, size_);
  std::memmove(buffer_.data(), buffer_.data() + n, size_ - n);
  size_ -= n;
}

bool PacketParser::next(Packet& p) {
  drop_front(consumed_);
  consumed_ = 0;
  while (true) {
    // Discard up to the first preamble; keep a partial one at the end.
    std::size_t start = 0;
    while (start + kPreambleBytes <= size_ &&
           !(buffer_[start] == 0xAA && buffer_[start + 1] == 0xAA && buffer_[start + 2] == 0xAA)) {
      ++start;
    }
    if (start + kPreambleBytes > size_) {
      // No whole preamble: keep the trailing AA bytes that may start one.
      std::size_t keep = 0;
      while (keep < 2 && keep < size_ && buffer_[size_ - 1 - keep] == 0xAA) ++keep;
      counters_.skipped_bytes += size_ - keep;
      drop_front(size_ - keep);
      return false;
    }
    // A run of more than three 0xAA is a preamble after garbage that ended in 0xAA: no packet
    // id is 0xAA, so the last three of the run are the preamble.
    while (start + kPreambleBytes < size_ && buffer_[start + kPreambleBytes] == 0xAA) ++start;
    counters_.skipped_bytes += start;
    drop_front(start);
    if (size_ < kHeaderBytes) return false;
    const std::uint16_t length = get_u16(buffer_.data() + 4);
    if (length > kMaxPayload) {
      ++counters_.oversize;
      drop_front(1);  // search again from the next byte
      continue;
    }
    const std::size_t total = kHeaderBytes + length + (length > 0 ? 2 : 0);
    if (size_ < total) return false;
    if (length > 0) {
      const std::uint16_t want = get_u16(buffer_.data() + kHeaderBytes + length);
      const std::uint16_t got = crc16(std::span<const std::uint8_t>(buffer_.data() + kPreambleBytes, 3 + length));
      if (want != got) {
        ++counters_.crc_errors;
        drop_front(1);
        continue;
      }
    }
    p.id = buffer_[3];
    p.payload = std::span<const std::uint8_t>(buffer_.data() + kHeaderBytes, length);
    consumed_ = total;
    ++counters_.packets;
    return true;
  }
}

const char* to_string(FrameError e) {
  switch (e) {
    case FrameError::kNone:
      return "ok";
    case FrameError::kShort:
      return "short frame";
    case FrameError::kRawCount:
      return "raw frame of the wrong size";
    case FrameError::kRleCount:
      return "RLE frame with the wrong texel count";
  }
  return "?";
}

FrameError decode_frame(std::span<const std::uint8_t> payload, FrameHeader& header, std::span<std::uint16_t> texels) {
  if (payload.size() < 5) return FrameError::kShort;
  header.timestamp_ms = get_u32(payload.data());
  header.flags = payload[4];
  const std::uint8_t* data = payload.data() + 5;
  const std::size_t bytes = payload.size() - 5;
  if (!(header.flags & kRleFlag)) {
    if (bytes != 2 * texels.size()) return FrameError::kRawCount;
    for (std::size_t i = 0; i < texels.size(); ++i) {
      texels[i] = static_cast<std::uint16_t>(get_u16(data + 2 * i) & kTexelMask);
    }
    return FrameError::kNone;
  }
  if (bytes % 2 != 0) return FrameError::kRleCount;
  std::size_t j = 0;
  for (std::size_t i = 0; i + 1 < bytes; i += 2) {
    const std::uint16_t unit = get_u16(data + i);
    const std::uint16_t value = static_cast<std::uint16_t>(unit & kTexelMask);
    const std::size_t repeat = unit >> 12;
    if (j + repeat > texels.size()) return FrameError::kRleCount;
    for (std::size_t k = 0; k < repeat; ++k) texels[j++] = value;
  }
  return j == texels.size() ? FrameError::kNone : FrameError::kRleCount;
}

std::size_t encode_frame(std::uint32_t timestamp_ms, std::span<const std::uint16_t> texels, bool rle,
                         std::span<std::uint8_t> out) {
  std::uint8_t* p = out.data();
  put_u32(p, timestamp_ms);
  p[4] = rle ? kRleFlag : 0;
  std::size_t n = 5;
  if (!rle) {
    for (const std::uint16_t t : texels) {
      put_u16(p + n, static_cast<std::uint16_t>(t & kTexelMask));
      n += 2;
    }
    return n;
  }
  for (std::size_t i = 0; i < texels.size();) {
    const std::uint16_t v = static_cast<std::uint16_t>(texels[i] & kTexelMask);
    std::size_t run = 1;
    while (run < 15 && i + run < texels.size() && (texels[i + run] & kTexelMask) == v) ++run;
    put_u16(p + n, static_cast<std::uint16_t>(v | (run << 12)));
    n += 2;
    i += run;
  }
  return n;
}

bool decode_matrix_info(std::span<const std::uint8_t> payload, MatrixInfo& info) {
  if (payload.size() != kMatrixInfoBytes) return false;
  const std::uint8_t* p = payload.data();
  info.error = get_u16(p);
  std::memcpy(&info.texel_width_mm, p + 2, 4);
  std::memcpy(&info.texel_height_mm, p + 6, 4);
  info.cells_x = get_u16(p + 10);
  info.cells_y = get_u16(p + 12);
  return true;
}

std::size_t encode_matrix_info(const MatrixInfo& info, std::span<std::uint8_t> out) {
  std::uint8_t* p = out.data();
  std::memset(p, 0, kMatrixInfoBytes);
  put_u16(p, info.error);
  std::memcpy(p + 2, &info.texel_width_mm, 4);
  std::memcpy(p + 6, &info.texel_height_mm, 4);
  put_u16(p + 10, info.cells_x);
  put_u16(p + 12, info.cells_y);
  return kMatrixInfoBytes;
}

}  // namespace telemanip::devices::dsa
