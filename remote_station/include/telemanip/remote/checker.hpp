#pragma once
// The Checker of the paper, Algorithm 1 with eqs. (4)-(14), as a pure step: tactile-derived
// contacts, measured joints, the current setpoint and the delayed gamma^l in; the next
// setpoint q^r_d, B and the diagnostics out. No clock, no hand, no allocation.
//
// DECISIONs (PAPER-NOTES), each configurable where it says so:
// - eq. (13) is applied with its intended sign: too little force closes the grasp
//   (e <= 0: Delta_d = -2 lambda (|e| + e^2); e > 0: Delta_d = +lambda e), d in mm.
// - eq. (10): tanh of the angle error in degrees by default (tanh_scale_per_rad = 180/pi).
// - phi = atan2(P2 - P1), the grasp line's direction, P1 on the left finger.
// - IK is incremental: q_d = q_d,prev + (IK(P_{k+1}) - q), which keeps the servo's squeeze
//   offset; the pad point is held at the measured contact in the distal frame; of the two IK
//   branches the one closest to the measured joints.
// - Friction cone: beta_i for the next step is predicted from the measured beta plus its
//   measured change per unit rotation step (the paper's geometric prediction gets the trend
//   backwards and deadlocks after a wall); a step that does not increase beta is allowed, and
//   a step opposite to the one the cone test refused, or back toward the orientation of the
//   initial grasp (gamma^r = 0), always is, so a movement back toward a valid angle is always
//   accepted.
// - With B = 1 the rotation is not made, but a force-only step (s_r = 0) still is when it is
//   valid, so the grip keeps regulating f_k while the operator pushes against the wall.
#include <array>

#include <Eigen/Core>

#include "telemanip/remote/finger_kinematics.hpp"
#include "telemanip/remote/tactile_pad.hpp"

namespace telemanip::remote {

using HandJoints = std::array<JointPair, 2>;  // [left, right]

struct CheckerParams {
  double f_d_n = 5.0;                 // desired grasp force f_d [N]
  double lambda_mm_per_n = 0.1;       // eq. (13) gain [mm/N]
  double dgamma_rad = 0.25 * 3.14159265358979323846 / 180.0;  // Delta_gamma per iteration
  double mu = 0.4;                    // assumed minimum friction coefficient (alpha = atan mu)
  double tanh_scale_per_rad = 180.0 / 3.14159265358979323846;  // eq. (10) argument scale
  double joint_margin_rad = 5.0 * 3.14159265358979323846 / 180.0;  // IK limit margin
  double beta_trend_smoothing = 0.3;  // EMA weight of a new beta-per-step sample
  double beta_trend_limit = 10.0;     // |d beta / d rotation| clamp (a noisy sample must not explode)
  double cone_release_rad = 0.05;     // betas this far inside the cone end a wall episode
};

struct CheckerInput {
  std::array<ContactEstimate, 2> contact;  // from the tactile pads [left, right]
  HandJoints q;                            // measured joints
  HandJoints q_d;                          // the setpoint currently commanded
  double gamma_l_rad = 0.0;                // newest gamma^l(t - T^l) received
  double gamma_r_rad = 0.0;                // current orientation estimate
  bool allow_rotation = true;              // false: force regulation only (grasp acquisition)
};

struct CheckerDiagnostics {
  Eigen::Vector2d p1 = Eigen::Vector2d::Zero(), p2 = Eigen::Vector2d::Zero();  // contacts [m]
  double f1_n = 0.0, f2_n = 0.0, f_k_n = 0.0;
  double d_k_mm = 0.0, d_next_mm = 0.0;
  double phi_rad = 0.0;
  double s_r = 0.0;
  double beta1_rad = 0.0, beta2_rad = 0.0;            // measured
  double beta1_pred_rad = 0.0, beta2_pred_rad = 0.0;  // predicted for the step
  double alpha_rad = 0.0;
  IkStatus ik_left = IkStatus::kOk, ik_right = IkStatus::kOk;
  bool cone_violation = false;
  bool contacts_ok = false;
};

struct CheckerOutput {
  HandJoints q_d;                 // the setpoint to command
  bool b = false;                 // 1 = the commanded movement is not valid
  bool moved = false;             // a new setpoint was produced (rotation or force-only)
  double applied_rotation_rad = 0.0;  // s_r Delta_gamma actually commanded (0 when refused)
  CheckerDiagnostics diag;
};

class Checker {
 public:
  explicit Checker(const CheckerParams& p) : params_(p) {}
  CheckerOutput step(const CheckerInput& in);
  const CheckerParams& params() const { return params_; }
  double alpha_rad() const;

  // Eq. (13) with the intended sign [mm] (public for tests).
  static double delta_d_mm(double e_n, double lambda_mm_per_n);

 private:
  struct Plan {
    HandJoints q_d;
    IkStatus ik[2];
    Eigen::Vector2d next[2];
    double d_next_mm;
  };
  Plan plan(const CheckerInput& in, const Eigen::Vector2d& c, double d_k_m, double phi, double rotation,
            const Eigen::Vector2d pad_ab[2], double e_n) const;

  CheckerParams params_;
  bool have_prev_beta_ = false;
  double prev_beta_[2] = {0, 0};
  double prev_rotation_ = 0.0;       // rotation commanded at the previous iteration
  double beta_per_rad_[2] = {0, 0};  // learned d beta / d rotation
  bool trend_known_[2] = {false, false};
  // Direction of the rotation last refused by the cone test, kept until both betas are back
  // well inside the cone: a step the other way leaves the wall and always passes, so a wall
  // can never deadlock the grasp however noisy the learned trend is.
  double blocked_sign_ = 0.0;
};

}  // namespace telemanip::remote
