#include "telemanip/local/torque_safety.hpp"

#include <algorithm>
#include <cmath>

namespace telemanip::local {

namespace {
constexpr int kReleaseConfirmTicks = 3;  // the look must hold this long (one sample is noise)
// A released joint runs with its torque; a held one at a wall is pushed into it, so it moves
// against the torque or stands. Below this speed along the torque nothing is judged [rad/s].
constexpr double kReleaseMinSpeedRadS = 0.3;
}  // namespace

TorqueSafety::TorqueSafety(const TorqueSafetyLimits& limits, double dt_s)
    : limits_(limits),
      dt_s_(dt_s),
      window_ticks_(
          std::clamp(static_cast<int>(std::lround(limits.release_window_s / dt_s)), 2, kRing - kVelocitySpan - 2)) {}

double TorqueSafety::velocity_ticks_ago(int ticks_ago) const {
  return (at(q_, ticks_ago) - at(q_, ticks_ago + kVelocitySpan)) / (kVelocitySpan * dt_s_);
}

// Over the window, the torque alone would change a bare joint's speed by sum(tau) dt / J; a
// hand on the handle takes most of that (at a wall it holds the joint still), a released
// handle takes none of it.
bool TorqueSafety::looks_released() const {
  if (limits_.release_min_torque_nm <= 0.0 || limits_.inertia_kgm2 <= 0.0) return false;
  if (samples_ < static_cast<std::uint64_t>(window_ticks_ + kVelocitySpan + 1)) return false;
  double tau_sum = 0.0;
  for (int i = 1; i <= window_ticks_; ++i) tau_sum += at(tau_, i);
  if (std::abs(tau_sum) < limits_.release_min_torque_nm * window_ticks_) return false;
  const double free_dv = tau_sum * dt_s_ / limits_.inertia_kgm2;
  const double v = velocity_ticks_ago(0);
  if (v * tau_sum < 0.0 || std::abs(v) < kReleaseMinSpeedRadS) return false;
  const double dv = v - velocity_ticks_ago(window_ticks_);
  return dv * free_dv > 0.0 && std::abs(dv) >= limits_.release_ratio * std::abs(free_dv);
}

double TorqueSafety::shape(double q_rad, double tau_request_nm) {
  head_ = (head_ + 1) % kRing;
  q_[static_cast<std::size_t>(head_)] = q_rad;
  ++samples_;
  velocity_ = samples_ > kVelocitySpan ? velocity_ticks_ago(0) : 0.0;

  double tau = tau_request_nm;
  const double start = limits_.velocity_fade_start_rad_s, end = limits_.velocity_fade_end_rad_s;
  if (end > start && start > 0.0 && std::abs(velocity_) > start) {
    tau *= std::clamp((end - std::abs(velocity_)) / (end - start), 0.0, 1.0);
    ++faded_ticks_;
  }
  released_run_ = looks_released() ? released_run_ + 1 : 0;
  if (released_run_ == kReleaseConfirmTicks) {
    released_ = true;
    ++releases_;
  }
  if (limits_.torque_rate_nm_per_s > 0.0) {
    const double step = limits_.torque_rate_nm_per_s * dt_s_;
    const double limited = std::clamp(tau, last_tau_ - step, last_tau_ + step);
    if (limited != tau) ++slew_limited_ticks_;
    tau = limited;
  }
  tau_[static_cast<std::size_t>(head_)] = tau;
  last_tau_ = tau;
  return tau;
}

void TorqueSafety::zeroed() {
  last_tau_ = 0.0;
  tau_[static_cast<std::size_t>(head_)] = 0.0;
}

}  // namespace telemanip::local
