#include "telemanip/devices/dsa/device_clock.hpp"

#include <algorithm>

namespace telemanip::devices::dsa {

std::int64_t DeviceClock::map(std::uint32_t device_ms, std::int64_t arrival_ns) {
  if (anchored_) {
    // The signed difference of two u32 stamps steps across the wrap.
    const auto step = static_cast<std::int32_t>(device_ms - last_raw_);
    const std::int64_t host_step_ms = (arrival_ns - last_arrival_ns_) / 1'000'000;
    if (std::abs(static_cast<std::int64_t>(step) - host_step_ms) > jump_ms_) {
      anchored_ = false;
      ++restarts_;
    } else {
      unwrapped_ms_ += step;
      // Creep toward later offsets so that a slow controller clock is followed.
      offset_ns_ += static_cast<std::int64_t>(drift_ppm_ * 1e-6 * static_cast<double>(arrival_ns - last_arrival_ns_));
    }
  }
  const std::int64_t candidate = arrival_ns - unwrapped_ms_ * 1'000'000;
  if (!anchored_) {
    unwrapped_ms_ = 0;
    offset_ns_ = arrival_ns;
    anchored_ = true;
  } else {
    offset_ns_ = std::min(offset_ns_, candidate);
  }
  last_raw_ = device_ms;
  last_arrival_ns_ = arrival_ns;
  return unwrapped_ms_ * 1'000'000 + offset_ns_;
}

}  // namespace telemanip::devices::dsa
