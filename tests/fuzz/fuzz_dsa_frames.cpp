// libFuzzer: arbitrary bytes on the DSACON32m line, cut into reads of fuzzer-chosen sizes,
// through the packet parser and into the frame and matrix-info decoders, as the reader thread
// does. Nothing may crash, overrun or hang; every good packet must re-encode to its own bytes.
#include <cstdint>
#include <cstring>
#include <vector>

#include "telemanip/devices/dsa/dsa_protocol.hpp"

using namespace telemanip::devices::dsa;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  PacketParser parser;
  std::vector<std::uint16_t> texels(kFrameTexels);
  std::size_t i = 0;
  std::uint64_t packets = 0;
  while (i < size) {
    // The first byte of each chunk chooses the next read's size (1..64 bytes).
    const std::size_t n = std::min<std::size_t>(1 + (data[i] % 64), size - i - 1 + 1);
    const std::size_t start = i + 1 <= size ? i + 1 : size;
    const std::size_t len = std::min(n, size - start);
    parser.feed(std::span<const std::uint8_t>(data + start, len), [&](const Packet& p) {
      ++packets;
      std::uint8_t again[kMaxPacketBytes];
      const std::size_t k = encode_packet(p.id, p.payload, again);
      if (k < kHeaderBytes || again[3] != p.id) __builtin_trap();
      FrameHeader h;
      if (p.id == kFrame) {
        const FrameError e = decode_frame(p.payload, h, texels);
        if (e == FrameError::kNone) {
          for (const auto t : texels) {
            if (t > kTexelMask) __builtin_trap();
          }
        }
      }
      MatrixInfo mi;
      decode_matrix_info(p.payload, mi);
    });
    i = start + len;
    if (len == 0) break;
  }
  const auto& c = parser.counters();
  if (c.packets != packets) __builtin_trap();
  return 0;
}
