#include "object_queries.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace telemanip::sim {

using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

// A direction component below this (of a unit direction) is "normal to the face": the point
// chosen on a face tilted by 1e-4 rad lies at most 2 um higher than its lowest point within
// 20 mm (a pad's planar part is 17 x 3.4 mm per column).
constexpr double kTie = 1e-4;

// Closest point of a convex counter-clockwise polygon to q (q itself when inside).
Vector2d closest_in_polygon(const std::vector<std::array<double, 2>>& poly, const Vector2d& q,
                            bool* at_vertex = nullptr) {
  const std::size_t n = poly.size();
  bool inside = true;
  double best_d2 = INFINITY;
  Vector2d best = q;
  for (std::size_t i = 0; i < n; ++i) {
    const Vector2d a(poly[i][0], poly[i][1]);
    const Vector2d b(poly[(i + 1) % n][0], poly[(i + 1) % n][1]);
    const Vector2d e = b - a;
    const Vector2d r = q - a;
    if (e.x() * r.y() - e.y() * r.x() < 0.0) inside = false;  // right of a ccw edge: outside
    const double t = std::clamp(r.dot(e) / e.squaredNorm(), 0.0, 1.0);
    const Vector2d c = a + t * e;
    const double d2 = (q - c).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = c;
      if (at_vertex) *at_vertex = t == 0.0 || t == 1.0;
    }
  }
  return inside ? q : best;
}

// The ellipsoid's point closest to an outside q: p_i = a_i^2 q_i / (t + a_i^2) with t > 0 the
// root of F(t) = sum (a_i q_i / (t + a_i^2))^2 - 1. F is convex and decreasing on t >= 0, so
// Newton from below the root climbs to it without overshooting. The start
// a_min |q| - a_max^2 is below the root (there F >= a_min^2 |q|^2 / (t + a_max^2)^2 - 1 = 0),
// and near it for a far q, as the pads' arc axis is (60 mm away): 4-6 steps instead of ~30.
Vector3d closest_on_ellipsoid(const Vector3d& a, const Vector3d& q) {
  const Vector3d a2 = a.cwiseProduct(a);
  double t = std::max(0.0, a.minCoeff() * q.norm() - a2.maxCoeff());
  for (int it = 0; it < 60; ++it) {
    double f = -1.0, df = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double k = a[i] * q[i] / (t + a2[i]);
      f += k * k;
      df -= 2.0 * k * k / (t + a2[i]);
    }
    if (!(df < 0.0)) break;
    const double dt = -f / df;
    t += dt;
    if (std::abs(dt) <= 1e-13 * (t + a2.minCoeff())) break;
  }
  Vector3d p;
  for (int i = 0; i < 3; ++i) p[i] = a2[i] * q[i] / (t + a2[i]);
  return p;
}

// The interval [-h, h]'s lowest point along u (ties: nearest to ref).
double lowest_on_interval(double h, double u, double ref) {
  if (u > kTie) return -h;
  if (u < -kTie) return h;
  return std::clamp(ref, -h, h);
}

}  // namespace

bool closest_point_outside(const ObjectSolid& o, const Vector3d& q, Vector3d& p, Feature* feature) {
  Feature unused;
  Feature& where = feature ? *feature : unused;
  where = Feature::kFace;
  using Shape = ObjectSolid::Shape;
  const auto& h = o.half_m;
  switch (o.shape) {
    case Shape::kBox: {
      const Vector3d c(std::clamp(q.x(), -h[0], h[0]), std::clamp(q.y(), -h[1], h[1]), std::clamp(q.z(), -h[2], h[2]));
      if (c == q) return false;
      if (c.z() != q.z())
        where = Feature::kEnd;
      else if (c.x() != q.x() && c.y() != q.y())
        where = Feature::kEdgeAlongZ;
      p = c;
      return true;
    }
    case Shape::kSphere: {
      const double n = q.norm();
      if (!(n > h[0])) return false;
      p = q * (h[0] / n);
      return true;
    }
    case Shape::kCylinder: {
      const double rho = std::hypot(q.x(), q.y());
      const double z = std::clamp(q.z(), -h[2], h[2]);
      if (rho <= h[0] && z == q.z()) return false;
      if (z != q.z()) where = Feature::kEnd;
      const double s = rho > h[0] ? h[0] / rho : 1.0;
      p = Vector3d(q.x() * s, q.y() * s, z);
      return true;
    }
    case Shape::kEllipsoid: {
      const Vector3d a(h[0], h[1], h[2]);
      if (q.cwiseQuotient(a).squaredNorm() <= 1.0) return false;
      p = closest_on_ellipsoid(a, q);
      return true;
    }
    case Shape::kPrism: {
      bool at_vertex = false;
      const Vector2d c = closest_in_polygon(o.polygon_m, q.head<2>(), &at_vertex);
      const double z = std::clamp(q.z(), -h[2], h[2]);
      if (c == q.head<2>() && z == q.z()) return false;
      if (z != q.z())
        where = Feature::kEnd;
      else if (at_vertex)
        where = Feature::kEdgeAlongZ;
      p = Vector3d(c.x(), c.y(), z);
      return true;
    }
  }
  return false;
}

double depth_inside(const ObjectSolid& o, const Vector3d& x) {
  const auto& h = o.half_m;
  double d = INFINITY;
  switch (o.shape) {
    case ObjectSolid::Shape::kBox:
      for (int i = 0; i < 3; ++i) d = std::min(d, h[static_cast<std::size_t>(i)] - std::abs(x[i]));
      break;
    case ObjectSolid::Shape::kCylinder:
      d = std::min(h[0] - std::hypot(x.x(), x.y()), h[2] - std::abs(x.z()));
      break;
    case ObjectSolid::Shape::kPrism: {
      d = h[2] - std::abs(x.z());
      const auto& poly = o.polygon_m;
      for (std::size_t i = 0; i < poly.size(); ++i) {
        const Vector2d a(poly[i][0], poly[i][1]), b(poly[(i + 1) % poly.size()][0], poly[(i + 1) % poly.size()][1]);
        const Vector2d n = Vector2d(b.y() - a.y(), a.x() - b.x()).normalized();  // outward (ccw)
        d = std::min(d, n.dot(a - x.head<2>()));
      }
      break;
    }
    case ObjectSolid::Shape::kSphere:
    case ObjectSolid::Shape::kEllipsoid:
      return 0.0;
  }
  return std::max(0.0, d);
}

Vector3d lowest_point_along(const ObjectSolid& o, const Vector3d& u_in, const Vector3d& ref) {
  using Shape = ObjectSolid::Shape;
  const Vector3d u = u_in.normalized();
  const auto& h = o.half_m;
  switch (o.shape) {
    case Shape::kBox:
      return {lowest_on_interval(h[0], u.x(), ref.x()), lowest_on_interval(h[1], u.y(), ref.y()),
              lowest_on_interval(h[2], u.z(), ref.z())};
    case Shape::kSphere:
      return -h[0] * u;
    case Shape::kEllipsoid: {
      const Vector3d a2(h[0] * h[0], h[1] * h[1], h[2] * h[2]);
      const Vector3d au(h[0] * u.x(), h[1] * u.y(), h[2] * u.z());
      return -a2.cwiseProduct(u) / au.norm();
    }
    case Shape::kCylinder: {
      const double z = lowest_on_interval(h[2], u.z(), ref.z());
      const double uxy = std::hypot(u.x(), u.y());
      if (uxy > kTie) return {-h[0] * u.x() / uxy, -h[0] * u.y() / uxy, z};
      // An end face normal to u: its point nearest to ref.
      const Vector2d r = ref.head<2>();
      const Vector2d c = r.norm() > h[0] ? Vector2d(r * (h[0] / r.norm())) : r;
      return {c.x(), c.y(), z};
    }
    case Shape::kPrism: {
      const double z = lowest_on_interval(h[2], u.z(), ref.z());
      const Vector2d uxy = u.head<2>();
      if (uxy.norm() <= kTie) {
        const Vector2d c = closest_in_polygon(o.polygon_m, ref.head<2>());
        return {c.x(), c.y(), z};
      }
      // The lowest vertex; an edge normal to u (its other end as low within the tie): the
      // edge's point nearest to ref.
      const auto& poly = o.polygon_m;
      const std::size_t n = poly.size();
      std::size_t best = 0;
      for (std::size_t i = 1; i < n; ++i) {
        if (poly[i][0] * uxy.x() + poly[i][1] * uxy.y() < poly[best][0] * uxy.x() + poly[best][1] * uxy.y()) best = i;
      }
      const Vector2d vb(poly[best][0], poly[best][1]);
      const double tie = kTie * 1.0;  // vertices within 1 nm per m of extent
      for (std::size_t nb : {(best + 1) % n, (best + n - 1) % n}) {
        const Vector2d vn(poly[nb][0], poly[nb][1]);
        if ((vn - vb).dot(uxy) <= tie * (vn - vb).norm()) {
          const Vector2d e = vn - vb;
          const double t = std::clamp((ref.head<2>() - vb).dot(e) / e.squaredNorm(), 0.0, 1.0);
          const Vector2d c = vb + t * e;
          return {c.x(), c.y(), z};
        }
      }
      return {vb.x(), vb.y(), z};
    }
  }
  return Vector3d::Zero();
}

}  // namespace telemanip::sim
