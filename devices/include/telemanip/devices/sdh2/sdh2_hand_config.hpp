#pragma once
// The SDH2 hand's configuration file (TOML): which axes form the pinch and their signs, the
// base angle that makes fingers 0 and 2 face each other, the move velocities and the motor
// currents (on the real hand grip force comes from the current limits, not a servo gain), the
// pregrasp pose, the exchange timeouts, and the DSACON32m's pads and calibration. Every key
// has the SDH2's value as its default; an unknown key or a value out of range stops the
// program at start with one line (ConfigError).
#include <array>
#include <string>

#include "telemanip/devices/hand.hpp"
#include "telemanip/devices/sdh2/sdh2_protocol.hpp"

namespace telemanip::devices {

struct PinchFinger {
  std::array<int, 2> axes{};         // SDH2 axis of the proximal and the distal joint
  std::array<double, 2> sign{1, 1};  // +1: the axis' positive angle bends toward the other finger
};

struct Sdh2HandConfig {
  std::string sdh2_port = "/dev/ttyUSB0";  // or tcp:HOST:PORT (the hand: tcp:192.168.1.42:23)
  std::string dsa_port = "/dev/ttyUSB1";   // or tcp:HOST:13000
  // Hand
  double base_deg = 90.0;                                                  // axis 0: fingers 0 and 2 face each other
  std::array<PinchFinger, 2> pinch{{{{1, 2}, {1, 1}}, {{5, 6}, {1, 1}}}};  // left = finger 0, right = finger 2
  // The pinch's four axes, both fingers' proximal and distal.
  std::array<int, 4> pinch_axes() const {
    return {pinch[0].axes[0], pinch[0].axes[1], pinch[1].axes[0], pinch[1].axes[1]};
  }
  sdh2::AxisValues velocity_deg_s{20, 60, 60, 60, 60, 60, 60};          // pose-mode move velocity per axis
  sdh2::AxisValues current_limit_a{0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5};  // ilim: during moves
  sdh2::AxisValues grip_current_a{0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5};   // igrip
  sdh2::AxisValues hold_current_a{0.1, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3};   // ihold
  double pregrasp_proximal_deg = -14.0, pregrasp_distal_deg = 24.0;
  double reply_timeout_ms = 100.0;  // one exchange; then a resync (" \r\n" and a drain)
  int failures_to_fault = 3;        // consecutive failed exchanges that latch a fault
  // The pinch is behind when its targets turn it more than behind_deg further than its axes
  // are turned (the fingers' leads beyond their grips, the targets' offsets into the object,
  // half-differenced: a squeeze is not a turn): the station plans no rotation step from a
  // setpoint the fingers have not reached, and the grips are not learned from them meanwhile.
  // Behind, or leading by more than follow_error_deg, and coming no nearer for follow_time_s:
  // the axis does not follow, a fault (a stuck motor). Targets on the wire never lead by more
  // than follow_error_deg (a motor freed after a fault moves at most that far).
  double behind_deg = 1.0;
  double follow_error_deg = 3.0;
  double follow_time_s = 0.5;
  double current_ramp_s = 0.5;      // re-arm: currents ramp back over this long
  double reconnect_period_s = 0.5;  // how often a lost line is tried again
  // DSACON32m
  int left_matrix = 1, right_matrix = 5;  // the distal matrices (finger * 2 + 1)
  bool mirror_columns = false;
  double newton_per_count = kTexelFullScale_N / kTexelMaxRaw;  // calibrate per pad set: see README
  int threshold_counts = 10;                                   // the controller zeroes texels below this
  double sensitivity = 0.5;                                    // 0..1 (factory 0.5); not persistent
  int tare_frames = 10;             // frames averaged at start (fingers open) for each texel's offset
  double frame_timeout_ms = 250.0;  // no good frame for this long: a fault
  double boot_wait_s = 12.0;        // the controller is silent ~8 s after power-up
  int errors_to_reopen = 8;         // +1 per bad frame, -1 per good one; above this the line is reopened

  HandJoints pregrasp() const;
};

// Reads a configuration file; keys absent keep their defaults. Throws ConfigError.
Sdh2HandConfig load_sdh2_hand_config(const std::string& path);
Sdh2HandConfig parse_sdh2_hand_config(const std::string& text, const std::string& source);

}  // namespace telemanip::devices
