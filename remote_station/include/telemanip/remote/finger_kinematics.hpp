#pragma once
// Planar FK and analytic IK of one SDH2 finger in the pinch plane, for a point held fixed
// on its distal pad. Pure functions.
#include <array>
#include <string_view>

#include <Eigen/Core>

#include "telemanip/devices/hand.hpp"

namespace telemanip::remote {

enum class FingerSide { kLeft = 0, kRight = 1 };

using devices::JointPair;

// A point on the distal pad surface: arc-length s along the pad from the start of row 1
// [m], lateral w across it [m] (z in the pinch frame).
struct PadPoint {
  double s_m = 0.0;
  double w_m = 0.0;
};

// Pad surface point and inward unit normal in the distal link frame (a inward, b along).
Eigen::Vector2d pad_point_in_distal(double s_m);
Eigen::Vector2d pad_normal_in_distal(double s_m);
// Inverse of pad_point_in_distal for a point near the surface: arc length of its projection.
double pad_arc_length_of(const Eigen::Vector2d& ab);

struct FingerPose {
  Eigen::Vector2d proximal_joint;
  Eigen::Vector2d distal_joint;
  double distal_angle_rad = 0.0;  // q1 + q2
};

FingerPose finger_pose(FingerSide side, const JointPair& q);
// World (pinch-plane) position of a point given in the distal frame (a, b).
Eigen::Vector2d distal_to_world(FingerSide side, const JointPair& q, const Eigen::Vector2d& ab);
Eigen::Vector2d world_to_distal(FingerSide side, const JointPair& q, const Eigen::Vector2d& p);
// World direction of a distal-frame direction.
Eigen::Vector2d distal_dir_to_world(FingerSide side, const JointPair& q, const Eigen::Vector2d& dir_ab);

enum class IkStatus { kOk = 0, kNoSolution, kOutsideLimits };
inline constexpr std::array<std::string_view, 3> kIkStatusNames{"ok", "no_solution", "outside_limits"};
const char* to_string(IkStatus s);

struct IkResult {
  IkStatus status = IkStatus::kNoSolution;
  JointPair q;
};

// Joints that put the distal-frame point ab at world point target. Of the two branches the
// one closest to q_near is taken; kOutsideLimits when it lies outside the joint limits
// shrunk by margin_rad.
IkResult finger_ik(FingerSide side, const Eigen::Vector2d& target, const Eigen::Vector2d& ab, const JointPair& q_near,
                   double margin_rad);

bool within_limits(const JointPair& q, double margin_rad);

}  // namespace telemanip::remote
