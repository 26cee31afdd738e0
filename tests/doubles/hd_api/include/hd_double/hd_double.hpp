#pragma once
// The HD API double's controls, for tests: which operator pushes the simulated base joint,
// what to inject and when, and the device's truth. The double runs the scheduled callbacks on
// its own 1 kHz thread (or, with manual_clock, only inside run_frames() on the caller's), and
// simulates the base joint with the simulated device's rotor and operator
// (sim::SimulatedHapticDevice), joints 1-2 as rotors under gravity and the gimbal as a rotor.
//
// A program built against the double reads TELEMANIP_HD_DOUBLE at hdInitDevice, e.g.
//   TELEMANIP_HD_DOUBLE="operator=paper;fk_scale=0.4;calibration=ok;inject=device_fault@5,release@8"
// (calibration = ok | update | manual; injections NAME@SECONDS of device time).
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace hd_double {

enum class Injection {
  kDeviceFault,      // HD_DEVICE_FAULT on the error stack (once)
  kCommError,        // HD_COMM_ERROR (once)
  kWarmMotors,       // HD_WARM_MOTORS (once): the motors are over temperature
  kCalibrationLost,  // hdCheckCalibration says NEEDS_UPDATE until hdUpdateCalibration
  kOverrun,          // one frame runs overrun_ms late, then HD_TIMER_ERROR (inferred: the overrun's code)
  kRelease,          // the operator lets go of the handle
  kRegrip,           // the operator takes the handle again
  kStopCalling,      // the scheduler stops calling the callbacks (a hung driver); physics goes on
};
const char* to_string(Injection i);

struct Config {
  std::string operator_profile = "paper";
  double fk_scale = 0.4;                                 // the operator's target joint angle = gamma_target / fk_scale
  bool manual_clock = false;                             // frames run only inside run_frames()
  unsigned calibration_at_start = 0x5000;                // HD_CALIBRATION_OK, _NEEDS_UPDATE or _NEEDS_MANUAL_INPUT
  std::vector<std::pair<double, Injection>> injections;  // (device time [s], what)
  double overrun_ms = 5.0;
};

// Replaces the configuration (before hdInitDevice; resets the device and its clock).
void configure(const Config& config);
// TELEMANIP_HD_DOUBLE parsed; throws std::invalid_argument naming a bad item.
Config config_from_environment();
// Manual clock: runs n servo ticks (callbacks, then physics) on the caller's thread.
void run_frames(int n);
// Injects at once (any thread).
void inject(Injection what);

struct Truth {
  double t_s = 0.0;             // device time
  std::uint64_t ticks = 0;      // physics ticks
  std::uint64_t frames = 0;     // hdEndFrame calls
  double q_rad[3] = {0, 0, 0};  // joint angles
  double qd_rad_s = 0.0;        // base joint speed
  double gimbal_rad[3] = {0, 0, 0};
  double base_torque_nm = 0.0;  // the base motor's torque acting now (0 with forces off)
  double commanded_joint_torque_mnm[3] = {0, 0, 0};
  bool forces_enabled = false;
  bool calibrated = false;
  bool handle_released = false;
  double operator_torque_nm = 0.0;
  double gamma_target_rad = 0.0;               // the operator's intent
  std::uint64_t frames_outside_begin_end = 0;  // hdGet/hdSet on device state outside a frame
  std::uint64_t synchronous_calls = 0;
};
Truth truth();

}  // namespace hd_double
