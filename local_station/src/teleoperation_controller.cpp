#include "telemanip/local/teleoperation_controller.hpp"

#include <algorithm>
#include <cmath>

#include "telemanip/common/units.hpp"
#include "telemanip/local/model_mediated_controller.hpp"
#include "telemanip/local/pd_controller.hpp"
#include "telemanip/local/pd_damping_controller.hpp"
#include "telemanip/local/tdpa_controller.hpp"
#include "telemanip/local/wave_controller.hpp"

namespace telemanip::local {

const char* to_string(ControllerKind k) {
  const auto i = static_cast<std::size_t>(k);
  return i < kControllerNames.size() ? kControllerNames[i] : "?";
}

std::optional<ControllerKind> parse_controller_kind(std::string_view name) {
  for (std::size_t i = 0; i < kControllerNames.size(); ++i) {
    if (name == kControllerNames[i]) return static_cast<ControllerKind>(i);
  }
  return std::nullopt;
}

double TeleoperationController::wall(const ControllerInput& in, double gamma_l_rad) {
  return wall_.torque(gamma_l_rad, in.b, in.gamma_r_rad, in.b_direction, in.hand_fault);
}

ControllerOutput TeleoperationController::step(const ControllerInput& in, double dt_s) {
  ControllerOutput out;
  const auto& P = params_;
  const double gamma_l = P.fk_scale * in.q_l_rad;
  if (!initialised_) {
    start(gamma_l);
    prev_q_ = in.q_l_rad;
    initialised_ = true;
  }
  // Joint velocity by finite difference, low-passed (~50 Hz): the damping terms' rate.
  const double q_dot = (in.q_l_rad - prev_q_) / dt_s;
  prev_q_ = in.q_l_rad;
  const double a = std::min(1.0, dt_s * 2.0 * kPi * 50.0);
  q_dot_filtered_ += a * (q_dot - q_dot_filtered_);

  const Coupling c = couple(in, gamma_l, P.fk_scale * q_dot_filtered_, dt_s);
  double tau_l = c.tau_l;
  const double tau_wall = wall(in, gamma_l);
  tau_l += tau_wall;

  double tau_device = P.fk_scale * tau_l;
  if (!in.link_ok) tau_device -= P.link_lost_damping_nms * q_dot_filtered_;
  out.saturated = std::abs(tau_device) > P.max_device_torque_nm;
  tau_device = std::clamp(tau_device, -P.max_device_torque_nm, P.max_device_torque_nm);

  if (!std::isfinite(tau_device) || !std::isfinite(c.reference_rad) || !std::isfinite(c.reference_rate) ||
      !std::isfinite(c.port_value) || !std::isfinite(gamma_l)) {
    // Safe state: no torque, and the scheme restarts from the device position when the
    // inputs are finite again.
    faulted_ = true;
    initialised_ = false;
    q_dot_filtered_ = 0.0;
    out.fault = true;
    out.gamma_l_rad = std::isfinite(gamma_l) ? gamma_l : 0.0;
    return out;
  }
  faulted_ = false;
  out.gamma_l_rad = gamma_l;
  out.theta_rad = c.reference_rad;
  out.theta_dot_rad_s = c.reference_rate;
  out.tau_l = tau_l;
  out.tau_wall = tau_wall;
  out.tau_device_nm = tau_device;
  out.port_value = c.port_value;
  return out;
}

std::unique_ptr<TeleoperationController> make_controller(const ControllerParams& params) {
  switch (params.kind) {
    case ControllerKind::kPdDamping:
      return std::make_unique<PdDampingController>(params);
    case ControllerKind::kModel:
      return std::make_unique<ModelMediatedController>(params);
    case ControllerKind::kWave:
      return std::make_unique<WaveController>(params);
    case ControllerKind::kTdpa:
      return std::make_unique<TdpaController>(params);
    case ControllerKind::kPd:
    case ControllerKind::kCount:
      break;
  }
  return std::make_unique<PdController>(params);
}

}  // namespace telemanip::local
