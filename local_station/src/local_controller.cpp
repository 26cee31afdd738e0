#include "telemanip/local/local_controller.hpp"
#include "telemanip/common/units.hpp"

#include <algorithm>
#include <cmath>

namespace telemanip::local {

ControllerOutput LocalController::step(const ControllerInput& in, double dt_s) {
  ControllerOutput out;
  const auto& P = params_;
  const double gamma_l = P.fk_scale * in.q_l_rad;
  if (!initialised_) {
    theta_ = gamma_l;
    theta_dot_ = 0.0;
    prev_q_ = in.q_l_rad;
    initialised_ = true;
  }
  // eq. (2), semi-implicit Euler.
  const double theta_ddot = -P.k * (theta_ - gamma_l) - P.d * theta_dot_ - P.p * (theta_ - in.gamma_r_rad);
  theta_dot_ += dt_s * theta_ddot;
  theta_ += dt_s * theta_dot_;
  // eq. (1).
  double tau_l = -P.k * (gamma_l - theta_);

  const double tau_wall = wall_.torque(gamma_l, in.b, in.gamma_r_rad, in.b_direction);
  tau_l += tau_wall;

  // Joint velocity by finite difference, low-passed (~50 Hz), for link-lost damping only.
  const double q_dot = (in.q_l_rad - prev_q_) / dt_s;
  prev_q_ = in.q_l_rad;
  const double a = std::min(1.0, dt_s * 2.0 * kPi * 50.0);
  q_dot_filtered_ += a * (q_dot - q_dot_filtered_);

  double tau_device = P.fk_scale * tau_l;
  if (!in.link_ok) tau_device -= P.link_lost_damping_nms * q_dot_filtered_;
  out.saturated = std::abs(tau_device) > P.max_device_torque_nm;
  tau_device = std::clamp(tau_device, -P.max_device_torque_nm, P.max_device_torque_nm);

  if (!std::isfinite(tau_device) || !std::isfinite(theta_) || !std::isfinite(theta_dot_) || !std::isfinite(gamma_l)) {
    // Safe state: no torque, and the integrator restarts from the device position when the
    // inputs are finite again.
    faulted_ = true;
    initialised_ = false;
    out.fault = true;
    out.gamma_l_rad = std::isfinite(gamma_l) ? gamma_l : 0.0;
    return out;
  }
  faulted_ = false;
  out.gamma_l_rad = gamma_l;
  out.theta_rad = theta_;
  out.theta_dot_rad_s = theta_dot_;
  out.tau_l = tau_l;
  out.tau_wall = tau_wall;
  out.tau_device_nm = tau_device;
  return out;
}

StabilityCheck check_delay_stability(double d, double p, double tbar_l_s, double tbar_r_s) {
  StabilityCheck c;
  c.required_d = 0.5 * (tbar_l_s + tbar_r_s) * p;
  c.margin = d - c.required_d;
  c.ok = d > c.required_d && p > 0.0 && d > 0.0;
  return c;
}

}  // namespace telemanip::local
