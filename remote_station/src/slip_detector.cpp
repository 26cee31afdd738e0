#include "telemanip/remote/slip_detector.hpp"

#include <algorithm>
#include <cmath>

#include "telemanip/common/clock.hpp"

namespace telemanip::remote {

void SlipDetector::reset(std::int64_t stamp_ns, const std::array<double, 2>& psi_rad, double commanded_rad) {
  have_ref_ = true;
  psi_ref_ = psi_rad;
  psi_last_ = psi_rad;
  psi_unwrapped_ = psi_rad;
  commanded_ref_ = commanded_rad;
  history_[0] = {stamp_ns, 0.0, 0.0, commanded_rad};
  count_ = 1;
}

SlipVerdict SlipDetector::observe(std::int64_t stamp_ns, const std::array<double, 2>& psi_rad, double commanded_rad) {
  SlipVerdict v;
  if (!have_ref_) {
    reset(stamp_ns, psi_rad, commanded_rad);
    return v;
  }
  // The normals' turn since the reference, unwrapped frame to frame (a frame never turns half a circle).
  double turned = 0.0;
  for (std::size_t i = 0; i < 2; ++i) {
    psi_unwrapped_[i] += std::remainder(psi_rad[i] - psi_last_[i], 2.0 * kPi);
    psi_last_[i] = psi_rad[i];
    turned += 0.5 * (psi_unwrapped_[i] - psi_ref_[i]);
  }
  const double raw = turned - (commanded_rad - commanded_ref_);
  // The median of this residual and the two before it (fewer just after the reference).
  double median = raw;
  if (count_ >= 2) {
    double a = raw, b = back(0).raw_rad, c = back(1).raw_rad;
    if (count_ == 2) c = b;
    median = std::max(std::min(a, b), std::min(std::max(a, b), c));
  }
  history_[count_ % kHistory] = {stamp_ns, raw, median, commanded_rad};
  ++count_;
  v.residual_rad = median;
  // The oldest sample within the window.
  const Sample* start = &back(1);
  for (std::size_t k = 1; k < std::min(count_, kHistory); ++k) {
    if (stamp_ns - back(k).stamp_ns > s_to_ns(params_.window_s) + s_to_ns(1e-4)) break;
    start = &back(k);
  }
  const double change = median - start->median_rad;
  const double rotated = commanded_rad - start->commanded_rad;
  const bool fast = std::abs(change) > params_.fast_threshold_rad && change * rotated < 0.0;
  const bool creep =
      std::abs(median) > params_.creep_threshold_rad && median * (commanded_rad - commanded_ref_) < 0.0;
  if (!fast && !creep) return v;
  v.slip = true;
  v.lost_rad = median;
  v.direction = median > 0.0 ? 1.0 : -1.0;
  reset(stamp_ns, psi_rad, commanded_rad);
  return v;
}

}  // namespace telemanip::remote
