#pragma once
// Schunk SDH2 tip pinch: fingers 0 and 2 facing each other (axis 0 at 90 deg), two flexion
// joints each, in one plane. Numbers from SDHLibrary-CPP / schunk_description and the paper
// (PAPER-NOTES "The hand"). SI units: metres and radians.
//
// Pinch-plane frame used everywhere: origin at the palm centre between the two finger
// bases, x along the grasp line (left finger = SDH2 finger 0 at x < 0, right finger = SDH2
// finger 2 at x > 0), y along the fingers away from the palm, z = x cross y, the axis the
// object is rotated about. Flexion q > 0 bends a finger toward the other one.
#include <numbers>

#include "telemanip/common/units.hpp"

namespace telemanip::remote::sdh2 {

constexpr double kBaseHalfSpacing_m = 0.033;  // bases 66 mm apart in the pinch
constexpr double kBaseToProximalJoint_m = 0.017;
constexpr double kProximalLength_m = 0.0865;
constexpr double kDistalLength_m = 0.0685;
constexpr double kJointMin_rad = -90.0 * kDegToRad;  // axes 1, 2, 5, 6
constexpr double kJointMax_rad = 90.0 * kDegToRad;
constexpr double kProximalMaxVelocity_rad_s = 200.0 * kDegToRad;  // firmware limits
constexpr double kDistalMaxVelocity_rad_s = 158.0 * kDegToRad;
// The open pose the grasp closes from: a constant distal inward tilt (q1 + q2) and the
// proximal angle it starts at (the MuJoCo hand's and the SDH2 configuration's defaults).
constexpr double kPregraspTilt_rad = 10.0 * kDegToRad;
constexpr double kPregraspProximal_rad = -14.0 * kDegToRad;

// Distal tactile pad (DSA 9205), in the distal link frame: a = inward (toward the other
// finger) from the link axis, b = along the link from the distal joint. Rows 1-5 are planar
// (b from kPadStartB_m), rows 6-13 lie on an arc of radius kPadRadius_m that curves back
// toward the link axis as it nears the tip.
constexpr double kTexelPitch_m = 0.0034;
constexpr int kPadRows = 13;
constexpr int kPadPlanarRows = 5;
constexpr int kPadWideRows = 8;  // rows 1-8 are 6 texels wide, rows 9-13 only 4
constexpr int kPadColumns = 6;
constexpr int kPadTexels = 68;
constexpr double kPadRadius_m = 0.060;
constexpr double kPadSurfaceOffset_m = 0.010;                          // pad surface a on the planar part
constexpr double kPadStartB_m = 0.020;                                 // where row 1 begins
constexpr double kPadPlanarLength_m = kPadPlanarRows * kTexelPitch_m;  // 17 mm
constexpr double kPadLength_m = kPadRows * kTexelPitch_m;              // 44.2 mm of arc length
constexpr double kPadHalfWidth_m = 3.0 * kTexelPitch_m;                // 6 texels wide

}  // namespace telemanip::remote::sdh2
