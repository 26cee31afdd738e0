#pragma once
// One pad column against the object, in the object's frame: the geometry behind PadCollider
// (pad_collider.hpp says what it answers and why).
#include <Eigen/Core>

#include "pad_collider.hpp"

namespace telemanip::sim {

// Where the column's distal frame (x = a / mirror, y = b, z = w) lies in the object's frame.
struct ColumnPlacement {
  Eigen::Matrix3d R;  // distal to object
  Eigen::Vector3d t;  // the distal origin in the object frame [m]
};

struct ColumnContact {
  double depth_m = 0.0;
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();     // midway between the surfaces [m]
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // from the pad into the object
};

enum class ColumnAnswer {
  kContact,     // out is filled, depth > 0
  kApart,       // proven apart
  kNotAnswered  // a pose the closed forms do not cover: MuJoCo's own function decides
};

ColumnAnswer column_contact(const PadColumnSolid& col, const ObjectSolid& object, const ColumnPlacement& place,
                            ColumnContact& out);

}  // namespace telemanip::sim
