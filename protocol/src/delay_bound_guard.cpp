#include "telemanip/protocol/delay_bound_guard.hpp"

#include <algorithm>
#include <cmath>

namespace telemanip::protocol {

DelayBoundGuard::DelayBoundGuard(double bound_s, double drift_ppm)
    : bound_ns_(bound_s > 0.0 && std::isfinite(bound_s) ? static_cast<std::int64_t>(std::llround(bound_s * 1e9)) : 0),
      drift_per_ns_(std::max(drift_ppm, 0.0) * 1e-6) {}

bool DelayBoundGuard::accept(std::int64_t send_ns, std::int64_t receive_ns, std::int64_t round_trip_ns) {
  if (!enabled()) return true;
  std::int64_t offset_ns = 0;
  // The peer's send time is authenticated but arbitrary: an offset that does not fit is late.
  if (__builtin_sub_overflow(receive_ns, send_ns, &offset_ns)) return false;
  if (!have_floor_) {
    have_floor_ = true;
    floor_ns_ = offset_ns;
    floor_at_ns_ = receive_ns;
    last_excess_ns_ = 0;
    return true;
  }
  // The floor as it has risen since it was set (clock drift), never below what was seen.
  const double elapsed_ns = static_cast<double>(std::max<std::int64_t>(receive_ns - floor_at_ns_, 0));
  double risen = static_cast<double>(floor_ns_) + drift_per_ns_ * elapsed_ns;
  std::int64_t lower_ns = 0;
  if (round_trip_ns >= 0 && !__builtin_sub_overflow(offset_ns, round_trip_ns, &lower_ns) &&
      static_cast<double>(lower_ns) > risen) {
    // This datagram's delay is at most its round trip, so offset - round trip is a lower bound
    // of the true floor: a floor below it was left behind by clocks drifting apart faster
    // than drift_ppm.
    floor_ns_ = lower_ns;
    floor_at_ns_ = receive_ns;
    risen = static_cast<double>(lower_ns);
    ++floor_rebased_;
  }
  const double excess = static_cast<double>(offset_ns) - risen;
  if (excess <= 0.0) {
    floor_ns_ = offset_ns;
    floor_at_ns_ = receive_ns;
    last_excess_ns_ = 0;
    return true;
  }
  last_excess_ns_ = excess >= 9.0e18 ? INT64_MAX : static_cast<std::int64_t>(excess);
  // A round trip within the bound proves the one-way delay is too, whatever the floor says.
  const bool proven_in_time = round_trip_ns >= 0 && round_trip_ns <= bound_ns_;
  if (last_excess_ns_ > bound_ns_ && !proven_in_time) return false;
  largest_accepted_excess_ns_ = std::max(largest_accepted_excess_ns_, last_excess_ns_);
  return true;
}

}  // namespace telemanip::protocol
