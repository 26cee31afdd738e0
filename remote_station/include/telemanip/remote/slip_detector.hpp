#pragma once
// Slip from what a real SDH2 gives: the tactile frames (through the contact estimate) and the
// joints. No shear is sensed, so the detector watches where the object's faces point.
//
// The sensed contact normal (the pad normal at the pad's centre of pressure, through the
// finger's FK) is the direction of the object's surface at the contact. On a face that is flat
// across the contact (a box, a prism) it turns exactly as the object turns, whatever the
// fingers do; on a round object it turns with the grasp line. While the object follows the
// hand, either way it turns by about the rotation the Checker commanded. So the residual
//     r = (mean turn of the two sensed normals since the reference) - (rotation commanded since)
// stays near zero while the object follows, and grows when the object slides or rolls against
// the command: it is the angle the object has lost against the command (for flat faces; a
// round object that slides keeps its normals on the grasp line, and the detector cannot see
// it: README "Slip").
//
// What the pads get wrong, measured (tools/slip_grid.py, 4 raw units of texel noise): the
// sensed normal jumps by 0.5-1.8 deg when the contact patch moves across a texel boundary or
// the contact rocks between two places on the pad, on both pads at once in a symmetric grasp,
// both ways. So a slip is declared only when the median of the last three residuals has moved
// by more than fast_threshold_rad within window_s, or lies more than creep_threshold_rad from
// the reference, AND it moved against the rotation the hand commanded over that span (the
// object fell behind the push). A still hand therefore never raises an alarm. Pure: no clock,
// no allocation.
#include <array>
#include <cstdint>

#include "telemanip/common/units.hpp"

namespace telemanip::remote {

struct SlipDetectorParams {
  double fast_threshold_rad = 1.0 * kDegToRad;   // residual change within the window
  double window_s = 0.20;                        // six frames at 30 fps, four Checker periods
  double creep_threshold_rad = 1.5 * kDegToRad;  // residual since the reference
};

struct SlipVerdict {
  bool slip = false;
  // Sign of the object's rotation relative to the command (+1: it turned toward larger gamma
  // than commanded, -1: smaller); 0 without a slip.
  double direction = 0.0;
  double residual_rad = 0.0;  // the median residual since the reference [rad]
  double lost_rad = 0.0;      // with a slip: how far the object went from the command, the
                              // correction gamma^r needs [rad]
};

class SlipDetector {
 public:
  explicit SlipDetector(const SlipDetectorParams& p = {}) : params_(p) {}
  // A new reference: the frame's stamp [ns], the sensed normals and the rotation commanded so far [rad].
  void reset(std::int64_t stamp_ns, const std::array<double, 2>& psi_rad, double commanded_rad);
  bool has_reference() const { return have_ref_; }
  // One new tactile frame (stamp [ns]): the sensed normal directions and the rotation
  // commanded so far [rad]. After a slip the reference moves to this frame.
  SlipVerdict observe(std::int64_t stamp_ns, const std::array<double, 2>& psi_rad, double commanded_rad);
  const SlipDetectorParams& params() const { return params_; }

 private:
  struct Sample {
    std::int64_t stamp_ns;
    double raw_rad;        // residual of this frame
    double median_rad;     // median of the last three raw residuals
    double commanded_rad;  // rotation commanded so far
  };
  static constexpr std::size_t kHistory = 32;
  const Sample& back(std::size_t k) const { return history_[(count_ - 1 - k) % kHistory]; }

  SlipDetectorParams params_;
  bool have_ref_ = false;
  std::array<double, 2> psi_ref_{0.0, 0.0};
  std::array<double, 2> psi_last_{0.0, 0.0};
  std::array<double, 2> psi_unwrapped_{0.0, 0.0};
  double commanded_ref_ = 0.0;
  std::array<Sample, kHistory> history_{};
  std::size_t count_ = 0;  // samples since the reference, the reference's own (residual 0) included
};

}  // namespace telemanip::remote
