#pragma once
// Limits on the device torque that do not depend on the controller (TorqueSafetyLimits): a
// fade with joint speed, a handle-released detector and a slew limit, applied in that order
// to every torque the station writes. The device's own limits (HD_SOFTWARE_VELOCITY_LIMIT)
// stay its last line, not ours. No allocation: fixed rings of the last kRing ticks.
#include <array>
#include <cstdint>

#include "telemanip/local/haptic_device.hpp"

namespace telemanip::local {

class TorqueSafety {
 public:
  TorqueSafety(const TorqueSafetyLimits& limits, double dt_s);

  // This tick's torque from the one asked for [Nm]; q_rad is this tick's joint angle.
  double shape(double q_rad, double tau_request_nm);
  // The torque went to 0 outside shape() (a fault): the slew limit starts from 0.
  void zeroed();
  // Since the last call: did the detector see a handle that nobody holds?
  bool take_released() {
    const bool r = released_;
    released_ = false;
    return r;
  }

  double velocity_rad_s() const { return velocity_; }
  std::uint64_t faded_ticks() const { return faded_ticks_; }
  std::uint64_t slew_limited_ticks() const { return slew_limited_ticks_; }
  std::uint64_t releases_detected() const { return releases_; }

 private:
  static constexpr int kRing = 64;         // ticks of history (the window + the velocity span)
  static constexpr int kVelocitySpan = 5;  // ticks a velocity is averaged over (encoder steps)
  double at(const std::array<double, kRing>& ring, int ticks_ago) const {
    return ring[static_cast<std::size_t>((head_ - ticks_ago + kRing) % kRing)];
  }
  double velocity_ticks_ago(int ticks_ago) const;
  bool looks_released() const;

  TorqueSafetyLimits limits_;
  double dt_s_;
  int window_ticks_;
  std::array<double, kRing> q_{};    // joint angles [rad]
  std::array<double, kRing> tau_{};  // torques written [Nm]
  int head_ = 0;
  std::uint64_t samples_ = 0;
  int released_run_ = 0;  // consecutive ticks that looked released
  bool released_ = false;
  double velocity_ = 0.0;
  double last_tau_ = 0.0;
  std::uint64_t faded_ticks_ = 0, slew_limited_ticks_ = 0, releases_ = 0;
};

}  // namespace telemanip::local
