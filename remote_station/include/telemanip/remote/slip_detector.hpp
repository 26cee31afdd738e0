#pragma once
// Slip from what a real SDH2 gives: the tactile frames (through the contact estimate) and the
// joints. No shear is sensed, so the detector watches where the object's faces point.
//
// The sensed contact normal (the pad normal at the pad's centre of pressure, through the
// finger's FK) is the direction of the object's surface at the contact. On a face that is flat
// across the contact (a box, a prism) it turns as the object turns, whatever the fingers do.
// So while the object follows the hand, the turn of each of the two normals psi is a fixed
// multiple k of the rotation the steps estimate says the object made (k ~ 0.8 on the boxes
// measured: the pads' centre of pressure lags the contact); k is learned over the grasp from
// the frames where no contact is near its cone, where nothing can slide (least squares of psi
// against the steps within each stretch of consecutive such frames, each with its own
// intercept, pooled, and shrunk toward a prior of 0.8 by prior_weight_rad2: an offset between
// stretches, such as an unseen slip, is no slope). The residual
//     r = (psi - psi_ref) - k (steps - steps_ref)
// of each pad stays near zero while the object follows, and moves when the object slides or
// rolls against the command: r / k is the angle the object has lost against the command. The
// object's turn is what both pads see: r is the smaller of the two when they agree in sign,
// else 0 (one contact rocking onto its pad's edge turns one normal alone).
//
// What the pads get wrong, measured (tools/slip_grid.py, 4 raw units of texel noise): the
// sensed normal jumps by 0.5-1.8 deg when the contact patch moves across a texel boundary or
// the contact rocks between two places on the pad, on both pads at once in a symmetric grasp,
// both ways. So a slip is declared only when the median of the last three residuals has moved
// more than fast_threshold_rad from the median of the window (window_s), or lies more than
// creep_threshold_rad from the reference, AND the hand rotated within the window (for the
// creep rule within creep_window_s: a slip at the cone's edge often shows in full only once
// the Checker has refused the next step), the residual moving against that rotation (the
// object fell behind the push). A hand still for longer never raises an alarm.
//
// After a slip the object may go on sliding the same way with the hand still: for settle_s the
// detector reports each further move of at least settle_threshold_rad as `settled` (gamma^r is
// re-based by it; no alarm, no B).
//
// When the detector cannot see (it then takes a new reference on every frame):
// - on a round object the normals stay on the grasp line and turn by their own rule (opposite
//   to the object on the cylinder and the ellipsoid measured): k < min_follow, and a sliding
//   round object is invisible to the pads (README "Unknown friction");
// - while no contact is near its cone: a contact slides only when its force leaves the cone,
//   when the angle beta between the grasp line and the normal reaches atan(mu); below
//   min_beta_rad nothing is watched (it assumes mu >= tan(min_beta_rad), 0.1).
// Pure: no clock, no allocation.
#include <array>
#include <cstdint>

#include "telemanip/common/units.hpp"

namespace telemanip::remote {

struct SlipDetectorParams {
  double fast_threshold_rad = 1.0 * kDegToRad;   // residual change within the window
  double window_s = 0.20;                        // six frames at 30 fps, four Checker periods
  double creep_threshold_rad = 1.5 * kDegToRad;  // residual since the reference
  double creep_window_s = 0.5;                   // the creep rule needs the hand to have rotated within this
  // After a slip, while the hand stays still, the object's further slide the same way is
  // followed (SlipVerdict::settled) for settle_s, in moves of at least settle_threshold_rad.
  double settle_s = 1.5;
  double settle_threshold_rad = 0.2 * kDegToRad;
  double min_beta_rad = 0.1;  // below it no contact is near its cone: not watched
  double min_follow = 0.3;    // k below: the normals do not follow the object
  double prior_weight_rad2 = (0.5 * kDegToRad) * (0.5 * kDegToRad);  // the prior's weight, as squared steps
  double prior_follow = 0.8;  // k before the data: a flat face (the boxes measured)
};

struct SlipVerdict {
  bool slip = false;
  // Sign of the object's rotation relative to the command (+1: it turned toward larger gamma
  // than the steps say, -1: smaller); 0 without a slip.
  double direction = 0.0;
  double residual_rad = 0.0;  // the median residual since the reference [rad]
  double lost_rad = 0.0;      // with a slip: r / k, how far the object went from the steps
                              // estimate: the correction gamma^r needs [rad]
  bool watching = false;      // the object's faces follow the hand and a contact is near its cone
  // No slip, but the object went on sliding after the last one with the hand still: lost_rad
  // is the further correction gamma^r needs (no alarm, no B).
  bool settled = false;
};

class SlipDetector {
 public:
  explicit SlipDetector(const SlipDetectorParams& p = {}) : params_(p) {}
  // One new tactile frame (stamp [ns]): the sensed normal directions, the larger beta, and the
  // steps estimate of the object's angle [rad]. After a slip the reference moves to this frame.
  SlipVerdict observe(std::int64_t stamp_ns, const std::array<double, 2>& psi_rad, double beta_max_rad,
                      double steps_rad);
  // The steps estimate was moved by correction_rad (a re-base after a slip).
  void steps_moved(double correction_rad) {
    steps_ref_ += correction_rad;
    end_stretch();  // the re-base is an offset, never part of a slope
  }
  // psi per radian of the steps estimate, learned over this grasp (shrunk toward the prior).
  double follow_ratio() const;
  const SlipDetectorParams& params() const { return params_; }

 private:
  struct Sample {
    std::int64_t stamp_ns;
    double raw_rad;     // residual of this frame
    double median_rad;  // median of the last three raw residuals
    double steps_rad;   // the steps estimate
  };
  static constexpr std::size_t kHistory = 32;
  const Sample& back(std::size_t k) const { return history_[(count_ - 1 - k) % kHistory]; }
  void new_reference(std::int64_t stamp_ns, double steps_rad);

  SlipDetectorParams params_;
  bool started_ = false;
  std::array<double, 2> psi_last_{0.0, 0.0};
  std::array<double, 2> psi_unwrapped_{0.0, 0.0};  // turn of each normal since the first frame [rad]
  void learn(double psi_rad, double steps_rad, bool near_cone);
  void end_stretch();
  // The sums of one stretch of consecutive in-cone frames (x: steps, y: psi) [rad, rad^2].
  struct Stretch {
    double n = 0.0, sum_x = 0.0, sum_y = 0.0, sum_xy = 0.0, sum_xx = 0.0;
    struct Centred {
      double sxy = 0.0, sxx = 0.0;
    };
    Centred centred() const;  // about the stretch's own means
  };
  Stretch stretch_;
  double pooled_sxy_ = 0.0, pooled_sxx_ = 0.0;  // the ended stretches' centred sums [rad^2]
  std::array<double, 2> psi_ref_{0.0, 0.0};     // each normal's turn at the reference [rad]
  double steps_ref_ = 0.0;
  std::int64_t settle_until_ns_ = 0;  // the last slip's settling ends [ns]
  double settle_direction_ = 0.0;     // and the sign of its residual
  std::array<Sample, kHistory> history_{};
  std::size_t count_ = 0;  // samples since the reference, the reference's own (residual 0) included
};

}  // namespace telemanip::remote
