#include "telemanip/remote/checker.hpp"

#include <algorithm>
#include <cmath>

#include "telemanip/remote/sdh2_geometry.hpp"

namespace telemanip::remote {

using Eigen::Vector2d;

namespace {
double angle_between(const Vector2d& a, const Vector2d& b) {
  return std::atan2(std::abs(a.x() * b.y() - a.y() * b.x()), a.dot(b));
}
constexpr FingerSide kSides[2] = {FingerSide::kLeft, FingerSide::kRight};

// Distance of a joint angle to the nearer of its limits [rad] (negative outside).
double limit_distance(double q_rad) {
  return std::min(q_rad - sdh2::kJointMin_rad, sdh2::kJointMax_rad - q_rad);
}

// The joint closest to its limit: its distance [rad] and its finger.
struct WorstJoint {
  double distance_rad = 1e9;
  int finger = 0;
};
WorstJoint worst_joint(const HandJoints& q) {
  WorstJoint w;
  for (int f = 0; f < 2; ++f) {
    for (double v : {q[f].proximal_rad, q[f].distal_rad}) {
      if (limit_distance(v) < w.distance_rad) w = {limit_distance(v), f};
    }
  }
  return w;
}

// A step may end where its worst joint keeps the required distance to its limit, or where
// its worst joint is no closer to a limit than the worst joint is now. So from every state
// the Checker can reach, the way back and the force-only step exist.
bool admissible(const WorstJoint& after, const WorstJoint& now, double required_rad) {
  return after.distance_rad >= required_rad || after.distance_rad >= now.distance_rad - 1e-12;
}
}  // namespace

const char* to_string(BCause c) {
  const auto i = static_cast<std::size_t>(c);
  return i < kBCauseNames.size() ? kBCauseNames[i].data() : "?";
}

GraspGeometry measure_grasp(const std::array<ContactEstimate, 2>& contact, const HandJoints& q) {
  GraspGeometry g;
  g.valid = contact[0].valid && contact[1].valid;
  if (!g.valid) return g;
  // Contact points P_i from the tactile barycentre through the hand FK; pad normals likewise.
  for (int i = 0; i < 2; ++i) {
    g.pad_ab[i] = pad_point_in_distal(contact[i].at.s_m);
    (i == 0 ? g.p1 : g.p2) = distal_to_world(kSides[i], q[i], g.pad_ab[i]);
    g.normal[i] = distal_dir_to_world(kSides[i], q[i], pad_normal_in_distal(contact[i].at.s_m));
  }
  g.d_k_mm = (g.p2 - g.p1).norm() * 1e3;  // eq. (4)
  return g;
}

std::array<double, 2> contact_betas(const GraspGeometry& g) {
  const Vector2d line = g.p2 - g.p1;
  const Vector2d unit = line / std::max(line.norm(), 1e-9);
  return {angle_between(g.normal[0], unit), angle_between(g.normal[1], -unit)};
}

std::array<double, 2> contact_normal_directions(const GraspGeometry& g) {
  return {std::atan2(g.normal[0].y(), g.normal[0].x()), std::atan2(-g.normal[1].y(), -g.normal[1].x())};
}

double Checker::alpha_rad() const {
  const double assumed = std::atan(params_.mu);
  return learned_ ? std::min(assumed, learned_alpha_rad_) : assumed;
}

void Checker::new_grasp() {
  learned_ = false;
  have_prev_beta_ = false;
  trend_known_[0] = trend_known_[1] = false;
  beta_per_rad_[0] = beta_per_rad_[1] = 0.0;
  blocked_sign_ = last_rotation_sign_ = 0.0;
  latch_ = {};
  prev_rotation_ = 0.0;
  recent_beta_count_ = 0;
}

// A slip: the grasp's friction is below the betas just measured. The cone shrinks to the
// median of the recent larger betas less the margin (never growing, never below min_alpha_rad),
// the trends learned from slipping steps are dropped, and B latches against the direction
// that slipped until the command turns back. Repeated alarms while the latch holds (the object
// settling back into the cone) teach nothing new.
void Checker::learn_from_slip(const CheckerInput& in) {
  const double direction = in.slip_direction != 0.0 ? in.slip_direction : last_rotation_sign_;
  const bool same_episode = latch_.cause == BCause::kSlip && latch_.sign == direction;
  if (!same_episode && recent_beta_count_ > 0) {
    // The median of the recent betas: a single frame's beta can be off by a few degrees.
    const int n = std::min(recent_beta_count_, kBetaHistory);
    double sorted[kBetaHistory];
    std::copy(recent_beta_max_, recent_beta_max_ + n, sorted);
    std::sort(sorted, sorted + n);
    const double slipped_at = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
    const double alpha = std::max(slipped_at - params_.learned_cone_margin_rad, params_.min_alpha_rad);
    learned_alpha_rad_ = learned_ ? std::min(learned_alpha_rad_, alpha) : alpha;
    learned_ = true;
  }
  trend_known_[0] = trend_known_[1] = false;
  have_prev_beta_ = false;  // no trend sample across the slip
  if (direction != 0.0) {
    latch_ = {direction, BCause::kSlip};
    blocked_sign_ = direction;
  }
}

double Checker::delta_d_mm(double e_n, double lambda) {
  if (e_n <= 0.0) return -2.0 * lambda * (std::abs(e_n) + e_n * e_n);
  return lambda * e_n;
}

Checker::Plan Checker::plan(const CheckerInput& in, const GraspGeometry& g, double phi, double rotation, double e_n,
                            double required_margin_rad) const {
  Plan p;
  const double d_k_m = g.d_k_mm * 1e-3;
  const Vector2d c = 0.5 * (g.p1 + g.p2);  // eq. (5)
  // eqs. (6)-(9): auxiliary points on the circle of diameter d_k about C_k.
  const Vector2d u(std::cos(phi + rotation), std::sin(phi + rotation));
  const Vector2d aux[2] = {c - 0.5 * d_k_m * u, c + 0.5 * d_k_m * u};
  // eqs. (12)-(13): new distance [mm].
  p.d_next_mm = std::max(g.d_k_mm + delta_d_mm(e_n, params_.lambda_mm_per_n), 1.0);
  HandJoints q_ik = in.q;
  bool no_solution[2] = {false, false};
  for (int i = 0; i < 2; ++i) {
    // eq. (14): P_{i,k+1} = C_k + d_{k+1}/2 * delta_i.
    const Vector2d delta = (aux[i] - c).normalized();
    p.next[i] = c + 0.5 * p.d_next_mm * 1e-3 * delta;
    const IkResult ik = finger_ik(kSides[i], p.next[i], g.pad_ab[i], in.q[i], 0.0);
    no_solution[i] = ik.status == IkStatus::kNoSolution;
    if (!no_solution[i]) q_ik[i] = ik.q;
    // Incremental: move the setpoint by the joint change that moves the contact.
    p.q_d[i].proximal_rad = in.q_d[i].proximal_rad + (q_ik[i].proximal_rad - in.q[i].proximal_rad);
    p.q_d[i].distal_rad = in.q_d[i].distal_rad + (q_ik[i].distal_rad - in.q[i].distal_rad);
    p.ik[i] = IkStatus::kOk;
  }
  // The joints the IK reaches must keep the margin (or not lose ground), and the commanded
  // ones must stay inside the hard limits (or not lose ground).
  const WorstJoint measured = worst_joint(q_ik), commanded = worst_joint(p.q_d);
  if (!admissible(measured, worst_joint(in.q), required_margin_rad)) p.ik[measured.finger] = IkStatus::kOutsideLimits;
  if (!admissible(commanded, worst_joint(in.q_d), 0.0)) p.ik[commanded.finger] = IkStatus::kOutsideLimits;
  for (int i = 0; i < 2; ++i) {
    if (no_solution[i]) p.ik[i] = IkStatus::kNoSolution;
  }
  return p;
}

// True while a latched B episode freezes the rotation. The latch ends when the command
// reverses past the release deadband (then the step back retraces valid ground), or when it
// has stood at or behind gamma^r for the dwell: it then asks for no movement in the refused
// direction, and holding still is possible. A command still pushing, however slightly, never
// releases, so the wall's pull on the operator cannot split one push into several episodes.
bool Checker::rotation_frozen(const CheckerInput& in) {
  if (latch_.sign == 0.0) return false;
  const double toward_command = latch_.sign * (in.gamma_l_rad - in.gamma_r_rad);
  latch_.near_side_iterations = toward_command <= 0.0 ? latch_.near_side_iterations + 1 : 0;
  if (toward_command < -params_.release_deadband_rad || !in.allow_rotation ||
      latch_.near_side_iterations >= params_.release_dwell_iterations) {
    latch_ = {};
    return false;
  }
  return true;
}

// The grasp line, its angle phi and the betas of eq. (11) from the measured contacts.
void Checker::measure_angles(const GraspGeometry& g, CheckerDiagnostics& dg) const {
  dg.p1 = g.p1;
  dg.p2 = g.p2;
  const Vector2d line = g.p2 - g.p1;
  dg.d_k_mm = g.d_k_mm;
  dg.phi_rad = std::atan2(line.y(), line.x());
  const auto beta = contact_betas(g);
  dg.beta1_rad = beta[0];
  dg.beta2_rad = beta[1];
}

// Learns how beta changes per radian of commanded rotation, from the previous step (only from
// steps large enough that texel noise does not dominate; clamped).
void Checker::learn_beta_trend(const double (&beta)[2]) {
  if (have_prev_beta_ && std::abs(prev_rotation_) >= 0.25 * params_.dgamma_rad) {
    for (int i = 0; i < 2; ++i) {
      const double sample =
          std::clamp((beta[i] - prev_beta_[i]) / prev_rotation_, -params_.beta_trend_limit, params_.beta_trend_limit);
      beta_per_rad_[i] = trend_known_[i] ? (1.0 - params_.beta_trend_smoothing) * beta_per_rad_[i] +
                                               params_.beta_trend_smoothing * sample
                                         : sample;
      trend_known_[i] = true;
    }
  }
  have_prev_beta_ = true;
  prev_beta_[0] = beta[0];
  prev_beta_[1] = beta[1];
  recent_beta_max_[recent_beta_count_++ % kBetaHistory] = std::max(beta[0], beta[1]);
}

// The friction-cone prediction for this rotation; sets dg.cone_violation and remembers the
// blocked direction until both betas are back well inside the cone.
void Checker::predict_cone(const double (&beta)[2], double rotation, CheckerDiagnostics& dg) {
  const double pred[2] = {beta[0] + (trend_known_[0] ? beta_per_rad_[0] * rotation : 0.0),
                          beta[1] + (trend_known_[1] ? beta_per_rad_[1] * rotation : 0.0)};
  dg.beta1_pred_rad = pred[0];
  dg.beta2_pred_rad = pred[1];
  // A step against the refused direction retraces valid ground: it is judged before the
  // refusal may be forgotten, so the step back is never refused (never jam).
  const bool retracing = blocked_sign_ * rotation < 0.0;
  // The refused direction is forgotten once both betas are well inside the cone, only while
  // both trends are known (without a trend every step counts as increasing beta, so the way
  // back must stay open: a beta that flickers inside for one frame after a slip, when the
  // trends were dropped, would otherwise close both directions), and never while a refusal is
  // latched: else a latch that outlived its blocked direction released onto a cone check.
  if (std::max(beta[0], beta[1]) < dg.alpha_rad - params_.cone_release_rad && trend_known_[0] && trend_known_[1] &&
      latch_.sign == 0.0)
    blocked_sign_ = 0.0;
  for (int i = 0; i < 2; ++i) {
    // Without a learned trend a step is taken to increase beta (the cautious reading).
    const bool increases = !trend_known_[i] || pred[i] > beta[i];
    if (rotation != 0.0 && !retracing && pred[i] >= dg.alpha_rad && increases) dg.cone_violation = true;
  }
  if (dg.cone_violation) blocked_sign_ = rotation > 0.0 ? 1.0 : -1.0;
}

// A rotation step; true when it is reachable and inside the cone (out then holds it), else
// the refusal is latched with its cause.
bool Checker::try_rotation(const CheckerInput& in, const GraspGeometry& g, double rotation, double e_n,
                           CheckerOutput& out) {
  auto& dg = out.diag;
  const Plan rot = plan(in, g, dg.phi_rad, rotation, e_n, params_.joint_margin_rad + params_.rotation_reserve_rad);
  dg.ik_left = rot.ik[0];
  dg.ik_right = rot.ik[1];
  dg.d_next_mm = rot.d_next_mm;
  const bool reachable = rot.ik[0] == IkStatus::kOk && rot.ik[1] == IkStatus::kOk;
  if (reachable && !dg.cone_violation) {
    out.q_d = rot.q_d;
    out.moved = true;
    out.applied_rotation_rad = rotation;
    prev_rotation_ = rotation;
    last_rotation_sign_ = rotation > 0.0 ? 1.0 : -1.0;
    return true;
  }
  // Refused: B latched for this push.
  latch_ = {rotation > 0.0 ? 1.0 : -1.0, reachable ? BCause::kFrictionCone : BCause::kReach};
  return false;
}

// No rotation now (refused, frozen, or none asked): B = 1 while an episode is latched; the
// force is regulated with a force-only step whenever that is valid.
void Checker::hold_force(const CheckerInput& in, const GraspGeometry& g, double rotation, double e_n,
                         CheckerOutput& out) {
  auto& dg = out.diag;
  out.b = latch_.sign != 0.0;
  out.cause = out.b ? latch_.cause : BCause::kNone;
  out.refused_direction = latch_.sign;
  prev_rotation_ = 0.0;
  const Plan hold = plan(in, g, dg.phi_rad, 0.0, e_n, params_.joint_margin_rad);
  if (rotation == 0.0) {
    dg.ik_left = hold.ik[0];
    dg.ik_right = hold.ik[1];
    dg.d_next_mm = hold.d_next_mm;
  }
  if (hold.ik[0] == IkStatus::kOk && hold.ik[1] == IkStatus::kOk) {
    out.q_d = hold.q_d;
    out.moved = true;
  }
}

CheckerOutput Checker::step(const CheckerInput& in) {
  CheckerOutput out;
  out.q_d = in.q_d;
  auto& dg = out.diag;
  if (in.slip && in.allow_rotation) learn_from_slip(in);
  dg.alpha_rad = alpha_rad();
  dg.mu_hat = mu_hat();
  dg.f1_n = in.contact[0].force_n;
  dg.f2_n = in.contact[1].force_n;
  dg.f_k_n = 0.5 * (dg.f1_n + dg.f2_n);
  const GraspGeometry g = measure_grasp(in.contact, in.q);
  dg.contacts_ok = g.valid;
  if (!g.valid) {
    // No contact point to plan from: hold the setpoint and report the movement invalid.
    out.b = true;
    out.cause = BCause::kNoContact;
    return out;
  }
  measure_angles(g, dg);
  const double beta[2] = {dg.beta1_rad, dg.beta2_rad};
  learn_beta_trend(beta);

  // eq. (10) with a deadband, eq. (11).
  const double error_rad = in.gamma_r_rad - in.gamma_l_rad;
  dg.s_r = in.allow_rotation && std::abs(error_rad) >= params_.sr_deadband_rad
               ? -std::tanh(params_.tanh_scale_per_rad * error_rad)
               : 0.0;
  const double e_n = dg.f_k_n - params_.f_d_n;
  const bool frozen = rotation_frozen(in);
  dg.latched = frozen;
  const double rotation = frozen || in.hand_behind ? 0.0 : dg.s_r * params_.dgamma_rad;
  predict_cone(beta, rotation, dg);
  if (rotation != 0.0 && try_rotation(in, g, rotation, e_n, out)) return out;
  hold_force(in, g, rotation, e_n, out);
  return out;
}

}  // namespace telemanip::remote
