#pragma once
// Test double at the haptic-device seam (in the spirit of libfranka's mock robot and
// ros2_control's mock components): read() returns scripted angles and statuses, write()
// records every torque and returns a scripted status.
#include <deque>
#include <string>
#include <vector>

#include "telemanip/local/haptic_device.hpp"

namespace telemanip::test {

class ScriptedHapticDevice final : public local::HapticDevice {
 public:
  struct Read {
    local::DeviceStatus status = local::DeviceStatus::kOk;
    double q_rad = 0.0;
  };
  // Reads are served in order; after the script, the last one repeats.
  std::deque<Read> reads{Read{}};
  local::DeviceStatus write_status = local::DeviceStatus::kOk;
  local::DeviceStatus rearm_status = local::DeviceStatus::kOk;  // what rearm() answers
  std::vector<double> writes;                                   // every torque written [Nm]

  local::DeviceStatus configure(double) override { return local::DeviceStatus::kOk; }
  local::DeviceStatus activate() override { return local::DeviceStatus::kOk; }
  local::DeviceStatus deactivate() override { return local::DeviceStatus::kOk; }
  local::DeviceStatus read(double& q_rad) override {
    const Read r = reads.front();
    if (reads.size() > 1) reads.pop_front();
    if (r.status == local::DeviceStatus::kOk) q_rad = r.q_rad;
    return r.status;
  }
  local::DeviceStatus write(double torque_nm) override {
    writes.push_back(torque_nm);
    return write_status;
  }
  local::DeviceStatus rearm() override { return rearm_status; }
  double max_torque_nm() const override { return 1.8; }
  std::string name() const override { return "scripted"; }
};

}  // namespace telemanip::test
