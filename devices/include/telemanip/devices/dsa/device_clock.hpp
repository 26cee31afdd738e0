#pragma once
// The DSACON32m stamps each frame with its own 32-bit millisecond clock, which wraps every
// 49.7 days and starts anywhere. This maps a stamp onto the host's clock: the stamp is
// unwrapped to 64 bits, and the offset to the host is the smallest (arrival - stamp) seen, the
// frame that travelled fastest, so the mapped time is when the frame was taken plus only the
// line's minimum delay. The offset may creep up by drift_ppm to follow a controller clock
// that runs slow; a jump of more than jump_ms (the controller rebooted) starts over.
#include <cstdint>

namespace telemanip::devices::dsa {

class DeviceClock {
 public:
  explicit DeviceClock(double drift_ppm = 200.0, std::int64_t jump_ms = 10'000)
      : drift_ppm_(drift_ppm), jump_ms_(jump_ms) {}

  // The host time [ns] at which the frame stamped device_ms was taken, given when it arrived.
  std::int64_t map(std::uint32_t device_ms, std::int64_t arrival_ns);
  std::uint64_t restarts() const { return restarts_; }

 private:
  double drift_ppm_;
  std::int64_t jump_ms_;
  bool anchored_ = false;
  std::uint32_t last_raw_ = 0;
  std::int64_t unwrapped_ms_ = 0;
  std::int64_t offset_ns_ = 0;
  std::int64_t last_arrival_ns_ = 0;
  std::uint64_t restarts_ = 0;
};

}  // namespace telemanip::devices::dsa
