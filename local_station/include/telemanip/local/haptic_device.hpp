#pragma once
// The narrow interface between the local control loop and a haptic device, with an explicit
// lifecycle like ros2_control hardware: configure -> activate -> (read, write)* -> deactivate.
// Per-cycle calls return a status and never throw. A real PHANTOM driver (OpenHaptics HDAPI)
// implements this: see the README section "Writing a real haptic driver".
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
