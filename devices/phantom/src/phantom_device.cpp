#include "telemanip/devices/phantom/phantom_device.hpp"

#include <HD/hd.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "telemanip/common/config_error.hpp"

namespace telemanip::devices {

namespace {

// The reasons the station shows, one static string per HD error (no formatting in the servo).
const char* reason_of(HDerror code) {
  switch (code) {
    case HD_WARM_MOTORS:
      return "HD_WARM_MOTORS: the motors are over temperature (let them cool, then re-arm)";
    case HD_EXCEEDED_MAX_FORCE:
      return "HD_EXCEEDED_MAX_FORCE: the device's force limit was exceeded";
    case HD_EXCEEDED_MAX_FORCE_IMPULSE:
      return "HD_EXCEEDED_MAX_FORCE_IMPULSE: the force changed too fast";
    case HD_EXCEEDED_MAX_VELOCITY:
      return "HD_EXCEEDED_MAX_VELOCITY: the device's own velocity limit tripped";
    case HD_DEVICE_FAULT:
      return "HD_DEVICE_FAULT: the device reported a fault";
    case HD_COMM_ERROR:
      return "HD_COMM_ERROR: communication with the device failed";
    case HD_TIMER_ERROR:
      return "HD_TIMER_ERROR: the servo loop missed its tick (a callback overran)";
    case HD_SCHEDULER_FULL:
      return "HD_SCHEDULER_FULL: the servo scheduler is full";
    default:
      return "an HD API error (see hdGetError)";
  }
}

std::int64_t monotonic_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

HDCallbackCode servo_trampoline(void* self) {
  return static_cast<PhantomDevice*>(self)->servo_frame();
}

std::string hex(unsigned v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%04x", v);
  return b;
}

// Empties the HD error stack; the most recent error on it (HD_SUCCESS when there was none).
HDerror drain_errors() {
  const HDErrorInfo newest = hdGetError();
  if (HD_DEVICE_ERROR(newest)) {
    while (HD_DEVICE_ERROR(hdGetError())) {
    }
  }
  return newest.errorCode;
}

// Errors left on the stack at start, as one line (they stop the program).
void throw_if_error(const std::string& what) {
  const HDerror e = drain_errors();
  if (e != HD_SUCCESS) throw ConfigError(what + ": " + hdGetErrorString(e) + " (" + hex(e) + ")");
}

// Calibrates where the device can (AUTO, INKWELL with the stylus in place), or with the
// operator's word that the arm is in its reset pose; throws naming what to do otherwise.
void calibrate(bool reset_encoders) {
  HDenum status = hdCheckCalibration();
  if (status == HD_CALIBRATION_OK) return;
  HDint style = 0;
  hdGetIntegerv(HD_CALIBRATION_STYLE, &style);
  if (status == HD_CALIBRATION_NEEDS_UPDATE) {
    hdUpdateCalibration((style & HD_CALIBRATION_AUTO) ? HD_CALIBRATION_AUTO : static_cast<HDenum>(style));
  } else if (status == HD_CALIBRATION_NEEDS_MANUAL_INPUT) {
    if (!reset_encoders) {
      throw ConfigError(
          "the PHANTOM needs its encoders reset (once per power-up): hold the arm in its reset pose and start "
          "again with --phantom-reset-encoders (README 'On a real PHANTOM'); forces stay off");
    }
    hdUpdateCalibration(HD_CALIBRATION_ENCODER_RESET);
  }
  if (hdCheckCalibration() != HD_CALIBRATION_OK) {
    throw ConfigError("the PHANTOM's calibration did not complete (hdCheckCalibration " + hex(hdCheckCalibration()) +
                      "); forces stay off (README 'On a real PHANTOM')");
  }
}

}  // namespace

PhantomDevice::PhantomDevice(const PhantomOptions& options) : config_(options.config) {
  handle_ = hdInitDevice(options.device_name.empty() ? HD_DEFAULT_DEVICE : options.device_name.c_str());
  throw_if_error("cannot open the PHANTOM '" + (options.device_name.empty() ? "default" : options.device_name) + "'");
  try {
    check_at_start(options);
  } catch (...) {
    hdDisableDevice(handle_);  // nothing left open, forces never enabled
    throw;
  }
  const char* model = hdGetString(HD_DEVICE_MODEL_TYPE);
  name_ = std::string(model && *model ? model : "PHANTOM") + " base joint (OpenHaptics)";
}

void PhantomDevice::check_at_start(const PhantomOptions& options) {
  calibrate(options.reset_encoders);
  HDdouble continuous_n = 0.0;
  hdGetDoublev(HD_NOMINAL_MAX_CONTINUOUS_FORCE, &continuous_n);
  throw_if_error("cannot read the PHANTOM's nominal continuous force");
  const double continuous_nm = continuous_n * config_.lever_m;
  if (config_.torque_limit_nm > continuous_nm) {
    char b[200];
    std::snprintf(b, sizeof b,
                  "base.torque_limit_nm %.3f Nm is above the device's nominal continuous torque %.3f Nm (%.2f N "
                  "at lever_m %.3f m)",
                  config_.torque_limit_nm, continuous_nm, continuous_n, config_.lever_m);
    throw ConfigError(b);
  }
}

PhantomDevice::~PhantomDevice() {
  stop_servo();
  hdDisableDevice(handle_);
}

local::DeviceStatus PhantomDevice::configure(double dt_s) {
  // The HD servo runs at 1 kHz: the station's period must be its frame.
  if (std::abs(dt_s - 0.001) > 1e-9) return local::DeviceStatus::kFault;
  dt_s_ = dt_s;
  return local::DeviceStatus::kOk;
}

local::DeviceStatus PhantomDevice::activate() {
  hdEnable(HD_FORCE_OUTPUT);
  if (latch_from_error_stack()) return local::DeviceStatus::kFault;
  active_ = true;
  return local::DeviceStatus::kOk;
}

local::DeviceStatus PhantomDevice::deactivate() {
  stop_servo();
  active_ = false;
  return local::DeviceStatus::kOk;
}

local::DeviceStatus PhantomDevice::read(double& q_rad) {
  if (latched_.load(std::memory_order_relaxed)) return local::DeviceStatus::kFault;
  if (!active_) return local::DeviceStatus::kNotActive;
  q_rad = q_rad_[0];  // this frame's; between a re-arm and the servo's next frame, the last one
  return local::DeviceStatus::kOk;
}

local::DeviceStatus PhantomDevice::write(double torque_nm) {
  if (latched_.load(std::memory_order_relaxed)) return local::DeviceStatus::kFault;
  if (!active_) return local::DeviceStatus::kNotActive;
  if (!std::isfinite(torque_nm)) {
    base_torque_nm_ = 0.0;
    return local::DeviceStatus::kInvalidInput;
  }
  base_torque_nm_ = std::clamp(torque_nm, -config_.torque_limit_nm, config_.torque_limit_nm);
  return local::DeviceStatus::kOk;
}

bool PhantomDevice::latch_from_error_stack() {
  const HDerror e = drain_errors();
  if (e == HD_SUCCESS) return false;
  if (!latched_.load(std::memory_order_relaxed)) fault_reason_.store(reason_of(e));
  latched_.store(true);
  return true;
}

void PhantomDevice::hold_other_joints(const double q[3], const double g[3], double joint_mnm[3], double gimbal_mnm[3]) {
  const auto pd = [this](double target, double now, double before, double kp, double kd, double limit) {
    const double rate = have_last_ ? (now - before) / dt_s_ : 0.0;
    return 1e3 * std::clamp(kp * (target - now) - kd * rate, -limit, limit);
  };
  for (int j = 0; j < 2; ++j) {
    joint_mnm[j + 1] = pd(config_.joint_pose_rad[j], q[j + 1], last_q_[j + 1], config_.joint_kp_nm_per_rad,
                          config_.joint_kd_nms_per_rad, config_.joint_torque_limit_nm);
  }
  for (int j = 0; j < 3; ++j) {
    gimbal_mnm[j] = pd(config_.gimbal_pose_rad[j], g[j], last_gimbal_[j], config_.gimbal_kp_nm_per_rad,
                       config_.gimbal_kd_nms_per_rad, config_.gimbal_torque_limit_nm);
  }
}

// One servo frame. No allocation, lock or log: the station's step is the same promise.
unsigned PhantomDevice::servo_frame() {
  hdBeginFrame(handle_);
  hdGetDoublev(HD_CURRENT_JOINT_ANGLES, q_rad_);
  hdGetDoublev(HD_CURRENT_GIMBAL_ANGLES, gimbal_rad_);
  latch_from_error_stack();
  in_frame_ = true;
  base_torque_nm_ = 0.0;
  if (tick_) tick_(tick_context_, monotonic_ns());  // the station's step: read() and write() above
  in_frame_ = false;
  double joint_mnm[3] = {0, 0, 0}, gimbal_mnm[3] = {0, 0, 0};
  if (!latched_.load(std::memory_order_relaxed)) {
    hold_other_joints(q_rad_, gimbal_rad_, joint_mnm, gimbal_mnm);
    joint_mnm[0] = base_torque_nm_ * 1e3;  // HD joint torques are in mNm
  }
  hdSetDoublev(HD_CURRENT_JOINT_TORQUE, joint_mnm);
  hdSetDoublev(HD_CURRENT_GIMBAL_TORQUE, gimbal_mnm);
  hdEndFrame(handle_);
  latch_from_error_stack();
  for (int j = 0; j < 3; ++j) {
    last_q_[j] = q_rad_[j];
    last_gimbal_[j] = gimbal_rad_[j];
  }
  have_last_ = true;
  frames_.fetch_add(1, std::memory_order_relaxed);
  if (latched_.load(std::memory_order_relaxed)) {
    hdDisable(HD_FORCE_OUTPUT);  // fail-stop: the main thread's clock takes the station on
    return HD_CALLBACK_DONE;
  }
  return HD_CALLBACK_CONTINUE;
}

bool PhantomDevice::start_servo(Tick tick, void* context) {
  tick_ = tick;
  tick_context_ = context;
  have_last_ = false;
  callback_ = hdScheduleAsynchronous(servo_trampoline, this, HD_MAX_SCHEDULER_PRIORITY);
  if (!scheduler_started_) {
    hdSetSchedulerRate(1000);
    hdStartScheduler();
    scheduler_started_ = true;
  }
  wants_servo_ = false;
  return !latch_from_error_stack();
}

bool PhantomDevice::servo_scheduled() {
  return hdWaitForCompletion(callback_, HD_WAIT_CHECK_STATUS) == HD_TRUE;
}

void PhantomDevice::servo_lost(const char* reason) {
  if (!latched_.load()) fault_reason_.store(reason);
  latched_.store(true);
  hdDisable(HD_FORCE_OUTPUT);
  hdUnschedule(callback_);  // should it be called again, it is not
}

// On the main thread's clock (the callback is gone): healthy = no error pending, calibrated,
// and the forces enable. Then the servo is started again by DeviceClockedRun.
local::DeviceStatus PhantomDevice::rearm() {
  if (!latched_.load()) return local::DeviceStatus::kOk;  // a station-level fault: the device is fine
  const auto still_failing = [this] {
    const HDerror e = drain_errors();
    if (e != HD_SUCCESS) fault_reason_.store(reason_of(e));
    return e != HD_SUCCESS;
  };
  if (still_failing()) return local::DeviceStatus::kFault;
  if (hdCheckCalibration() != HD_CALIBRATION_OK) {
    HDint style = 0;
    hdGetIntegerv(HD_CALIBRATION_STYLE, &style);
    if (style & HD_CALIBRATION_AUTO) hdUpdateCalibration(HD_CALIBRATION_AUTO);
    if (hdCheckCalibration() != HD_CALIBRATION_OK) {
      fault_reason_.store("the PHANTOM needs calibrating (README 'On a real PHANTOM'); forces stay off");
      return local::DeviceStatus::kFault;
    }
  }
  hdEnable(HD_FORCE_OUTPUT);
  if (still_failing()) return local::DeviceStatus::kFault;
  fault_reason_.store(nullptr);
  latched_.store(false);
  wants_servo_ = true;
  return local::DeviceStatus::kOk;
}

void PhantomDevice::stop_servo() {
  if (!scheduler_started_) return;
  hdDisable(HD_FORCE_OUTPUT);
  hdStopScheduler();
  hdUnschedule(callback_);
  scheduler_started_ = false;
}

}  // namespace telemanip::devices
