#include "telemanip/remote/slip_detector.hpp"

#include <algorithm>
#include <cmath>

#include "telemanip/common/clock.hpp"

namespace telemanip::remote {

double SlipDetector::follow_ratio() const {
  // Least squares of psi against the steps within each stretch of consecutive in-cone frames,
  // pooled over the stretches (each with its own intercept), shrunk toward the prior by
  // prior_weight_rad2 (as if that much spread of steps had already followed at the prior):
  // k = (Sxy + k0 w) / (Sxx + w). An offset between two stretches (the object gone elsewhere
  // unseen, the contact settling after the grasp) is no slope, so k cannot collapse after an
  // unseen slip.
  const Stretch::Centred now = stretch_.centred();
  return (pooled_sxy_ + now.sxy + params_.prior_follow * params_.prior_weight_rad2) /
         (pooled_sxx_ + now.sxx + params_.prior_weight_rad2);
}

SlipDetector::Stretch::Centred SlipDetector::Stretch::centred() const {
  if (n < 2) return {};
  return {sum_xy - sum_x * sum_y / n, sum_xx - sum_x * sum_x / n};
}

void SlipDetector::learn(double psi_rad, double steps_rad, bool near_cone) {
  // Only frames inside every cone (no contact can slide there), so that a slip never teaches
  // the detector that the normals do not follow; a frame near the cone ends the stretch.
  if (near_cone) {
    end_stretch();
    return;
  }
  stretch_.n += 1.0;
  stretch_.sum_x += steps_rad;
  stretch_.sum_y += psi_rad;
  stretch_.sum_xy += steps_rad * psi_rad;
  stretch_.sum_xx += steps_rad * steps_rad;
}

void SlipDetector::end_stretch() {
  const Stretch::Centred c = stretch_.centred();
  pooled_sxy_ += c.sxy;
  pooled_sxx_ += c.sxx;
  stretch_ = {};
}

void SlipDetector::new_reference(std::int64_t stamp_ns, double steps_rad) {
  psi_ref_ = psi_unwrapped_;
  steps_ref_ = steps_rad;
  history_[0] = {stamp_ns, 0.0, 0.0, steps_rad};
  count_ = 1;
}

SlipVerdict SlipDetector::observe(std::int64_t stamp_ns, const std::array<double, 2>& psi_rad, double beta_max_rad,
                                  double steps_rad) {
  SlipVerdict v;
  if (!started_) {
    started_ = true;
    psi_last_ = psi_rad;
    psi_unwrapped_ = {0.0, 0.0};
  }
  // Each normal's turn since the first frame, unwrapped frame to frame (a frame never turns half a circle).
  for (std::size_t i = 0; i < 2; ++i) {
    psi_unwrapped_[i] += std::remainder(psi_rad[i] - psi_last_[i], 2.0 * kPi);
    psi_last_[i] = psi_rad[i];
  }
  const double psi = 0.5 * (psi_unwrapped_[0] + psi_unwrapped_[1]);
  const double k = follow_ratio();
  const bool near_cone = beta_max_rad >= params_.min_beta_rad;
  v.watching = k >= params_.min_follow && near_cone;
  learn(psi, steps_rad, near_cone);
  if (!v.watching || count_ == 0) {
    new_reference(stamp_ns, steps_rad);
    return v;
  }
  // Each pad's residual; the object's turn is what both pads see. A rigid object that turns
  // between the pads turns both normals alike, while a contact that rocks onto a pad's edge at
  // the cone's edge turns one pad's normal alone (measured on box_heavy, mu 1.0: one normal
  // 3.5 deg off the true angle, the other on it), so the residual is the smaller of the two
  // when they agree in sign, and 0 when they do not.
  const double moved = k * (steps_rad - steps_ref_);
  const double r0 = (psi_unwrapped_[0] - psi_ref_[0]) - moved, r1 = (psi_unwrapped_[1] - psi_ref_[1]) - moved;
  const double raw = r0 * r1 <= 0.0 ? 0.0 : std::copysign(std::min(std::abs(r0), std::abs(r1)), r0);
  // The median of this residual and the two before it (fewer just after the reference).
  double median = raw;
  if (count_ >= 2) {
    const double a = raw, b = back(0).raw_rad, c = count_ == 2 ? b : back(1).raw_rad;
    median = std::max(std::min(a, b), std::min(std::max(a, b), c));
  }
  history_[count_ % kHistory] = {stamp_ns, raw, median, steps_rad};
  ++count_;
  v.residual_rad = median;
  // The baseline: the median residual of the earlier samples within the window, so that a
  // flicker that came and went inside it (a plateau of up to a third of it) is not a step.
  std::array<double, kHistory> window{};
  std::size_t n = 0, oldest = 1, oldest_creep = 1;
  for (std::size_t j = 1; j < std::min(count_, kHistory); ++j) {
    const std::int64_t age_ns = stamp_ns - back(j).stamp_ns;
    if (age_ns > s_to_ns(params_.creep_window_s) + s_to_ns(1e-4)) break;
    oldest_creep = j;
    if (age_ns > s_to_ns(params_.window_s) + s_to_ns(1e-4)) continue;
    oldest = j;
    window[n++] = back(j).median_rad;
  }
  if (n == 0) window[n++] = back(1).median_rad;
  std::nth_element(window.begin(), window.begin() + n / 2, window.begin() + n);
  const double change = median - window[n / 2];
  const double rotated = steps_rad - back(oldest).steps_rad;
  // Both need the hand to have rotated within the window: a still hand raises no alarm.
  const bool fast = std::abs(change) > params_.fast_threshold_rad && change * rotated < 0.0;
  // The creep rule looks further back for the rotation: a slip at the cone's edge often shows
  // in full only after the Checker refused the next step and the hand stopped.
  const double rotated_creep = steps_rad - back(oldest_creep).steps_rad;
  const bool creep = std::abs(median) > params_.creep_threshold_rad && rotated_creep != 0.0 &&
                     median * (steps_rad - steps_ref_) < 0.0 && median * rotated_creep < 0.0;
  if (fast || creep) {
    v.slip = true;
    v.lost_rad = median / k;
    v.direction = median > 0.0 ? 1.0 : -1.0;
    settle_until_ns_ = stamp_ns + s_to_ns(params_.settle_s);
    settle_direction_ = v.direction;
    new_reference(stamp_ns, steps_rad);
    return v;
  }
  // After a slip the object often goes on sliding the same way for a while with the hand
  // still (the Checker refused the next step): measured on a 44 mm box at mu 0.4, 0.4 deg in
  // the second after the alarm. That is no new slip (no alarm, no B), but gamma^r must follow it.
  const bool still = std::abs(steps_rad - steps_ref_) < 1e-9;
  if (stamp_ns <= settle_until_ns_ && still && median * settle_direction_ > params_.settle_threshold_rad) {
    v.settled = true;
    v.lost_rad = median / k;
    new_reference(stamp_ns, steps_rad);
  }
  return v;
}

}  // namespace telemanip::remote
