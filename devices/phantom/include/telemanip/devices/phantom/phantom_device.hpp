#pragma once
// The PHANTOM Premium's base joint through OpenHaptics' HD API (or its double, tests/doubles/
// hd_api): a HapticDevice whose servo callback clocks the local station (ServoClockedDevice).
// In the callback, between hdBeginFrame and hdEndFrame: read the joint angles, call the
// station's step (its read() returns this frame's angle, its write() sets this frame's torque),
// hold joints 1-2 and the gimbal with a PD at the configured pose, send the torques in mNm.
// Any hdGetError latches a fault: torque 0, forces disabled, HD_CALLBACK_DONE; the station
// then runs on the main thread's clock until the operator re-arms (rearm()).
#include <atomic>
#include <cstdint>
#include <string>

#include "telemanip/devices/phantom/phantom_config.hpp"
#include "telemanip/local/haptic_device.hpp"
#include "telemanip/local/servo_clocked_device.hpp"

namespace telemanip::devices {

struct PhantomOptions {
  std::string device_name;  // empty: HD_DEFAULT_DEVICE (the Phantom Configuration utility's name)
  PhantomConfig config;
  bool reset_encoders = false;  // the operator holds the arm in its reset pose now (manual calibration)
};

class PhantomDevice final : public local::HapticDevice, public local::ServoClockedDevice {
 public:
  // Initialises the device, checks its calibration (calibrating where it can) and the torque
  // limit against its nominal continuous torque; throws ConfigError with one line.
  explicit PhantomDevice(const PhantomOptions& options);
  ~PhantomDevice() override;

  // HapticDevice (read/write: on the servo thread inside a frame, or on the main thread's
  // clock while the fault is latched, when they fail).
  local::DeviceStatus configure(double dt_s) override;
  local::DeviceStatus activate() override;
  local::DeviceStatus deactivate() override;
  local::DeviceStatus read(double& q_rad) override;
  local::DeviceStatus write(double torque_nm) override;
  double max_torque_nm() const override { return config_.torque_limit_nm; }
  double joint_damping_nms_per_rad() const override { return config_.damping_nms_per_rad; }
  std::string name() const override { return name_; }
  const char* fault_reason() const override { return fault_reason_.load(); }
  local::DeviceStatus rearm() override;
  local::TorqueSafetyLimits safety_limits() const override { return config_.safety; }

  // ServoClockedDevice
  bool start_servo(Tick tick, void* context) override;
  bool servo_scheduled() override;
  std::uint64_t servo_frames() const override { return frames_.load(std::memory_order_relaxed); }
  void servo_lost(const char* reason) override;
  bool wants_servo() const override { return wants_servo_; }
  void stop_servo() override;
  std::int64_t stall_ns() const override { return static_cast<std::int64_t>(config_.stall_ms * 1e6); }

  // The servo callback (HDSchedulerCallback's shape; public for the C trampoline).
  unsigned servo_frame();

 private:
  // Calibration and the torque limit against the continuous torque; throws ConfigError.
  void check_at_start(const PhantomOptions& options);
  bool latch_from_error_stack();  // true if hdGetError had anything (the fault latched)
  void hold_other_joints(const double q[3], const double gimbal[3], double joint_mnm[3], double gimbal_mnm[3]);

  PhantomConfig config_;
  std::string name_;
  unsigned handle_ = 0;
  unsigned long callback_ = 0;
  bool scheduler_started_ = false;
  bool active_ = false;
  Tick tick_ = nullptr;
  void* tick_context_ = nullptr;
  // Frame state (servo thread).
  bool in_frame_ = false;
  double q_rad_[3] = {0, 0, 0}, gimbal_rad_[3] = {0, 0, 0};
  double last_q_[3] = {0, 0, 0}, last_gimbal_[3] = {0, 0, 0};
  bool have_last_ = false;
  double base_torque_nm_ = 0.0;
  double dt_s_ = 0.001;
  std::atomic<bool> latched_{false};
  std::atomic<const char*> fault_reason_{nullptr};
  std::atomic<std::uint64_t> frames_{0};
  bool wants_servo_ = false;
};

}  // namespace telemanip::devices
