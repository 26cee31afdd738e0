#include "column_contact.hpp"

#include <algorithm>
#include <cmath>

#include "object_queries.hpp"
#include "telemanip/remote/sdh2_geometry.hpp"

namespace telemanip::sim {

using Eigen::Vector3d;
using namespace remote::sdh2;

namespace {

// The pad's curved part: an arc about an axis along w, in the distal (a, b) plane.
struct Part {
  double centre_a_m, centre_b_m, radius_m;
};
constexpr Part kArc{kPadSurfaceOffset_m - kPadRadius_m, kPadStartB_m + kPadPlanarLength_m, kPadRadius_m};

// The object's closest point this close to the axis point's w is in the pinch plane: the
// depth differs by dw^2 / 2 r (below 0.01 um for dw = 10 um, r >= 5 mm).
constexpr double kInPlaneOffset_m = 10e-6;
// A ruled object tilted out of the pinch plane beyond this (3 deg) is not held flat.
constexpr double kMaxTilt = 0.05;

// The ridge along the column's centre line: it tapers linearly to 0 at the column's edges, as
// the mesh's three vertex layers do.
struct Ridge {
  double w_mid, half_width, crown;
  double height(double w) const { return crown * std::max(0.0, 1.0 - std::abs(w - w_mid) / half_width); }
  double slope() const { return crown / half_width; }
};

// The column's support along a distal-frame direction u (the largest x . u over the
// column), bounded from above: the profile's corners, the arc's farthest point, the ridge and
// the width. Enough to prove a pair apart along u.
double column_support_bound(const PadColumnSolid& col, const Vector3d& u) {
  // The arc's farthest point along u: u's own direction if it lies between the arc's end
  // normals (1, 0) and (cos, sin)(phi_end), else the nearer end.
  const double u2 = std::hypot(u.x(), u.y());
  const bool within = u.y() >= 0.0 && col.cos_phi_end * u.y() - col.sin_phi_end * u.x() <= 0.0 && u.x() > 0.0;
  const double reach = within ? u2 : std::max(u.x(), col.cos_phi_end * u.x() + col.sin_phi_end * u.y());
  const double arc = kArc.centre_a_m * u.x() + kArc.centre_b_m * u.y() + kPadRadius_m * reach;
  const double corners =
      std::max({kPadStartB_m * u.y(), kPadSurfaceOffset_m * u.x() + kPadStartB_m * u.y(), col.b_end_m * u.y()});
  return std::max(arc, corners) + col.crown_m * u2 + std::max(col.w_lo_m * u.z(), col.w_hi_m * u.z());
}

class ColumnGeometry {
 public:
  ColumnGeometry(const PadColumnSolid& col, const ObjectSolid& o, const ColumnPlacement& p)
      : col_(col),
        object_(o),
        place_(p),
        ridge_{0.5 * (col.w_lo_m + col.w_hi_m), 0.5 * (col.w_hi_m - col.w_lo_m), col.crown_m},
        w_axis_(dir(0.0, 0.0, 1.0)),
        ruled_(o.shape == ObjectSolid::Shape::kBox || o.shape == ObjectSolid::Shape::kCylinder ||
               o.shape == ObjectSolid::Shape::kPrism) {}

  ColumnAnswer answer(ColumnContact& out) const {
    AxisPoint probe;
    if (!at(kArc, ridge_.w_mid, probe)) return ColumnAnswer::kNotAnswered;  // the axis inside: far too deep
    // Most pairs the broad phase passes are apart: one separating direction proves it.
    if (separated(probe)) return ColumnAnswer::kApart;
    AxisPoint where;
    if (!deepest_on(kArc, out, where)) return unanswered_unless_apart(where);
    // Where the contact's normal points on the arc: beyond its end normal (the pad's tip),
    // between its two end normals (on it), or below its start (the planar part).
    const Vector3d n = to_distal_dir(where.n);
    if (col_.cos_phi_end * n.y() - col_.sin_phi_end * n.x() > 0.0)
      return unanswered_unless_apart(where);  // the pad's tip: its corner
    if (n.y() >= 0.0 && n.x() > 0.0) return out.depth_m > 0.0 ? ColumnAnswer::kContact : ColumnAnswer::kApart;
    // Below the arc: the planar part.
    return flat_part(out, where);
  }

 private:
  // From the part's axis point q at width w, the object's closest point p: p - q is the
  // object's normal n there (a convex solid's, at its closest point to an outside point).
  struct AxisPoint {
    double w = 0.0;
    Vector3d q, p, n;
    double dist = 0.0, along = 0.0, across = 1.0;  // |p - q|; n's parts along and across w
    bool valid = false;
  };

  Vector3d point(double a, double b, double w) const { return place_.R * Vector3d(col_.mirror * a, b, w) + place_.t; }
  Vector3d dir(double a, double b, double w) const { return place_.R * Vector3d(col_.mirror * a, b, w); }
  Vector3d to_distal_dir(const Vector3d& v) const {
    const Vector3d l = place_.R.transpose() * v;
    return {col_.mirror * l.x(), l.y(), l.z()};
  }
  Vector3d to_distal_point(const Vector3d& x) const { return to_distal_dir(x - place_.t); }

  bool at(const Part& part, double w, AxisPoint& x, Feature* feature = nullptr) const {
    x.w = w;
    x.q = point(part.centre_a_m, part.centre_b_m, w);
    x.valid = closest_point_outside(object_, x.q, x.p, feature);
    if (!x.valid) return false;
    const Vector3d d = x.p - x.q;
    x.dist = d.norm();
    if (!(x.dist > 0.0)) return x.valid = false;
    x.n = d / x.dist;
    x.along = x.n.dot(w_axis_);
    x.across = std::sqrt(std::max(0.0, 1.0 - x.along * x.along));
    return true;
  }
  // The part's ring at x.w (radius plus the ridge) reaches deepest into the object along n's
  // part across the axis: exact for a flat or ruled face, and for a point of the object
  // whose normal has no part along w.
  double depth_at(const Part& part, const AxisPoint& x) const {
    return (part.radius_m + ridge_.height(x.w)) * x.across - x.dist;
  }

  // Apart along the direction from x's axis point to the object's closest point: the object
  // lies beyond p along it, the column (bounded) falls short.
  bool separated(const AxisPoint& x) const {
    if (!x.valid) return false;
    const Vector3d u = to_distal_dir(x.n);
    return column_support_bound(col_, u) < to_distal_point(x.q).dot(u) + x.dist;
  }
  // Apart along one of the object's face normals (box, prism).
  bool separated_by_object_faces() const {
    for (const auto& f : object_.faces) {
      const Vector3d u = to_distal_dir(f.normal);
      const double shift = place_.t.dot(f.normal);
      if (column_support_bound(col_, u) + shift < f.lo_m || -column_support_bound(col_, -u) + shift > f.hi_m)
        return true;
    }
    return false;
  }
  ColumnAnswer unanswered_unless_apart(const AxisPoint& x) const {
    return separated(x) || separated_by_object_faces() ? ColumnAnswer::kApart : ColumnAnswer::kNotAnswered;
  }

  // The deepest point of the part's ring into the object (depth may be <= 0); false where
  // the closed forms do not hold. `where` is the axis point it was found from.
  bool deepest_on(const Part& part, ColumnContact& out, AxisPoint& where) const {
    AxisPoint& best = where;
    double shift = 0.0, gain = 0.0, tilt = 0.0;  // a curved object's contact moved to the ridge
    if (ruled_) {
      // Ruled along its z (faces, edges along z and a cylinder's side): its normal is the same
      // at every w (nearly, under a tilt), and the deepest ring is the ridge or an edge of the
      // column (a tilt beyond the ridge's facets).
      Feature f = Feature::kFace;
      if (!at(part, ridge_.w_mid, best, &f) || f == Feature::kEnd || std::abs(best.along) > kMaxTilt) return false;
      bool edge = f == Feature::kEdgeAlongZ;
      for (double w_side : {col_.w_lo_m, col_.w_hi_m}) {
        AxisPoint side;
        if (!at(part, w_side, side, &f)) return false;
        if (f == Feature::kEnd && !to_object_end(part, w_side, side)) return false;
        edge = edge || f == Feature::kEdgeAlongZ;
        // The same face or edge at every w, or the ruled argument does not hold (the nearest
        // feature changes along the column, near a corner of the object): MuJoCo's case.
        if ((side.n - best.n).norm() > 0.01) return false;
        if (depth_at(part, side) > depth_at(part, best)) best = side;
      }
      if (edge) {
        // An object's edge pressed into the pad: the least penetration is along the pad's
        // normal only if no face of the object offers less. Pushing the object off along a
        // face's normal must at least bring the pad's deepest point out of it, so that
        // point's depth below every face bounds those from below.
        ColumnContact c;
        fill(part, best, 0.0, 0.0, 0.0, c);
        if (depth_inside(object_, c.pos + 0.5 * c.depth_m * c.normal) < c.depth_m) return false;
      }
    } else {
      if (!at(part, ridge_.w_mid, best)) return false;
      bool on_side_edge = false;
      if (std::abs(best.along * best.dist) > kInPlaneOffset_m &&
          !on_curved_object(part, best, shift, gain, tilt, out, on_side_edge))
        return false;
      if (on_side_edge) return true;
    }
    fill(part, best, shift, gain, tilt, out);
    return true;
  }

  // The contact from the axis point `best`: its ring's point (moved along w by shift, `gain`
  // deeper, its normal turned by tilt toward w) midway into the object.
  void fill(const Part& part, const AxisPoint& best, double shift, double gain, double tilt, ColumnContact& out) const {
    out.depth_m = depth_at(part, best) + gain;
    const Vector3d across = (best.n - best.along * w_axis_) / best.across;
    const double w = best.w + shift;
    out.normal = shift != 0.0 ? Vector3d((across + tilt * w_axis_).normalized()) : best.n;
    const Vector3d ring = point(part.centre_a_m, part.centre_b_m, w) + (part.radius_m + ridge_.height(w)) * across;
    out.pos = ring - 0.5 * out.depth_m * out.normal;
  }

  // The planar part, a0 + ridge(w) - a over (b, w) in [b0, b1] x [w_lo, w_hi], against the
  // object's point deepest along a.
  ColumnAnswer flat_part(ColumnContact& out, const AxisPoint& where) const {
    const Vector3d a_dir = dir(1.0, 0.0, 0.0);
    const Vector3d centre = point(kPadSurfaceOffset_m, kPadStartB_m + 0.5 * kPadPlanarLength_m, ridge_.w_mid);
    Vector3d low = lowest_point_along(object_, a_dir, centre);
    if (to_distal_point(low).x() > kPadSurfaceOffset_m + col_.crown_m) return ColumnAnswer::kApart;  // apart along a
    if (separated_by_object_faces()) return ColumnAnswer::kApart;
    Vector3d normal_pad(1.0, 0.0, 0.0);
    double depth = 0.0;
    if (ruled_) {
      if (!flat_on_ruled_object(low, depth, normal_pad)) return ColumnAnswer::kNotAnswered;
    } else {
      flat_on_curved_object(centre, low, depth, normal_pad);
    }
    // Below the pad's start or beside the column: its edge, MuJoCo's case.
    const Vector3d low_pad = to_distal_point(low);
    const double b = low_pad.y(), w = low_pad.z();
    if (b < kPadStartB_m || b > kPadStartB_m + kPadPlanarLength_m || w < col_.w_lo_m - 1e-12 || w > col_.w_hi_m + 1e-12)
      return unanswered_unless_apart(where);
    if (depth <= 0.0) return ColumnAnswer::kApart;
    out.depth_m = depth;
    out.normal = dir(normal_pad.x(), normal_pad.y(), normal_pad.z());
    out.pos = low + 0.5 * depth * out.normal;
    return ColumnAnswer::kContact;
  }

  // A ruled object's lowest line along a runs along its z (a face's or an edge's, or a
  // cylinder's generator; a face parallel to the pad placed nearest its centre): the deepest
  // point of the part on it is at the ridge, at an edge of the column or at the object's
  // end (its depth is linear in w but for the ridge's tent). `low` is a point of that line.
  bool flat_on_ruled_object(Vector3d& low, double& depth, Vector3d& normal_pad) const {
    const Vector3d& h = Eigen::Map<const Vector3d>(object_.half_m.data());
    const Vector3d line = Vector3d::UnitZ();
    // w along the line: w(z) = w(low) + dwdz (z - low.z), dwdz = the line's part along w.
    const double dwdz = to_distal_dir(line).z();
    if (std::abs(dwdz) < 0.5) return false;  // not held with its z across the pad
    const double w0 = to_distal_point(low).z();
    double best_depth = -INFINITY;
    Vector3d best = low;
    for (double w : {ridge_.w_mid, col_.w_lo_m, col_.w_hi_m}) {
      const double z = std::clamp(low.z() + (w - w0) / dwdz, -h.z(), h.z());
      const Vector3d x(low.x(), low.y(), z);
      const Vector3d xp = to_distal_point(x);
      if (xp.z() < col_.w_lo_m - 1e-12 || xp.z() > col_.w_hi_m + 1e-12) continue;
      const double d = kPadSurfaceOffset_m + ridge_.height(xp.z()) - xp.x();
      if (d > best_depth) {
        best_depth = d;
        best = x;
      }
    }
    if (!(best_depth > -INFINITY)) return false;
    low = best;
    depth = best_depth;
    const double off = to_distal_point(low).z() - ridge_.w_mid;
    if (std::abs(off) < 1e-9) {
      // On the ridge line (a convex kink of the pad) the normal is the object's there: the
      // direction to its nearest point from a point just outside it along -a.
      const Vector3d a_dir = dir(1.0, 0.0, 0.0);
      const Vector3d q = low - 1e-3 * a_dir;
      Vector3d p;
      if (!closest_point_outside(object_, q, p)) return false;
      normal_pad = to_distal_dir((p - q).normalized());
    } else {
      // On a facet (the object's end or corner on it): the facet's, a0 + kappa0 - k |w - w_mid|.
      normal_pad = Vector3d(1.0, 0.0, std::copysign(ridge_.slope(), off)).normalized();
    }
    // An edge of the object pressed into the pad: the least penetration is along the pad's
    // normal only if no face of the object offers less.
    const Vector3d deepest = low + depth * dir(normal_pad.x(), normal_pad.y(), normal_pad.z());
    return object_.shape == ObjectSolid::Shape::kCylinder || faces_overlap_at_least(depth, deepest);
  }

  // Along each face normal e of the object (box, prism), the pair overlaps by at least
  // min(max_col(e) - min_obj(e), max_obj(e) - min_col(e)), with the column's extent bounded
  // by points of it: the planar part's corners and its deepest point. True if every face's
  // overlap is at least `depth`.
  bool faces_overlap_at_least(double depth, const Vector3d& deepest) const {
    const Vector3d samples[5] = {point(kPadSurfaceOffset_m, kPadStartB_m, col_.w_lo_m),
                                 point(kPadSurfaceOffset_m, kPadStartB_m, col_.w_hi_m),
                                 point(kPadSurfaceOffset_m, kPadStartB_m + kPadPlanarLength_m, col_.w_lo_m),
                                 point(kPadSurfaceOffset_m, kPadStartB_m + kPadPlanarLength_m, col_.w_hi_m), deepest};
    for (const auto& f : object_.faces) {
      double col_min = INFINITY, col_max = -INFINITY;
      for (const auto& x : samples) {
        col_min = std::min(col_min, x.dot(f.normal));
        col_max = std::max(col_max, x.dot(f.normal));
      }
      if (std::min(col_max - f.lo_m, f.hi_m - col_min) < depth) return false;
    }
    return true;
  }

  // A curved object meets a facet, a plane: its deepest point into it is its lowest point
  // along the facet's normal (1, 0, s k), the plane's offset (a0 + kappa0 + s k w_mid). If
  // neither facet's point lies on its own side, the object meets the ridge line: there its
  // surface lies d^2 / 2 r_w above its lowest point (d its distance along w), with r_w its
  // radius of curvature along w, from how far the two facets' points lie apart.
  void flat_on_curved_object(const Vector3d& centre, Vector3d& low, double& depth, Vector3d& normal_pad) const {
    const double k = ridge_.slope();
    Vector3d low_pad = to_distal_point(low);
    depth = kPadSurfaceOffset_m + ridge_.height(low_pad.z()) - low_pad.x();
    Vector3d p_side[2], p_side_pad[2];
    for (int i = 0; i < 2; ++i) {
      const double side = i == 0 ? 1.0 : -1.0;
      const Vector3d n_f = Vector3d(1.0, 0.0, side * k).normalized();
      p_side[i] = lowest_point_along(object_, dir(n_f.x(), n_f.y(), n_f.z()), centre);
      p_side_pad[i] = to_distal_point(p_side[i]);
      if ((p_side_pad[i].z() - ridge_.w_mid) * side <= 0.0) continue;  // not on this facet's side
      depth = (kPadSurfaceOffset_m + col_.crown_m + side * k * ridge_.w_mid) * n_f.x() - p_side_pad[i].dot(n_f);
      low = p_side[i];
      normal_pad = n_f;
      return;
    }
    const double k_n = k / std::sqrt(1.0 + k * k);
    const double r_w = (p_side_pad[1].z() - p_side_pad[0].z()) / (2.0 * k_n);
    const double d_w = low_pad.z() - ridge_.w_mid;
    if (!(r_w > 0.0)) return;
    depth = kPadSurfaceOffset_m + col_.crown_m - low_pad.x() - d_w * d_w / (2.0 * r_w);
    low += dir(d_w * d_w / (2.0 * r_w), 0.0, -d_w);  // the object's surface over the ridge
    normal_pad = Vector3d(1.0, 0.0, d_w / r_w).normalized();
  }

  // The column reaches beyond the object's end (a prism shorter than the pad is wide): the
  // deepest candidate on that side is where the axis crosses the object's end plane
  // z = +-h (the axis is a line, its z linear in w), just inside.
  bool to_object_end(const Part& part, double w_side, AxisPoint& side) const {
    const double dz_dw = w_axis_.z();
    if (std::abs(dz_dw) < 0.5) return false;  // not held with its z across the pad
    const Vector3d q_mid = point(part.centre_a_m, part.centre_b_m, ridge_.w_mid);
    const double end_z = std::copysign(object_.half_m[2], (w_side - ridge_.w_mid) * dz_dw);
    const double w_end = ridge_.w_mid + (end_z - q_mid.z()) / dz_dw;
    const double w_in = w_end - std::copysign(1e-9, w_side - ridge_.w_mid);    // 1 nm inside
    if ((w_in - ridge_.w_mid) * (w_side - ridge_.w_mid) <= 0.0) return false;  // the ridge beyond the end
    Feature f = Feature::kFace;
    return at(part, w_in, side, &f) && f != Feature::kEnd;
  }

  // A sphere beside the column (its centre beyond a side of it): it meets the column's edge
  // there, the part's ring at that w; the ring's point nearest the centre is the contact.
  bool sphere_on_side_edge(const Part& part, const AxisPoint& lo, const AxisPoint& hi, ColumnContact& out) const {
    const bool beyond_hi = hi.along > 0.0;  // the centre lies toward larger w
    const double w = beyond_hi ? col_.w_hi_m : col_.w_lo_m;
    const AxisPoint& edge = beyond_hi ? hi : lo;
    const double r = object_.half_m[0];
    const Vector3d centre = edge.p + r * edge.n;  // the sphere's centre (object frame)
    const Vector3d c = point(part.centre_a_m, part.centre_b_m, w);
    Vector3d radial = centre - c;
    radial -= radial.dot(w_axis_) * w_axis_;
    if (!(radial.norm() > 0.0)) return false;
    radial.normalize();
    const Vector3d ring = c + part.radius_m * radial;  // the ridge is 0 at the column's edge
    const Vector3d to_centre = centre - ring;
    const double dist = to_centre.norm();
    if (!(dist > 0.0)) return false;
    out.depth_m = r - dist;
    out.normal = to_centre / dist;
    out.pos = 0.5 * (ring + (centre - r * out.normal));
    return true;
  }

  // Curved along w (sphere, ellipsoid): the object's point whose normal has no part along w
  // lies at the root w0 of that part (bisection within the column, or extrapolated beyond
  // it: the part is nearly linear in w). The ridge's facet rises toward the centre line by its
  // slope k while the object's surface, of radius r_w along w, recedes by dw^2 / 2 r_w: the
  // deepest point lies r_w k nearer the ridge (or on it), r_w k^2 / 2 deeper (4.6 um for
  // r_w = 30 mm), its normal turned by the shift / r_w. r_w from the change of the normal's
  // part along w across the column: d(along)/dw = -1 / (dist + r_w) (exact for a sphere). If
  // that point lies beyond the column, the object meets the column's side edge: a sphere's
  // contact there is closed-form, an ellipsoid's is MuJoCo's case.
  bool on_curved_object(const Part& part, AxisPoint& best, double& shift, double& gain, double& tilt,
                        ColumnContact& side_edge, bool& on_side_edge) const {
    AxisPoint lo, hi;
    if (!at(part, col_.w_lo_m, lo) || !at(part, col_.w_hi_m, hi)) return false;
    const double dalong_dw = (hi.along - lo.along) / (hi.w - lo.w);
    if (!(dalong_dw < 0.0)) return false;
    if ((lo.along > 0.0) != (hi.along > 0.0)) {
      for (int it = 0; it < 20; ++it) {  // 3.4 mm / 2^20: 3 nm
        AxisPoint mid;
        if (!at(part, 0.5 * (lo.w + hi.w), mid)) return false;
        ((mid.along > 0.0) == (lo.along > 0.0) ? lo : hi) = mid;
      }
      best = std::abs(lo.along) < std::abs(hi.along) ? lo : hi;
    } else {
      double w0 = lo.w - lo.along / dalong_dw;
      for (int it = 0; it < 3; ++it) {  // secant steps on the nearly linear part
        if (!at(part, w0, best)) return false;
        w0 -= best.along / dalong_dw;
      }
      if (!at(part, w0, best)) return false;
    }
    const double r_w = -1.0 / dalong_dw - best.dist;
    if (!(r_w > 0.0)) return false;
    const double k = ridge_.slope();
    const double to_ridge = ridge_.w_mid - best.w;
    const double s = std::min(r_w * k, std::abs(to_ridge));
    const double w_t = best.w + std::copysign(s, to_ridge);
    if (w_t < col_.w_lo_m - 1e-12 || w_t > col_.w_hi_m + 1e-12) {
      if (object_.shape != ObjectSolid::Shape::kSphere) return false;
      on_side_edge = sphere_on_side_edge(part, lo, hi, side_edge);
      return on_side_edge;
    }
    // The tent of the ridge continued beyond the column (below 0 there) at the root.
    const double tent_t = ridge_.crown * (1.0 - std::abs(w_t - ridge_.w_mid) / ridge_.half_width);
    gain = tent_t - ridge_.height(best.w) - s * s / (2.0 * r_w);
    shift = w_t - best.w;
    tilt = -shift / r_w;
    return true;
  }

  const PadColumnSolid& col_;
  const ObjectSolid& object_;
  const ColumnPlacement& place_;
  const Ridge ridge_;
  const Vector3d w_axis_;
  const bool ruled_;
};

}  // namespace

ColumnAnswer column_contact(const PadColumnSolid& col, const ObjectSolid& object, const ColumnPlacement& place,
                            ColumnContact& out) {
  return ColumnGeometry(col, object, place).answer(out);
}

}  // namespace telemanip::sim
