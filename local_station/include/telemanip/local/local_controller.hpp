#pragma once
// The Local Controller of the paper (Aldana et al. 2018), eqs. (1)-(2):
//   tau^l       = -k (gamma^l - theta)
//   theta_ddot  = -k (theta - gamma^l) - d theta_dot - p (theta - gamma^r(t - T^r))
// theta is a virtual state of unit mass, integrated with semi-implicit Euler at the loop
// rate (velocity first, then position), started at theta = gamma^l(0), theta_dot = 0.
// The device torque is fk_scale * tau^l (the Jacobian of gamma = fk_scale q), saturated at
// the device limit (DECISION, PAPER-NOTES). Pure: inputs and dt in, outputs out.
#include <cstdint>

#include "telemanip/local/wall_spring.hpp"

namespace telemanip::local {

struct ControllerParams {
  double k = 15.0;        // coupling gain k^l [1/s^2 on theta; Nm/rad on tau^l]
  double d = 8.0;         // damping injected into theta d^l [1/s]
  double p = 2.0;         // proportional gain toward gamma^r p^l [1/s^2]
  double fk_scale = 0.4;  // gamma^l = fk_scale * q^l
  double max_device_torque_nm = 1.8;
  // Wall spring while B = 1 (WallSpring: anchored once per episode where the remote froze,
  // one-sided, released on retreat) [Nm/rad of gamma]. 0 = the paper's bare coupling (its
  // wall follows from eq. 2 once gamma^r freezes, 0.28 Nm/rad at the joint: barely felt).
  // 12.5 = half the sampled-spring passivity bound on the simulated PHANTOM joint.
  double wall_stiffness = 12.5;
  // Extra damping on the device joint while the link is lost [Nm s/rad of q].
  double link_lost_damping_nms = 0.05;
};

struct ControllerInput {
  double q_l_rad = 0.0;      // device joint angle
  double gamma_r_rad = 0.0;  // newest remote orientation received (held when stale)
  bool b = false;            // newest B received
  double b_direction = 0.0;  // direction of the refused rotation (+1 / -1; 0 = not reported)
  bool link_ok = true;       // false = LINK_LOST: add damping
};

struct ControllerOutput {
  double gamma_l_rad = 0.0;
  double theta_rad = 0.0;
  double theta_dot_rad_s = 0.0;
  double tau_l = 0.0;          // eq. (1) plus the wall spring, in the gamma coordinate [Nm]
  double tau_wall = 0.0;       // the wall spring's part of tau_l [Nm]
  double tau_device_nm = 0.0;  // what is written to the device, after saturation
  bool saturated = false;
  bool fault = false;  // a non-finite value appeared: torque forced to 0
};

class LocalController {
 public:
  explicit LocalController(const ControllerParams& params) : params_(params), wall_(params.wall_stiffness) {}

  // First call initialises theta = gamma^l. dt_s is the loop period [s].
  ControllerOutput step(const ControllerInput& in, double dt_s);
  void reset() { initialised_ = false; }
  const ControllerParams& params() const { return params_; }
  bool faulted() const { return faulted_; }

 private:
  ControllerParams params_;
  bool initialised_ = false;
  bool faulted_ = false;
  double theta_ = 0.0;
  double theta_dot_ = 0.0;
  double prev_q_ = 0.0;
  double q_dot_filtered_ = 0.0;
  WallSpring wall_;
};

// Condition (3): d > (Tbar^l + Tbar^r) p / 2. margin = d - (Tbar^l + Tbar^r) p / 2.
struct StabilityCheck {
  bool ok = false;
  double required_d = 0.0;
  double margin = 0.0;
};
StabilityCheck check_delay_stability(double d, double p, double tbar_l_s, double tbar_r_s);

}  // namespace telemanip::local
