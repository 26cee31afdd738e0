#pragma once
// A symmetric pinch of a box-like object for Checker unit tests: both pads tilted 10 deg
// inward, contact where the pad normal is horizontal (on the curved part), as the grasp
// sequencer leaves it; and an ideal servo (q = q_d) to see where a setpoint puts the pads.
#include <array>

#include "telemanip/common/units.hpp"
#include "telemanip/remote/checker.hpp"
#include "telemanip/remote/sdh2_geometry.hpp"

using telemanip::kDegToRad;

namespace telemanip::test {

using remote::CheckerInput;
using remote::CheckerOutput;
using remote::ContactEstimate;
using remote::FingerSide;
using remote::HandJoints;
using remote::JointPair;

struct Pinch {
  HandJoints q;
  std::array<ContactEstimate, 2> contact;
};

inline Pinch symmetric_pinch(double half_width_m = 0.020, double force_n = 5.0) {
  const double tilt = 10 * kDegToRad;
  const double s = remote::sdh2::kPadPlanarLength_m + remote::sdh2::kPadRadius_m * tilt;
  const Eigen::Vector2d ab = remote::pad_point_in_distal(s);
  double lo = -60 * kDegToRad, hi = 60 * kDegToRad;
  for (int i = 0; i < 80; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (remote::distal_to_world(FingerSide::kLeft, {mid, tilt - mid}, ab).x() < -half_width_m)
      lo = mid;
    else
      hi = mid;
  }
  Pinch p;
  p.q = {JointPair{lo, tilt - lo}, JointPair{lo, tilt - lo}};
  for (auto& c : p.contact) {
    c.valid = true;
    c.at = {s, 0.0};
    c.force_n = force_n;
  }
  return p;
}

inline CheckerInput input_for(const Pinch& p, double gamma_l_deg, double gamma_r_deg) {
  CheckerInput in;
  in.contact = p.contact;
  in.q = p.q;
  in.q_d = p.q;
  in.gamma_l_rad = gamma_l_deg * kDegToRad;
  in.gamma_r_rad = gamma_r_deg * kDegToRad;
  return in;
}

// Where the output setpoint puts the held pad points (ideal servo: q = q_d).
inline std::array<Eigen::Vector2d, 2> contacts_after(const Pinch& p, const CheckerOutput& out) {
  const Eigen::Vector2d ab = remote::pad_point_in_distal(p.contact[0].at.s_m);
  return {remote::distal_to_world(FingerSide::kLeft, out.q_d[0], ab),
          remote::distal_to_world(FingerSide::kRight, out.q_d[1], ab)};
}

}  // namespace telemanip::test
