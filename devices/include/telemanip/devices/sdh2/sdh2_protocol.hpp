#pragma once
// The SDH2's ASCII command protocol (firmware 0.0.3.x), the part the driver speaks and the
// emulator serves. A command is a line ended by "\r\n"; the hand answers one line ended by
// "\n": the command upper-cased, '=', comma-separated values ("pos" -> "POS=a0,...,a6"). A
// line "E<n>" is firmware error n; a line starting '@' is debug or boot text and is skipped.
// Values are per axis, seven axes: 0 the base of fingers 0 and 2, 1-2 finger 0, 3-4 the thumb,
// 5-6 finger 2; deg, deg/s, A.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace telemanip::devices::sdh2 {

constexpr int kAxes = 7;
using AxisValues = std::array<double, kAxes>;
// The firmware's default limits per axis (vlim / alim, SDHLib sdh.cpp), when the hand is not asked.
constexpr AxisValues kVelocityLimit_deg_s{85.7, 200.0, 157.8, 200.0, 157.8, 200.0, 157.8};
constexpr AxisValues kAccelerationLimit_deg_s2{5000.0, 400.0, 1500.0, 400.0, 1500.0, 400.0, 1500.0};
constexpr int kMaxValues = 9;          // "temp": seven motors, the FPGA and the PCB
constexpr std::size_t kMaxLine = 256;  // longer lines are a framing error (the emulator: E32)

// Firmware error codes (SDHLib sdhbase.h) the driver names.
enum FirmwareError : int {
  kErrNotEnoughParams = 11,
  kErrNoParamsExpected = 12,
  kErrCommandUnknown = 13,
  kErrFormat = 14,
  kErrRange = 24,
  kErrHoming = 27,
  kErrAxisDisabled = 28,
  kErrOverTemperature = 29,
  kErrLineTooLong = 32,
  kErrCrc = 33,
  kErrUnknown = 36,
};
const char* firmware_error_name(int code);

// "name=v0,...,v6\r\n" with %.3f values into out; returns the length (0 if out is too small).
std::size_t format_set_all(std::string_view name, const AxisValues& values, std::span<char> out);
// "name\r\n".
std::size_t format_query(std::string_view name, std::span<char> out);

enum class ReplyKind { kValues, kError, kDebug, kMismatch, kMalformed };

struct Reply {
  ReplyKind kind = ReplyKind::kMalformed;
  int error = 0;                            // kError: the firmware's code
  int count = 0;                            // kValues: how many values were read
  std::array<double, kMaxValues> values{};  // kValues: the first `count` are set
};

// Parses one reply line (without its line end) to the command `command` (lower case, as sent):
// the echo must be that command upper-cased. Never throws; a number that does not parse makes
// the reply kMalformed.
Reply parse_reply(std::string_view line, std::string_view command);

// Assembles lines from a byte stream: '\r' and '\n' end a line, empty lines are dropped. A line
// longer than kMaxLine is cut and reported once as overlong (its rest is discarded).
class LineAssembler {
 public:
  // Feeds bytes; on_line(std::string_view line, bool overlong) per completed line.
  template <typename OnLine>
  void feed(std::span<const char> bytes, OnLine&& on_line) {
    for (const char c : bytes) {
      if (c == '\r' || c == '\n') {
        if (size_ > 0 || overlong_) on_line(std::string_view(line_.data(), size_), overlong_);
        size_ = 0;
        overlong_ = false;
        continue;
      }
      if (size_ < line_.size()) {
        line_[size_++] = c;
      } else {
        overlong_ = true;
      }
    }
  }
  void reset() {
    size_ = 0;
    overlong_ = false;
  }

 private:
  std::array<char, kMaxLine> line_{};
  std::size_t size_ = 0;
  bool overlong_ = false;
};

}  // namespace telemanip::devices::sdh2
