#pragma once
// Closed-form queries on the object's convex solid, in its body frame [m]: the pad collider's
// building blocks.
#include <Eigen/Core>

#include "pad_collider.hpp"

namespace telemanip::sim {

// Where on the solid a closest point lies.
enum class Feature {
  kFace,        // a face or a smooth surface: the solid's normal is unique there
  kEdgeAlongZ,  // an edge along the solid's z (a box's, a prism's): its normal is not unique
  kEnd          // at an end of the solid along z (beyond its end face's rim or on that face)
};

// The solid's point closest to q. False (p untouched) when q is inside or on the solid.
bool closest_point_outside(const ObjectSolid& o, const Eigen::Vector3d& q, Eigen::Vector3d& p,
                           Feature* feature = nullptr);

// How deep x lies inside the solid: its distance to the nearest face (box, cylinder, prism;
// 0 outside; sphere and ellipsoid, which have no edges, are not asked).
double depth_inside(const ObjectSolid& o, const Eigen::Vector3d& x);

// The solid's point that minimises x . u (u need not be unit). Where a face or an edge of the
// solid is normal to u within the tie tolerance, the point of that face or edge nearest to
// ref is chosen, so that a contact spread along a line is placed where the pad column's
// centre crosses it.
Eigen::Vector3d lowest_point_along(const ObjectSolid& o, const Eigen::Vector3d& u, const Eigen::Vector3d& ref);

}  // namespace telemanip::sim
