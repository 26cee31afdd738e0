#include "telemanip/sim/simulated_haptic_device.hpp"

#include <algorithm>
#include <cmath>

namespace telemanip::sim {

SimulatedHapticDevice::SimulatedHapticDevice(OperatorProfile profile, double fk_scale, RotorParams rotor,
                                             OperatorParams op)
    : profile_(std::move(profile)), fk_scale_(fk_scale), rotor_(rotor), op_(op) {}

DeviceStatus SimulatedHapticDevice::configure(double dt_s) {
  if (!(dt_s > 0.0) || !(fk_scale_ != 0.0)) return DeviceStatus::kFault;
  dt_s_ = dt_s;
  q_ = q_target_rad();
  qd_ = 0.0;
  configured_ = true;
  return DeviceStatus::kOk;
}

DeviceStatus SimulatedHapticDevice::activate() {
  if (!configured_) return DeviceStatus::kNotActive;
  active_ = true;
  return DeviceStatus::kOk;
}

DeviceStatus SimulatedHapticDevice::deactivate() {
  active_ = false;
  return DeviceStatus::kOk;
}

double SimulatedHapticDevice::q_target_rad() const {
  return profile_.gamma_target_rad(t_s_) / fk_scale_;
}

DeviceStatus SimulatedHapticDevice::read(double& q_rad) {
  if (!active_) return DeviceStatus::kNotActive;
  q_rad = q_;
  return DeviceStatus::kOk;
}

DeviceStatus SimulatedHapticDevice::write(double torque_nm) {
  if (!active_) return DeviceStatus::kNotActive;
  if (!std::isfinite(torque_nm)) {
    motor_torque_nm_ = 0.0;
    return DeviceStatus::kInvalidInput;
  }
  motor_torque_nm_ = std::clamp(torque_nm, -rotor_.max_torque_nm, rotor_.max_torque_nm);
  return DeviceStatus::kOk;
}

double SimulatedHapticDevice::operator_torque_nm() const {
  if (released_) return 0.0;
  return std::clamp(op_.stiffness_nm_per_rad * (q_target_rad() - q_) - op_.damping_nms_per_rad * qd_,
                    -op_.max_torque_nm, op_.max_torque_nm);
}

void SimulatedHapticDevice::step() {
  if (!active_) return;
  const double op = operator_torque_nm();
  const double friction = rotor_.viscous_nms_per_rad * qd_ + rotor_.coulomb_nm * std::tanh(qd_ / 0.01);
  // Semi-implicit Euler: velocity first, then position with the new velocity.
  qd_ += dt_s_ * (motor_torque_nm_ + op - friction) / rotor_.inertia_kgm2;
  q_ += dt_s_ * qd_;
  t_s_ += dt_s_;
}

}  // namespace telemanip::sim
