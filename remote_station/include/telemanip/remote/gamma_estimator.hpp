#pragma once
// Object orientation estimates at the remote station.
// eq15 (the paper's, default):
//   gamma^r ~ (R / d_k) ( sum_j (q_Rj(0) - q_Rj) - sum_j (q_Lj(0) - q_Lj) ),  R = 60 mm
// with finger "1" of the paper = the RIGHT finger here: the one whose contact a
// counter-clockwise step of eqs. (6)-(9) moves away from the palm (the other labelling gives
// positive feedback; a test proves the sign). q(0) = joints when the grasp completed.
// steps: the sum of the rotation steps the Checker has commanded (sum of s_r Delta_gamma).
#include "telemanip/remote/checker.hpp"

namespace telemanip::remote {

enum class EstimatorKind { kEq15, kSteps };
inline const char* to_string(EstimatorKind k) {
  return k == EstimatorKind::kEq15 ? "eq15" : "steps";
}

class GammaEstimator {
 public:
  explicit GammaEstimator(double fingertip_radius_m = 0.060) : radius_m_(fingertip_radius_m) {}
  void reset(const HandJoints& q_at_grasp);
  // eq. 15 from the joints and d_k measured now: called before the Checker step, so the
  // Checker compares gamma^l with this iteration's gamma^r, not the previous one's.
  void observe(const HandJoints& q, double d_k_mm);
  // Adds the rotation step the Checker just commanded (the steps estimator).
  void add_step(double applied_rotation_rad);
  // A slip: the object went correction_rad (a true angle) away from where the commanded steps
  // say. steps moves by it; eq. 15, which reads the object's rotation at its own scale (3-4x
  // the true angle on this pinch, PAPER-NOTES), moves by the correction at that scale. Both
  // go on from there.
  void rebase(double correction_rad);
  // eq. 15 per radian of the steps estimate over this grasp: the least-squares slope through
  // the origin of one against the other, one sample per observe() (1 until the steps have
  // spread far enough for the slope to mean something; clamped to [0.5, 8]).
  double eq15_scale() const;
  double eq15_rad() const { return eq15_rad_; }
  double steps_rad() const { return steps_rad_; }
  double value(EstimatorKind k) const { return k == EstimatorKind::kEq15 ? eq15_rad_ : steps_rad_; }
  bool initialised() const { return initialised_; }

  static double eq15(const HandJoints& q0, const HandJoints& q, double d_k_mm, double radius_m);

 private:
  double radius_m_;
  bool initialised_ = false;
  HandJoints q0_{};
  double eq15_rad_ = 0.0;
  double eq15_offset_rad_ = 0.0;                      // the sum of the slip corrections
  double sum_eq15_steps_ = 0.0, sum_steps_sq_ = 0.0;  // the slope's sums [rad^2]
  double steps_rad_ = 0.0;
};

}  // namespace telemanip::remote
