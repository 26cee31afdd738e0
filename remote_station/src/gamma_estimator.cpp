#include "telemanip/remote/gamma_estimator.hpp"

#include <algorithm>
#include <cmath>

#include "telemanip/common/units.hpp"

namespace telemanip::remote {

double GammaEstimator::eq15(const HandJoints& q0, const HandJoints& q, double d_k_mm, double radius_m) {
  if (!(d_k_mm > 1.0)) return 0.0;
  const auto sum_change = [&](int f) {
    return (q0[f].proximal_rad - q[f].proximal_rad) + (q0[f].distal_rad - q[f].distal_rad);
  };
  return (radius_m * 1e3 / d_k_mm) * (sum_change(1) - sum_change(0));
}

void GammaEstimator::reset(const HandJoints& q_at_grasp) {
  q0_ = q_at_grasp;
  eq15_rad_ = 0.0;
  eq15_offset_rad_ = 0.0;
  sum_eq15_steps_ = sum_steps_sq_ = 0.0;
  steps_rad_ = 0.0;
  initialised_ = true;
}

void GammaEstimator::observe(const HandJoints& q, double d_k_mm) {
  if (!initialised_) return;
  eq15_rad_ = eq15(q0_, q, d_k_mm, radius_m_) + eq15_offset_rad_;
  sum_eq15_steps_ += eq15_rad_ * steps_rad_;
  sum_steps_sq_ += steps_rad_ * steps_rad_;
}

double GammaEstimator::eq15_scale() const {
  // As much spread as 40 samples (2 s of Checker iterations) 2 deg from the grasp pose.
  constexpr double kMinSpread_rad2 = 40.0 * (2.0 * kDegToRad) * (2.0 * kDegToRad);
  if (sum_steps_sq_ < kMinSpread_rad2) return 1.0;
  return std::clamp(sum_eq15_steps_ / sum_steps_sq_, 0.5, 8.0);
}

void GammaEstimator::rebase(double correction_rad) {
  if (!initialised_) return;
  const double eq15_correction = eq15_scale() * correction_rad;
  eq15_offset_rad_ += eq15_correction;
  eq15_rad_ += eq15_correction;
  steps_rad_ += correction_rad;
}

void GammaEstimator::add_step(double applied_rotation_rad) {
  if (!initialised_) return;
  steps_rad_ += applied_rotation_rad;
}

}  // namespace telemanip::remote
