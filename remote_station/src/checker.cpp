#include "telemanip/remote/checker.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace telemanip::remote {

using Eigen::Vector2d;

namespace {
double angle_between(const Vector2d& a, const Vector2d& b) {
  return std::atan2(std::abs(a.x() * b.y() - a.y() * b.x()), a.dot(b));
}
constexpr FingerSide kSides[2] = {FingerSide::kLeft, FingerSide::kRight};
}  // namespace

double Checker::alpha_rad() const { return std::atan(params_.mu); }

double Checker::delta_d_mm(double e_n, double lambda) {
  if (e_n <= 0.0) return -2.0 * lambda * (std::abs(e_n) + e_n * e_n);
  return lambda * e_n;
}

Checker::Plan Checker::plan(const CheckerInput& in, const Vector2d& c, double d_k_m, double phi, double rotation,
                            const Vector2d pad_ab[2], double e_n) const {
  Plan p;
  // eqs. (6)-(9): auxiliary points on the circle of diameter d_k about C_k.
  const Vector2d u(std::cos(phi + rotation), std::sin(phi + rotation));
  const Vector2d aux[2] = {c - 0.5 * d_k_m * u, c + 0.5 * d_k_m * u};
  // eqs. (12)-(13): new distance [mm].
  p.d_next_mm = std::max(d_k_m * 1e3 + delta_d_mm(e_n, params_.lambda_mm_per_n), 1.0);
  for (int i = 0; i < 2; ++i) {
    // eq. (14): P_{i,k+1} = C_k + d_{k+1}/2 * delta_i.
    const Vector2d delta = (aux[i] - c).normalized();
    p.next[i] = c + 0.5 * p.d_next_mm * 1e-3 * delta;
    const IkResult ik = finger_ik(kSides[i], p.next[i], pad_ab[i], in.q[i], params_.joint_margin_rad);
    p.ik[i] = ik.status;
    // Incremental: move the setpoint by the joint change that moves the contact.
    p.q_d[i].proximal_rad = in.q_d[i].proximal_rad + (ik.q.proximal_rad - in.q[i].proximal_rad);
    p.q_d[i].distal_rad = in.q_d[i].distal_rad + (ik.q.distal_rad - in.q[i].distal_rad);
    if (p.ik[i] == IkStatus::kOk && !within_limits(p.q_d[i], 0.0)) p.ik[i] = IkStatus::kOutsideLimits;
  }
  return p;
}

CheckerOutput Checker::step(const CheckerInput& in) {
  CheckerOutput out;
  out.q_d = in.q_d;
  auto& dg = out.diag;
  dg.alpha_rad = alpha_rad();
  dg.f1_n = in.contact[0].force_n;
  dg.f2_n = in.contact[1].force_n;
  dg.f_k_n = 0.5 * (dg.f1_n + dg.f2_n);
  dg.contacts_ok = in.contact[0].valid && in.contact[1].valid;
  if (!dg.contacts_ok) {
    // No contact point to plan from: hold the setpoint and report the movement invalid.
    out.b = true;
    return out;
  }
  // Contact points P_i from the tactile barycentre through the hand FK; pad normals likewise.
  Vector2d pad_ab[2], normal[2];
  for (int i = 0; i < 2; ++i) {
    pad_ab[i] = pad_point_in_distal(in.contact[i].at.s_m);
    const Vector2d p = distal_to_world(kSides[i], in.q[i], pad_ab[i]);
    (i == 0 ? dg.p1 : dg.p2) = p;
    normal[i] = distal_dir_to_world(kSides[i], in.q[i], pad_normal_in_distal(in.contact[i].at.s_m));
  }
  // eqs. (4)-(5), phi.
  const Vector2d line = dg.p2 - dg.p1;
  const double d_k_m = line.norm();
  dg.d_k_mm = d_k_m * 1e3;
  const Vector2d c = dg.p1 + 0.5 * line;
  dg.phi_rad = std::atan2(line.y(), line.x());
  const Vector2d g = line / std::max(d_k_m, 1e-9);
  dg.beta1_rad = angle_between(normal[0], g);
  dg.beta2_rad = angle_between(normal[1], -g);
  const double beta[2] = {dg.beta1_rad, dg.beta2_rad};

  // Learn how beta changes per radian of commanded rotation, from the previous step (only
  // from steps large enough that texel noise does not dominate; clamped).
  if (have_prev_beta_ && std::abs(prev_rotation_) >= 0.25 * params_.dgamma_rad) {
    for (int i = 0; i < 2; ++i) {
      const double sample = std::clamp((beta[i] - prev_beta_[i]) / prev_rotation_, -params_.beta_trend_limit,
                                       params_.beta_trend_limit);
      beta_per_rad_[i] = trend_known_[i] ? (1.0 - params_.beta_trend_smoothing) * beta_per_rad_[i] +
                                               params_.beta_trend_smoothing * sample
                                         : sample;
      trend_known_[i] = true;
    }
  }
  have_prev_beta_ = true;
  prev_beta_[0] = beta[0];
  prev_beta_[1] = beta[1];

  // eq. (10), eq. (11).
  dg.s_r = in.allow_rotation ? -std::tanh(params_.tanh_scale_per_rad * (in.gamma_r_rad - in.gamma_l_rad)) : 0.0;
  const double rotation = dg.s_r * params_.dgamma_rad;
  const double e_n = dg.f_k_n - params_.f_d_n;

  // Friction-cone prediction for this rotation.
  const double pred[2] = {beta[0] + (trend_known_[0] ? beta_per_rad_[0] * rotation : 0.0),
                          beta[1] + (trend_known_[1] ? beta_per_rad_[1] * rotation : 0.0)};
  dg.beta1_pred_rad = pred[0];
  dg.beta2_pred_rad = pred[1];
  if (std::max(beta[0], beta[1]) < dg.alpha_rad - params_.cone_release_rad) blocked_sign_ = 0.0;
  // Back toward the orientation the grasp was acquired in (gamma^r = 0, inside the cone then)
  // is always a way off the wall too.
  const bool leaving_the_wall = blocked_sign_ * rotation < 0.0 || rotation * in.gamma_r_rad < 0.0;
  for (int i = 0; i < 2; ++i) {
    const bool increases = !trend_known_[i] || pred[i] > beta[i];
    if (rotation != 0.0 && !leaving_the_wall && pred[i] >= dg.alpha_rad && increases) dg.cone_violation = true;
  }
  if (dg.cone_violation) blocked_sign_ = rotation > 0.0 ? 1.0 : -1.0;

  const Plan rot = plan(in, c, d_k_m, dg.phi_rad, rotation, pad_ab, e_n);
  dg.ik_left = rot.ik[0];
  dg.ik_right = rot.ik[1];
  dg.d_next_mm = rot.d_next_mm;
  const bool reachable = rot.ik[0] == IkStatus::kOk && rot.ik[1] == IkStatus::kOk;
  if (reachable && !dg.cone_violation) {
    out.q_d = rot.q_d;
    out.moved = true;
    out.applied_rotation_rad = rotation;
    prev_rotation_ = rotation;
    return out;
  }
  // Not valid: B = 1, hold the orientation, but keep regulating the force if that is valid.
  out.b = rotation != 0.0 || !reachable;
  prev_rotation_ = 0.0;
  const Plan hold = plan(in, c, d_k_m, dg.phi_rad, 0.0, pad_ab, e_n);
  if (hold.ik[0] == IkStatus::kOk && hold.ik[1] == IkStatus::kOk) {
    out.q_d = hold.q_d;
    out.moved = true;
  }
  return out;
}

}  // namespace telemanip::remote
