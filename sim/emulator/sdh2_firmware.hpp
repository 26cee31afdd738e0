#pragma once
// The SDH2's firmware as its ASCII protocol shows it (fw 0.0.3.3): one reply line per command,
// targets and moves in pose mode, the limits, the error replies, and the motion of each axis
// toward its goal at the commanded velocity. Pure: no I/O and no clock of its own; the
// emulator feeds it lines and time, and reads the setpoints its servo should follow.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "telemanip/devices/sdh2/sdh2_protocol.hpp"

namespace telemanip::emulator {

using devices::sdh2::AxisValues;
using devices::sdh2::kAxes;

struct Sdh2FirmwareFaults {
  int error_replies = 0;          // the next N commands answer E<error_code>
  int error_code = 36;            // kErrUnknown
  std::uint32_t refuse_mask = 0;  // axes whose motor refuses to move (bit per axis)
};

class Sdh2Firmware {
 public:
  explicit Sdh2Firmware(const AxisValues& start_deg);

  // One command line (without its line end); returns the reply line with "\r\n", or an
  // empty string where the firmware is silent (a blank line).
  std::string handle(std::string_view line, bool overlong);
  // Advances the moves by dt_s: each powered axis' setpoint goes toward its goal at its
  // velocity (limited by vlim).
  void tick(double dt_s);
  // The servo's measured state (the physics), for pos / vel / tpap.
  void set_measured(const AxisValues& pos_deg, const AxisValues& vel_deg_s);
  const AxisValues& setpoint_deg() const { return setpoint_; }
  const AxisValues& current_limits_a() const { return ilim_; }
  int controller_mode() const { return con_; }
  Sdh2FirmwareFaults faults;
  std::uint64_t commands() const { return commands_; }
  std::uint64_t errors_replied() const { return errors_; }

 private:
  std::string error(int code);
  std::string values_reply(std::string_view echo, const AxisValues& v, int count = kAxes);
  bool in_range(int axis, double deg) const;

  AxisValues target_{}, goal_{}, setpoint_{}, measured_{}, measured_vel_{};
  AxisValues velocity_{}, acceleration_{}, ilim_{}, igrip_{}, ihold_{}, power_{};
  int con_ = 0;
  std::uint64_t commands_ = 0, errors_ = 0;
};

}  // namespace telemanip::emulator
