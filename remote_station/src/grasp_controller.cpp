#include "telemanip/remote/grasp_controller.hpp"

#include <algorithm>
#include <cmath>

#include "telemanip/common/clock.hpp"

namespace telemanip::remote {

using protocol::GraspState;

GraspController::GraspController(const RemoteStationConfig& cfg)
    : cfg_(cfg),
      checker_(cfg.checker),
      sequencer_({cfg.checker.f_d_n, cfg.settle_band_n, cfg.settle_iterations, cfg.contact_loss_s}),
      slip_detector_(cfg.slip) {}

double GraspController::gamma_r_rad() const {
  return sequencer_.holding_or_lost() ? estimator_.value(cfg_.estimator) : 0.0;
}

GraspDecision GraspController::decide(const GraspInput& in, RemotePort& port) {
  GraspDecision d;
  d.out.q_d = in.q_d;
  d.out.diag.f1_n = in.contact[0].force_n;
  d.out.diag.f2_n = in.contact[1].force_n;
  d.out.diag.f_k_n = 0.5 * (d.out.diag.f1_n + d.out.diag.f2_n);
  d.out.diag.alpha_rad = checker_.alpha_rad();
  switch (sequencer_.state()) {
    case GraspState::kIdle:
    case GraspState::kClosing:
      d = close_fingers(in, d);
      break;
    case GraspState::kRaisingForce:
      d = raise_force(in, d);
      break;
    case GraspState::kHolding:
    case GraspState::kLost:
      d = hold(in, d, port);
      break;
    case GraspState::kCount:
      d.out.b = true;
      break;
  }
  last_d_k_mm_ = d.out.diag.d_k_mm;
  return d;
}

// a2: each finger closes (constant distal tilt) until its pad reports contact.
GraspDecision GraspController::close_fingers(const GraspInput& in, GraspDecision d) {
  HandJoints target = in.q_d;
  int touching = 0;
  for (int f = 0; f < 2; ++f) {
    if (in.contact[f].force_n >= cfg_.contact_force_n) {
      ++touching;
      continue;
    }
    target[f].proximal_rad += cfg_.close_rate_rad_s * cfg_.checker_period_s;
    target[f].distal_rad = cfg_.pregrasp_tilt_rad - target[f].proximal_rad;
  }
  d.post_targets = true;
  d.targets = target;
  sequencer_.closed(touching);
  return d;
}

// a3: the Checker's force regulation alone (no rotation) up to f_d; settled -> holding.
GraspDecision GraspController::raise_force(const GraspInput& in, GraspDecision d) {
  CheckerInput c;
  c.contact = in.contact;
  c.q = in.q;
  c.q_d = in.q_d;
  c.allow_rotation = false;
  d.out = checker_.step(c);
  if (d.out.moved) {
    d.post_targets = true;
    d.targets = d.out.q_d;
  }
  if (sequencer_.force_raised(d.out.diag.f_k_n)) {
    estimator_.reset(in.q);
    checker_.new_grasp();
    slip_detector_ = SlipDetector(cfg_.slip);
    steps_count_ = 0;
    d.acquired = true;
  }
  d.out.b = false;
  return d;
}

// a4: the paper's loop. LOST = a pad below contact_force_n for longer than contact_loss_s:
// B = 1 (no_contact) and no rotation; the force-only step still runs, so an object still
// between the pads is squeezed back to f_d, and nothing closes on a pad that touches nothing.
// The state returns to HOLDING as soon as both pads report contact again.
GraspDecision GraspController::hold(const GraspInput& gin, GraspDecision d, RemotePort& port) {
  CheckerInput in;
  in.contact = gin.contact;
  in.q = gin.q;
  in.q_d = gin.q_d;
  const GraspGeometry grasp = measure_grasp(in.contact, in.q);
  estimator_.observe(in.q, grasp.valid ? grasp.d_k_mm : last_d_k_mm_);
  watch_for_slip(grasp, gin, in, d);
  in.gamma_r_rad = estimator_.value(cfg_.estimator);
  // A faulted operator device sends no intent: its gamma^l is treated like a stale one.
  const bool no_intent = gin.command_stale || gin.operator_device_fault;
  in.gamma_l_rad = gin.have_command ? port.target(in.gamma_r_rad, cfg_.checker_period_s, no_intent) : 0.0;
  const bool both_touching =
      in.contact[0].force_n >= cfg_.contact_force_n && in.contact[1].force_n >= cfg_.contact_force_n;
  sequencer_.held(both_touching, gin.now_ns);
  const bool lost = sequencer_.state() == GraspState::kLost;
  in.allow_rotation = gin.have_command && !lost && !gin.operator_device_fault;
  in.hand_behind = gin.hand_behind;
  d.out = checker_.step(in);
  if (lost) {
    d.out.b = true;
    d.out.cause = BCause::kNoContact;
    d.out.refused_direction = 0.0;
  }
  if (d.out.moved) {
    d.post_targets = true;
    d.targets = d.out.q_d;
  }
  if (gin.have_command) port.moved(d.out.applied_rotation_rad);
  estimator_.add_step(d.out.applied_rotation_rad);
  steps_history_[steps_count_++ % steps_history_.size()] = {gin.now_ns, estimator_.steps_rad()};
  d.holding_stage = true;
  return d;
}

// The slip detector on each new tactile frame (never twice on one). With slip_response, a
// slip re-bases gamma^r by the angle the object lost and tells the Checker.
void GraspController::watch_for_slip(const GraspGeometry& grasp, const GraspInput& gin, CheckerInput& in,
                                     GraspDecision& d) {
  if (!grasp.valid) return;
  const auto psi = contact_normal_directions(grasp);
  d.psi_rad = {psi[0], psi[1]};
  if (gin.frame_stamp_ns == observed_stamp_ns_) return;
  observed_stamp_ns_ = gin.frame_stamp_ns;
  const auto beta = contact_betas(grasp);
  // The normals in this frame turned with the steps the hand had made when it was taken.
  const double steps =
      gin.actuation_lag_s > 0.0 ? steps_at(gin.frame_stamp_ns - s_to_ns(gin.actuation_lag_s)) : estimator_.steps_rad();
  const SlipVerdict v = slip_detector_.observe(gin.frame_stamp_ns, psi, std::max(beta[0], beta[1]), steps);
  d.slip_observed = true;
  d.slip_residual_rad = v.residual_rad;
  if (!v.slip && !v.settled) return;
  d.slip_alarm = v.slip;
  if (!cfg_.slip_response) return;
  estimator_.rebase(v.lost_rad);
  slip_detector_.steps_moved(v.lost_rad);
  for (auto& s : steps_history_) s.steps_rad += v.lost_rad;  // the same basis as the estimator's
  if (!v.slip) return;  // the object settling after the last slip: gamma^r follows, nothing more
  in.slip = true;
  // The object fell behind the command (residual < 0): the positive push is what slipped.
  in.slip_direction = -v.direction;
}

// The steps as they were at t_ns (the newest entry at or before it; the oldest kept if none).
double GraspController::steps_at(std::int64_t t_ns) const {
  const std::size_t n = std::min(steps_count_, steps_history_.size());
  if (n == 0) return estimator_.steps_rad();
  for (std::size_t k = 0; k < n; ++k) {
    const StepsAt& s = steps_history_[(steps_count_ - 1 - k) % steps_history_.size()];
    if (s.t_ns <= t_ns) return s.steps_rad;
  }
  return steps_history_[(steps_count_ - n) % steps_history_.size()].steps_rad;
}

}  // namespace telemanip::remote
