#include "telemanip/remote/gamma_estimator.hpp"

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
  steps_rad_ = 0.0;
  initialised_ = true;
}

void GammaEstimator::observe(const HandJoints& q, double d_k_mm) {
  if (initialised_) eq15_rad_ = eq15(q0_, q, d_k_mm, radius_m_) + eq15_offset_rad_;
}

void GammaEstimator::rebase(double correction_rad) {
  if (!initialised_) return;
  eq15_offset_rad_ += correction_rad;
  eq15_rad_ += correction_rad;
  steps_rad_ += correction_rad;
}

void GammaEstimator::add_step(double applied_rotation_rad) {
  if (initialised_) steps_rad_ += applied_rotation_rad;
}

}  // namespace telemanip::remote
