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
//   so is a step opposite to the one the cone test last refused (it retraces valid ground).
//   No step passes on the sign of the gamma^r estimate: after a slip the estimate and the
//   object disagree.
// - Reach never jams: a step is reachable when its IK lies inside the joint limits shrunk by
//   the margin (plus a reserve for rotation steps), or when it moves no joint closer to its
//   limit than it is now. The way back and the force-only step therefore always exist, and
//   the reserve keeps room for the force-only steps after the last rotation (B cause: reach).
// - One push beyond reach is one B episode: B latches with the refused direction and the
//   rotation stays frozen until the command reverses past release_deadband_rad, or has
//   stood for release_dwell_iterations on the near side of gamma^r (it asks for nothing the
//   hand cannot do: holding still is always possible); errors inside sr_deadband_rad give
//   s_r = 0, so B cannot flicker where s_r changes sign.
// - With B = 1, from any cause, the rotation is not made but a force-only step (s_r = 0) is,
//   so the grip keeps regulating f_k while the operator pushes against the wall.
// - Unknown friction (issue #24): a detected slip (CheckerInput::slip) is B = 1 with cause
//   slip, latched in the direction of the rotation that slipped. The betas measured just
//   before the slip (the median of the last iterations' larger beta) bound the grasp's friction
//   from above: mu_hat = tan(beta), and the cone
//   shrinks to alpha = atan(mu_hat) - learned_cone_margin_rad, so the next push stops before
//   it slips. It only ever shrinks, and new_grasp() forgets it. Never jam: the cone test
//   refuses a step only when it would take a beta further out than it is now and past alpha;
//   the step back over the ground just covered (opposite to the last refused or slipped
//   direction) always passes, and so does the force-only step.
#include <array>
#include <cmath>
#include <string_view>

#include <Eigen/Core>

#include "telemanip/common/units.hpp"
#include "telemanip/remote/contact_estimator.hpp"
#include "telemanip/remote/finger_kinematics.hpp"

namespace telemanip::remote {

using devices::HandJoints;  // [left, right]

struct CheckerParams {
  double f_d_n = 5.0;                              // desired grasp force f_d [N]
  double lambda_mm_per_n = 0.1;                    // eq. (13) gain [mm/N]
  double dgamma_rad = 0.25 * kDegToRad;            // Delta_gamma per iteration
  double mu = 0.4;                                 // assumed minimum friction coefficient (alpha = atan mu)
  double tanh_scale_per_rad = kRadToDeg;           // eq. (10) argument scale
  double joint_margin_rad = 5.0 * kDegToRad;       // IK limit margin
  double beta_trend_smoothing = 0.3;               // EMA weight of a new beta-per-step sample
  double beta_trend_limit = 10.0;                  // |d beta / d rotation| clamp (a noisy sample must not explode)
  double cone_release_rad = 0.05;                  // betas this far inside the cone forget the refused direction
  double rotation_reserve_rad = 3.0 * kDegToRad;   // extra margin for rotation steps
  double sr_deadband_rad = 0.1 * kDegToRad;        // |gamma^r - gamma^l| below: s_r = 0
  double release_deadband_rad = 0.15 * kDegToRad;  // a latched B ends when the
                                                   // command reverses this far
  // ... or when it has stood this many iterations at or behind gamma^r (10 = 0.5 s at the
  // default 20 Hz): an operator who came back and stopped a hair short of the deadband.
  int release_dwell_iterations = 10;
  double learned_cone_margin_rad = 2.0 * kDegToRad;  // alpha stays this far inside a beta that slipped
  double min_alpha_rad = 3.0 * kDegToRad;            // the learned cone never shrinks below this
};

// Why B = 1 (the paper's two reasons, and the state with no contact to plan from).
enum class BCause { kNone = 0, kReach = 1, kFrictionCone = 2, kNoContact = 3, kSlip = 4, kHandFault = 5 };
inline constexpr std::array<std::string_view, 6> kBCauseNames{"none",       "reach", "friction_cone",
                                                              "no_contact", "slip",  "hand_fault"};
const char* to_string(BCause c);

// The grasp as the tactile pads and the hand FK measure it (eqs. 4-5).
struct GraspGeometry {
  bool valid = false;                                                          // both pads report a contact
  Eigen::Vector2d p1 = Eigen::Vector2d::Zero(), p2 = Eigen::Vector2d::Zero();  // contacts [m]
  Eigen::Vector2d pad_ab[2];  // the contact points in each distal frame [m]
  Eigen::Vector2d normal[2];  // inward pad normals at the contacts (world)
  double d_k_mm = 0.0;
};
GraspGeometry measure_grasp(const std::array<ContactEstimate, 2>& contact, const HandJoints& q);
// The angles beta_i between each pad's normal and the grasp line (eq. 11) [rad], and the
// direction of each sensed contact normal in the hand plane (pad 2's reversed, so that both
// point the same way across the grasp) [rad]. g must be valid.
std::array<double, 2> contact_betas(const GraspGeometry& g);
std::array<double, 2> contact_normal_directions(const GraspGeometry& g);

struct CheckerInput {
  std::array<ContactEstimate, 2> contact;  // from the tactile pads [left, right]
  HandJoints q;                            // measured joints
  HandJoints q_d;                          // the setpoint currently commanded
  double gamma_l_rad = 0.0;                // newest gamma^l(t - T^l) received
  double gamma_r_rad = 0.0;                // orientation estimate from this iteration's joints
  bool allow_rotation = true;              // false: force regulation only (grasp acquisition)
  // The hand has not reached the setpoint (HandDriver::behind()): no rotation step is planned
  // from it until it has; B and its latch are left as they are (the hand, not the grasp, waits).
  bool hand_behind = false;
  // The slip detector saw the object slide against the pads on this frame, while the hand
  // rotated in slip_direction (+1 / -1; 0 = the hand was not rotating).
  bool slip = false;
  double slip_direction = 0.0;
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
  double mu_hat = 0.0;  // the friction coefficient the cone now assumes (--mu until a slip teaches lower)
  IkStatus ik_left = IkStatus::kOk, ik_right = IkStatus::kOk;
  bool cone_violation = false;
  bool contacts_ok = false;
  bool latched = false;  // B held from an earlier refusal until the command reverses
};

struct CheckerOutput {
  HandJoints q_d;  // the setpoint to command
  bool b = false;  // 1 = the commanded movement is not valid
  BCause cause = BCause::kNone;
  double refused_direction = 0.0;     // with B = 1: sign of the refused rotation (+1 / -1)
  bool moved = false;                 // a new setpoint was produced (rotation or force-only)
  double applied_rotation_rad = 0.0;  // s_r Delta_gamma actually commanded (0 when refused)
  CheckerDiagnostics diag;
};

class Checker {
 public:
  explicit Checker(const CheckerParams& p) : params_(p) {}
  CheckerOutput step(const CheckerInput& in);
  const CheckerParams& params() const { return params_; }
  // The friction cone half-angle in force: atan(mu), or narrower once a slip has taught it.
  double alpha_rad() const;
  double mu_hat() const {
    return learned_ && learned_alpha_rad_ < std::atan(params_.mu)
               ? std::tan(learned_alpha_rad_ + params_.learned_cone_margin_rad)
               : params_.mu;
  }
  bool learned() const { return learned_; }
  double last_rotation_sign() const { return last_rotation_sign_; }
  // A new grasp of a possibly different object: what was learned about the last one is forgotten.
  void new_grasp();

  // Eq. (13) with the intended sign [mm] (public for tests).
  static double delta_d_mm(double e_n, double lambda_mm_per_n);

 private:
  struct Plan {
    HandJoints q_d;
    IkStatus ik[2];
    Eigen::Vector2d next[2];
    double d_next_mm;
  };
  Plan plan(const CheckerInput& in, const GraspGeometry& g, double phi, double rotation, double e_n,
            double required_margin_rad) const;
  bool rotation_frozen(const CheckerInput& in);
  void measure_angles(const GraspGeometry& g, CheckerDiagnostics& dg) const;
  void learn_beta_trend(const double (&beta)[2]);
  void predict_cone(const double (&beta)[2], double rotation, CheckerDiagnostics& dg);
  bool try_rotation(const CheckerInput& in, const GraspGeometry& g, double rotation, double e_n, CheckerOutput& out);
  void hold_force(const CheckerInput& in, const GraspGeometry& g, double rotation, double e_n, CheckerOutput& out);
  void learn_from_slip(const CheckerInput& in);

  CheckerParams params_;
  bool have_prev_beta_ = false;
  double prev_beta_[2] = {0, 0};
  // The larger beta of each of the last iterations: a slip is seen a frame or two after it
  // began, when the betas may already have fallen back.
  static constexpr int kBetaHistory = 4;
  double recent_beta_max_[kBetaHistory] = {0, 0, 0, 0};
  int recent_beta_count_ = 0;
  double prev_rotation_ = 0.0;       // rotation commanded at the previous iteration
  double beta_per_rad_[2] = {0, 0};  // learned d beta / d rotation
  bool trend_known_[2] = {false, false};
  // Direction of the rotation last refused by the cone test, kept until both betas are back
  // well inside the cone: a step the other way leaves the wall and always passes, so a wall
  // can never deadlock the grasp however noisy the learned trend is.
  double blocked_sign_ = 0.0;
  // The latched B episode: the refused direction (0 = none), why, and for how many
  // consecutive iterations the command has not been past gamma^r. A new episode starts the
  // count afresh by construction.
  struct Latch {
    double sign = 0.0;
    BCause cause = BCause::kNone;
    int near_side_iterations = 0;
  };
  Latch latch_;
  // The friction learned from slips in this grasp (learned_ false: the assumed mu).
  bool learned_ = false;
  double learned_alpha_rad_ = 0.0;
  double last_rotation_sign_ = 0.0;  // sign of the last rotation step made
};

}  // namespace telemanip::remote
