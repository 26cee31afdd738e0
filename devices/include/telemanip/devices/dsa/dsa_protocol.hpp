#pragma once
// The DSACON32m tactile controller's binary protocol (Schunk SDH2's pads), as far as the
// driver and the emulator use it. Multi-byte fields are little-endian.
//
//   packet  = AA AA AA | id u8 | length u16 | payload[length] | CRC16 u16 (only if length > 0)
//   CRC16   = table of polynomial 0x1021 MSB-first, crc = (crc >> 8) ^ T[(crc ^ byte) & 0xFF],
//             initial 0xFFFF, no final XOR, over id, length and payload (not the preamble).
//   frame   = id 00: timestamp u32 [ms, controller clock] | flags u8 (bit 0 RLE) | texels:
//             raw: u16 per texel; RLE: u16 units, value = low 12 bits, repeat = high 4 bits.
// Matrices are concatenated in the frame, each row-major (y * cells_x + x); matrix number =
// finger * 2 + part (0 proximal 6 x 14, 1 distal 6 x 13).
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace telemanip::devices::dsa {

enum PacketId : std::uint8_t {
  kFrame = 0x00,
  kControllerInfo = 0x01,
  kSensorInfo = 0x02,
  kAcquisition = 0x03,
  kMatrixInfo = 0x0B,
  kSetSensitivity = 0x0F,
  kGetSensitivity = 0x12,
  kSetThreshold = 0x13,
  kGetThreshold = 0x14,
};

// DSA error codes the driver tells apart (SDHLib dsa.h).
enum ErrorCode : std::uint16_t {
  kSuccess = 0,
  kChecksumError = 11,
  kNotEnoughParams = 12,
  kCommandUnknown = 13,
  kFormatError = 14,
  kInvalidParameter = 23,
  kRangeError = 27,
};

constexpr std::size_t kPreambleBytes = 3;
constexpr std::size_t kHeaderBytes = kPreambleBytes + 3;  // preamble, id, length
constexpr std::size_t kMaxPayload = 2048;                 // a raw frame of 486 texels is 977 B; more is garbage
constexpr std::size_t kMaxPacketBytes = kHeaderBytes + kMaxPayload + 2;

// The SDH2's sensor: 6 matrices, 486 texels; the pinch uses the two distal ones.
constexpr int kMatrices = 6;
constexpr int kDistalCellsX = 6, kDistalCellsY = 13;
constexpr int kProximalCellsX = 6, kProximalCellsY = 14;
constexpr int kFrameTexels = 3 * (kDistalCellsX * kDistalCellsY + kProximalCellsX * kProximalCellsY);  // 486
constexpr std::uint32_t kTexelMask = 0x0FFF;

std::uint16_t crc16(std::span<const std::uint8_t> bytes, std::uint16_t crc = 0xFFFF);

// Writes one packet into out (at least kHeaderBytes + payload + 2 bytes); returns its length.
std::size_t encode_packet(std::uint8_t id, std::span<const std::uint8_t> payload, std::span<std::uint8_t> out);

struct Packet {
  std::uint8_t id = 0;
  std::span<const std::uint8_t> payload;  // valid until the next feed()
};

struct ParserCounters {
  std::uint64_t packets = 0;        // good packets
  std::uint64_t crc_errors = 0;     // a whole packet whose CRC did not match
  std::uint64_t oversize = 0;       // a header announcing more than kMaxPayload
  std::uint64_t skipped_bytes = 0;  // bytes discarded while looking for a preamble
};

// Cuts packets out of a byte stream that may hold garbage, partial packets and corrupted
// ones. After a bad packet it resumes the search one byte after that packet's preamble, so a
// good packet hidden inside garbage is still found. Never throws, never allocates.
class PacketParser {
 public:
  // Feeds bytes; on_packet(const Packet&) is called for every good packet, in order.
  template <typename OnPacket>
  void feed(std::span<const std::uint8_t> bytes, OnPacket&& on_packet) {
    while (!bytes.empty()) {
      const std::size_t n = std::min(bytes.size(), buffer_.size() - size_);
      for (std::size_t i = 0; i < n; ++i) buffer_[size_ + i] = bytes[i];
      size_ += n;
      bytes = bytes.subspan(n);
      Packet p;
      while (next(p)) on_packet(p);
    }
  }
  const ParserCounters& counters() const { return counters_; }
  void reset() { size_ = 0; }

 private:
  // Finds the next complete packet in the buffer (discarding what precedes it).
  bool next(Packet& p);
  void drop_front(std::size_t n);

  std::array<std::uint8_t, 2 * kMaxPacketBytes> buffer_{};
  std::size_t size_ = 0;
  std::size_t consumed_ = 0;  // the packet handed out last, dropped on the next call
  ParserCounters counters_;
};

enum class FrameError { kNone = 0, kShort, kRawCount, kRleCount };
const char* to_string(FrameError e);

struct FrameHeader {
  std::uint32_t timestamp_ms = 0;
  std::uint8_t flags = 0;
};

// Decodes a frame payload into texels (exactly texels.size() of them, 12-bit each).
FrameError decode_frame(std::span<const std::uint8_t> payload, FrameHeader& header, std::span<std::uint16_t> texels);
// Encodes a frame payload (the emulator); rle chooses run-length units. Returns its length.
std::size_t encode_frame(std::uint32_t timestamp_ms, std::span<const std::uint16_t> texels, bool rle,
                         std::span<std::uint8_t> out);

// Reply to a matrix-info query (id 0B, 52 bytes): the fields the driver checks.
struct MatrixInfo {
  std::uint16_t error = 0;
  float texel_width_mm = 0.0f, texel_height_mm = 0.0f;
  std::uint16_t cells_x = 0, cells_y = 0;
};
constexpr std::size_t kMatrixInfoBytes = 52;
bool decode_matrix_info(std::span<const std::uint8_t> payload, MatrixInfo& info);
std::size_t encode_matrix_info(const MatrixInfo& info, std::span<std::uint8_t> out);

// The acquisition command's payload (id 03): push at the top rate with RLE, or stop.
constexpr std::uint8_t kAcquireFlag = 1u << 7;
constexpr std::uint8_t kRleFlag = 1u << 0;

inline std::uint16_t get_u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
inline std::uint32_t get_u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
inline void put_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v & 0xFF);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
inline void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF);
}

}  // namespace telemanip::devices::dsa
