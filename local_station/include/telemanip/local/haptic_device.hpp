#pragma once
// The narrow interface between the local control loop and a haptic device, with an explicit
// lifecycle like ros2_control hardware: configure -> activate -> (read, write)* -> deactivate.
// Per-cycle calls return a status and never throw. The PHANTOM's OpenHaptics adapter
// (devices/phantom) implements it; its servo thread also clocks the loop (ServoClockedDevice).
#include <cstdint>
#include <string>

namespace telemanip::local {

enum class DeviceStatus : std::uint8_t {
  kOk = 0,
  kNotActive,     // read/write before activate() or after deactivate()
  kFault,         // the device reported an error (e.g. HD_DEVICE_FAULT)
  kInvalidInput,  // a non-finite torque was refused
};

const char* to_string(DeviceStatus s);

// Limits on the device torque that hold whatever the controller asks (TorqueSafety): a slew
// limit, a fade with joint speed, and a handle-released detector. Each is off at 0.
struct TorqueSafetyLimits {
  double torque_rate_nm_per_s = 0.0;       // largest |d tau / dt| [Nm/s]
  double velocity_fade_start_rad_s = 0.0;  // the torque fades linearly from this joint speed...
  double velocity_fade_end_rad_s = 0.0;    // ...to 0 at this one [rad/s]
  // Released: over release_window_s, with a mean |torque| of at least release_min_torque_nm,
  // the joint gains at least release_ratio of the speed the torque alone would give the bare
  // joint (inertia_kgm2): nobody holds it. The torque then fades to 0 over release_fade_s.
  double release_min_torque_nm = 0.0;
  double release_window_s = 0.010;
  double release_ratio = 0.5;
  double release_fade_s = 0.020;
  double inertia_kgm2 = 0.0;
};

class HapticDevice {
 public:
  virtual ~HapticDevice() = default;
  // Opens the device and checks its limits; dt_s is the loop period [s].
  virtual DeviceStatus configure(double dt_s) = 0;
  // Enables the motors (torque output starts at 0 Nm).
  virtual DeviceStatus activate() = 0;
  // Sets torque to 0 Nm and disables the motors.
  virtual DeviceStatus deactivate() = 0;
  // Joint angle of the commanding joint q^l [rad].
  virtual DeviceStatus read(double& q_rad) = 0;
  // Torque on that joint [Nm]; the device saturates at max_torque_nm().
  virtual DeviceStatus write(double torque_nm) = 0;
  virtual double max_torque_nm() const = 0;
  // The joint's physical viscous damping [Nm s/rad], from identification; 0 = unknown. The
  // station checks the wall spring's passivity against it at start.
  virtual double joint_damping_nms_per_rad() const { return 0.0; }
  virtual std::string name() const = 0;
  // Why the last read or write failed, in words (a static string), or nullptr.
  virtual const char* fault_reason() const { return nullptr; }
  // The operator asked to re-arm after a fault: kOk when the device is healthy and its forces
  // may be enabled again (the station then ramps the torque up), else the reason stays.
  virtual DeviceStatus rearm() { return DeviceStatus::kOk; }
  virtual TorqueSafetyLimits safety_limits() const { return {}; }
};

// Extra telemetry a simulated device offers (the operator's intent); a real driver has none.
// Read by the station in its tick, after its write: both describe the period that follows.
class SimulatedTelemetry {
 public:
  virtual ~SimulatedTelemetry() = default;
  virtual double gamma_target_rad() const = 0;
  virtual double operator_torque_nm() const = 0;
};

// A simulated device's own clock: one loop period of its physics under the torque written
// last. Called by the program that runs the loop, after the station's tick; never by control
// code (a read or a write never moves a simulated device, as it would not move a real one).
class HapticSimulation {
 public:
  virtual ~HapticSimulation() = default;
  virtual void step() = 0;
};

}  // namespace telemanip::local
