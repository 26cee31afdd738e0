#include "telemanip/remote/slip_detector.hpp"

#include <algorithm>
#include <cmath>

#include "telemanip/common/clock.hpp"

namespace telemanip::remote {

double SlipDetector::follow_ratio() const {
  // Least squares with an intercept (the contact settles just after the grasp, which offsets
  // psi): k = cov(psi, steps) / var(steps); the prior until the steps have spread.
  if (samples_ < 10) return params_.prior_follow;
  const double n = static_cast<double>(samples_);
  const double var = sum_steps_sq_ / n - (sum_steps_ / n) * (sum_steps_ / n);
  if (var < params_.min_spread_rad2) return params_.prior_follow;
  return (sum_psi_steps_ / n - (sum_psi_ / n) * (sum_steps_ / n)) / var;
}

void SlipDetector::learn(double psi_rad, double steps_rad) {
  ++samples_;
  sum_psi_ += psi_rad;
  sum_steps_ += steps_rad;
  sum_psi_steps_ += psi_rad * steps_rad;
  sum_steps_sq_ += steps_rad * steps_rad;
}

void SlipDetector::new_reference(std::int64_t stamp_ns, double psi_rad, double steps_rad) {
  psi_ref_ = psi_rad;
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
  // k is learned only inside every cone (no contact can slide there), so that a slip never
  // teaches the detector that the normals do not follow.
  if (!near_cone) learn(psi, steps_rad);
  if (!v.watching || count_ == 0) {
    new_reference(stamp_ns, psi, steps_rad);
    return v;
  }
  const double raw = (psi - psi_ref_) - k * (steps_rad - steps_ref_);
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
  std::size_t n = 0, oldest = 1;
  for (std::size_t j = 1; j < std::min(count_, kHistory); ++j) {
    if (stamp_ns - back(j).stamp_ns > s_to_ns(params_.window_s) + s_to_ns(1e-4)) break;
    oldest = j;
    window[n++] = back(j).median_rad;
  }
  if (n == 0) window[n++] = back(1).median_rad;
  std::nth_element(window.begin(), window.begin() + n / 2, window.begin() + n);
  const double change = median - window[n / 2];
  const double rotated = steps_rad - back(oldest).steps_rad;
  // Both need the hand to have rotated within the window: a still hand raises no alarm.
  const bool fast = std::abs(change) > params_.fast_threshold_rad && change * rotated < 0.0;
  const bool creep = std::abs(median) > params_.creep_threshold_rad && rotated != 0.0 &&
                     median * (steps_rad - steps_ref_) < 0.0 && median * rotated < 0.0;
  if (!fast && !creep) return v;
  v.slip = true;
  v.lost_rad = median / k;
  v.direction = median > 0.0 ? 1.0 : -1.0;
  new_reference(stamp_ns, psi, steps_rad);
  return v;
}

}  // namespace telemanip::remote
