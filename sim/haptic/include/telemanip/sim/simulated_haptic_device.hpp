#pragma once
// The simulated HapticDevice: the base joint of a PHANTOM Premium 1.5 High Force as a 1-DOF
// rotor, pushed by a simulated operator and by the controller's torque. Passive like a real
// device: read() and write() never move it; the rotor and the operator advance one period
// in step(), which the program that runs the loop calls after the station's tick (the torque
// written in a tick acts over the period that follows it).
//
// Rotor values, estimated from the 3D Systems datasheet of the Premium 1.5 HF (apparent tip
// mass < 136 g, backdrive friction 0.15 N, continuous force 8.5 N) at a ~0.21 m lever:
// inertia 0.136 kg * (0.21 m)^2 = 6.0e-3 kg m^2, Coulomb friction 0.15 N * 0.21 m = 0.03 Nm,
// continuous torque limit 8.5 N * 0.21 m = 1.8 Nm.
//
// The operator is a human hand as a force-limited spring-damper pulling the joint toward the
// profile's target q_target = gamma_target / fk_scale: a wall is felt the way a person feels
// one - the joint lags the target while the torque grows.
#include "telemanip/local/haptic_device.hpp"
#include "telemanip/sim/operator_profile.hpp"

namespace telemanip::sim {

using local::DeviceStatus;

struct RotorParams {
  double inertia_kgm2 = 6.0e-3;       // joint inertia [kg m^2]
  double viscous_nms_per_rad = 2e-3;  // viscous friction [Nm s/rad]
  double coulomb_nm = 0.03;           // Coulomb friction [Nm], smoothed below 0.01 rad/s
  double max_torque_nm = 1.8;         // motor torque limit [Nm]
};

struct OperatorParams {
  double stiffness_nm_per_rad = 4.0;  // hand/wrist stiffness on the joint [Nm/rad]
  double damping_nms_per_rad = 0.15;  // [Nm s/rad]
  double max_torque_nm = 1.5;         // most the operator pushes with [Nm]
};

class SimulatedHapticDevice final : public local::HapticDevice,
                                    public local::SimulatedTelemetry,
                                    public local::HapticSimulation {
 public:
  SimulatedHapticDevice(OperatorProfile profile, double fk_scale, RotorParams rotor = {}, OperatorParams op = {});

  DeviceStatus configure(double dt_s) override;
  DeviceStatus activate() override;
  DeviceStatus deactivate() override;
  DeviceStatus read(double& q_rad) override;
  // The motor torque for the next step() (a non-finite torque is refused: 0 Nm then).
  DeviceStatus write(double torque_nm) override;
  // One period dt of the rotor and the operator under the torque written last (nothing while
  // the device is not active).
  void step() override;
  double max_torque_nm() const override { return rotor_.max_torque_nm; }
  double joint_damping_nms_per_rad() const override { return rotor_.viscous_nms_per_rad; }
  std::string name() const override { return "simulated PHANTOM Premium 1.5 HF base joint"; }

  // Telemetry of the simulation (a real device has no such thing).
  double time_s() const { return t_s_; }
  double q_target_rad() const;
  // The operator's torque over the coming period (what step() will apply) [Nm].
  double operator_torque_nm() const override;
  // The operator's target at the end of the coming period [rad].
  double gamma_target_rad() const override { return profile_.gamma_target_rad(t_s_ + dt_s_); }
  double velocity_rad_s() const { return qd_; }
  // The operator lets go of the handle (true) or takes it again: no operator torque meanwhile.
  void set_handle_released(bool released) { released_ = released; }
  bool handle_released() const { return released_; }

 private:
  OperatorProfile profile_;
  double fk_scale_;
  RotorParams rotor_;
  OperatorParams op_;
  double dt_s_ = 0.001;
  bool configured_ = false;
  bool active_ = false;
  double t_s_ = 0.0;
  double q_ = 0.0;
  double qd_ = 0.0;
  double motor_torque_nm_ = 0.0;  // written, clamped to the motor's limit [Nm]
  bool released_ = false;
};

}  // namespace telemanip::sim
