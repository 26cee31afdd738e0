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

ColumnAnswer column_contact(const PadColumnSolid& col, const ObjectSolid& object, const ColumnPlacement& place,
                            ColumnContact& out);

}  // namespace telemanip::sim
