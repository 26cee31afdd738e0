#pragma once
// The faults the emulator injects, when and for how long: "T:DEVICE:KIND[:DURATION[:RATE]]"
// (T and DURATION in s from the emulator's start, RATE a probability). DEVICE is sdh2 or dsa.
//   close    the line goes away (pty removed / TCP refused) for DURATION (default 2 s)
//   stall    nothing is sent for DURATION (default 1 s)
//   garbage  random bytes inserted with probability RATE per byte (default 0.02) for DURATION
//   drop     bytes lost with probability RATE (default 0.01) for DURATION
//   crc      (dsa) frames with a flipped byte, probability RATE (default 0.1) per frame
//   rle      (dsa) frames one RLE unit short, probability RATE (default 0.1)
//   error    (sdh2) the next RATE x 100 commands answer E36 (default 3 commands)
//   refuse   (sdh2) the pinch's motors refuse to move for DURATION
#include <cstdint>
#include <string>
#include <vector>

namespace telemanip::emulator {

enum class FaultDevice { kSdh2, kDsa };
enum class FaultKind { kClose, kStall, kGarbage, kDrop, kCrc, kRle, kError, kRefuse };
const char* to_string(FaultKind k);

struct Fault {
  double at_s = 0.0;
  FaultDevice device = FaultDevice::kSdh2;
  FaultKind kind = FaultKind::kClose;
  double duration_s = 0.0;
  double rate = 0.0;
};

// Parses one spec; throws ConfigError with one line on a bad one.
Fault parse_fault(const std::string& spec);
// The soak's schedule: from every_s on, every every_s one fault, cycling over all kinds and
// both devices, until until_s.
std::vector<Fault> periodic_faults(double every_s, double until_s);

}  // namespace telemanip::emulator
