// libFuzzer: arbitrary bytes on the SDH2 line through the line assembler and the reply parser,
// against each command the driver sends, and the same bytes as commands to the emulator's
// firmware. Nothing may crash or hang; a values reply never reports more values than it holds.
#include <cstdint>
#include <string>
#include <string_view>

#include "../../sim/emulator/sdh2_firmware.hpp"
#include "telemanip/devices/sdh2/sdh2_protocol.hpp"

using namespace telemanip::devices::sdh2;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const char* commands[] = {"pos", "vel", "tpap", "p", "m", "con", "power", "ilim", "ver", "p(3)"};
  LineAssembler lines;
  telemanip::emulator::Sdh2Firmware firmware({90, -14, 24, -60, 0, -14, 24});
  lines.feed(std::span<const char>(reinterpret_cast<const char*>(data), size), [&](std::string_view l, bool overlong) {
    if (l.size() > kMaxLine) __builtin_trap();
    for (const char* c : commands) {
      const Reply r = parse_reply(l, c);
      if (r.kind == ReplyKind::kValues && (r.count < 1 || r.count > kMaxValues)) __builtin_trap();
    }
    const std::string reply = firmware.handle(l, overlong);
    if (!reply.empty() && reply.size() < 2) __builtin_trap();
    firmware.tick(0.001);
  });
  return 0;
}
