#pragma once
// The local station's device fault, latched: once tripped the torque is off (at once for a
// device error, faded for a released handle) and stays off until the operator asks to re-arm
// and the device is healthy; the torque then ramps back over ramp_s, never as a step.
#include <cstdint>

namespace telemanip::local {

class FaultLatch {
 public:
  FaultLatch(double ramp_s, double fade_s) : ramp_ns_(to_ns(ramp_s)), fade_ns_(to_ns(fade_s)) {}

  // A device error: the gain is 0 from this tick on. reason: a static string.
  void trip_now(const char* reason, std::int64_t now_ns) { trip(reason, now_ns, 0); }
  // Nobody holds the handle: the gain fades from where it is to 0 over fade_s.
  void trip_fading(const char* reason, std::int64_t now_ns) { trip(reason, now_ns, fade_ns_); }
  // The operator's re-arm (the caller has checked the device): the gain ramps up from 0.
  void rearm(std::int64_t now_ns) {
    latched_ = false;
    rearmed_ns_ = now_ns;
  }

  bool latched() const { return latched_; }
  const char* reason() const { return latched_ ? reason_ : nullptr; }
  // How long the torque has been off (from the trip) [ns]; 0 while armed.
  std::int64_t off_ns(std::int64_t now_ns) const { return latched_ ? now_ns - tripped_ns_ : 0; }
  // The factor on the device torque at now_ns, in [0, 1].
  double gain(std::int64_t now_ns) const;

 private:
  static std::int64_t to_ns(double s) { return static_cast<std::int64_t>(s * 1e9); }
  void trip(const char* reason, std::int64_t now_ns, std::int64_t fade_ns);

  std::int64_t ramp_ns_, fade_ns_;
  bool latched_ = false;
  const char* reason_ = "";
  std::int64_t tripped_ns_ = 0, trip_fade_ns_ = 0;
  double gain_at_trip_ = 1.0;
  std::int64_t rearmed_ns_ = INT64_MIN;  // never re-armed: full gain
};

}  // namespace telemanip::local
