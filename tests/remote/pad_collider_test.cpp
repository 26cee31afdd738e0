// The analytic pad collider on random poses of the pinch (every shipped object and shapes made
// here: other sizes, flat and round, tilted out of the pinch plane), against two references:
//
// 1. MuJoCo's own narrow phase, MPR on the column meshes, which the collider replaces. Its
//    answers are approximations of the true solids, so the tolerances are the mesh's and MPR's
//    own errors: the column's arc is 12 chords, up to R (1 - cos(phi_end / 24)) = 10.7 um
//    inside the true arc, their vertices 2.27 mm apart (MPR's point on a face lands at or
//    between them: up to half a chord, 1.13 mm, from the tangency) and their facet normals
//    up to phi_end / 24 = 1.1 deg from the arc's. On curved objects MPR overstates the depth:
//    measured here against the deepest mesh vertex inside a cylinder, by up to 20 %. Normals
//    are compared on smooth objects only: on a flat face against the pad's ridge line MPR's
//    normal was measured up to 21 deg from the face's (its portal stops anywhere within
//    mpr_tolerance of depth); the exact comparison holds the normals there.
// 2. The exact deepest point of the true column surface (planar part, arc, ridge) inside the
//    object, by dense sampling against the object's exact signed distance (box, sphere,
//    cylinder, prism), or the object's edge deepest below the pad's surface where that is
//    deeper (an edge pressed into a face is the least penetration, not the face's point). Tight tolerances: the
//    sampling steps, and the ridge's facets (on a curved object the collider takes the point whose normal lies in the
//    pinch plane; the deepest point sits up to r x 0.018 from it, at most 2.4 um deeper for r = 30 mm).
#include <gtest/gtest.h>

#include <mujoco/mujoco.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "line_load.hpp"
#include "mujoco_model_xml.hpp"
#include "pad_collider.hpp"
#include "telemanip/common/units.hpp"
#include "telemanip/remote/finger_kinematics.hpp"
#include "telemanip/remote/sdh2_geometry.hpp"
#include "telemanip/sim/mujoco_hand.hpp"
#include "telemanip/sim/object_spec.hpp"

namespace telemanip::sim {
namespace {

using Eigen::Vector3d;
using namespace remote::sdh2;

constexpr double kChordDepth_m = 10.7e-6;
constexpr double kMprDepthShare = 0.20;
constexpr double kMprNormal_rad = 1.5 * kDegToRad;
constexpr double kMprPosition_m = 1.2e-3;
constexpr double kExactDepth_m = 3e-6;
constexpr double kExactPosition_m = 0.1e-3;
// The sampled deepest point's face normal: a sphere's turns by 85 um / r across a width step.
constexpr double kExactNormal_rad = 0.5 * kDegToRad;
// An object's edge across the ridge: its normal anywhere between the facets' (+-1.01 deg).
constexpr double kExactEdgeNormal_rad = 1.5 * kDegToRad;
constexpr double kColumnWidth_m = 3.4e-3;

struct Rig {
  ObjectSpec spec;
  mjModel* m = nullptr;
  mjData* d = nullptr;
  std::unique_ptr<PadCollider> collider;  // a contact per column in touch
  std::unique_ptr<PadCollider> ends;      // a line contact's ends only
  ObjectSolid solid;
  int object_geom = -1, object_body = -1, free_q = 0;
  std::vector<int> pads[2];
  std::vector<PadColumnExtent> extents = pad_column_extents();

  explicit Rig(const ObjectSpec& s) : spec(s) {
    MujocoHandParams params;
    params.analytic_pad_contacts = false;
    const MujocoHand hand(spec, params);  // for its model text: the object placed as in every run
    m = load_hand_model(hand.model_xml());
    d = mj_makeData(m);
    collider = make_pad_collider(m, spec, /*line_ends=*/false);
    ends = make_pad_collider(m, spec, /*line_ends=*/true);
    object_geom = mj_name2id(m, mjOBJ_GEOM, "object");
    object_body = mj_name2id(m, mjOBJ_BODY, "object");
    solid = object_solid_of(spec, object_geom, object_body);
    free_q = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "object_free")];
    for (int f = 0; f < 2; ++f) {
      for (int c = 0; c < 6; ++c) {
        const std::string name = std::string(f == 0 ? "L" : "R") + kPadGeomInfix + std::to_string(c);
        pads[f].push_back(mj_name2id(m, mjOBJ_GEOM, name.c_str()));
      }
    }
  }
  ~Rig() {
    ends.reset();
    collider.reset();
    mj_deleteData(d);
    mj_deleteModel(m);
  }
  // The pair as MuJoCo's collision driver orders it (the lower geom type first).
  std::pair<int, int> ordered(int pad) const {
    const int t1 = m->geom_type[object_geom], t2 = m->geom_type[pad];
    const bool object_first = t1 < t2 || (t1 == t2 && object_geom < pad);
    return object_first ? std::pair{object_geom, pad} : std::pair{pad, object_geom};
  }
  int mujoco(int pad, mjContact& c) const {
    const auto [g1, g2] = ordered(pad);
    return PadCollider::mujoco_function(m->geom_type[g1], m->geom_type[g2])(m, d, &c, g1, g2, 0.0);
  }
  int mine(int pad, mjContact& c) const {
    const auto [g1, g2] = ordered(pad);
    return collider->collide(d, &c, g1, g2);
  }
  int line_ends(int pad, mjContact& c) const {
    const auto [g1, g2] = ordered(pad);
    return ends->collide(d, &c, g1, g2);
  }
  void set_joint(const char* name, double v) { d->qpos[m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, name)]] = v; }
};

// A random pose: the object near its start, any yaw, tilted out of the pinch plane by up to
// max_tilt; each finger closed until MuJoCo's deepest penetration of its pad is a random
// target in [-0.1, 0.25] mm (a held object presses the pads 20-70 um deep; MPR is itself
// inexact far deeper), by bisection on the proximal joint at a random distal tilt.
void random_pose(Rig& r, std::mt19937_64& rng, double max_tilt_deg) {
  auto uni = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  mj_resetData(r.m, r.d);
  const double yaw = uni(-kPi, kPi), tx = uni(-max_tilt_deg, max_tilt_deg) * kDegToRad,
               ty = uni(-max_tilt_deg, max_tilt_deg) * kDegToRad;
  double* q = r.d->qpos + r.free_q;
  q[0] += uni(-2e-3, 2e-3);
  q[1] += uni(-4e-3, 4e-3);
  q[2] += uni(-3e-3, 3e-3);
  double qz[4] = {std::cos(yaw / 2), 0, 0, std::sin(yaw / 2)}, qx[4] = {std::cos(tx / 2), std::sin(tx / 2), 0, 0},
         qy[4] = {std::cos(ty / 2), 0, std::sin(ty / 2), 0}, qzx[4];
  mju_mulQuat(qzx, qz, qx);
  mju_mulQuat(q + 3, qzx, qy);
  for (int f = 0; f < 2; ++f) {
    const char* j1 = f == 0 ? "L_q1" : "R_q1";
    const char* j2 = f == 0 ? "L_q2" : "R_q2";
    const double tilt = uni(-15.0, 40.0) * kDegToRad, target = uni(-0.1e-3, 0.25e-3);
    double lo = -45 * kDegToRad, hi = 45 * kDegToRad;
    for (int it = 0; it < 40; ++it) {
      const double mid = 0.5 * (lo + hi);
      r.set_joint(j1, mid);
      r.set_joint(j2, tilt - mid);
      mj_kinematics(r.m, r.d);
      double deepest = -1.0;
      for (int g : r.pads[f]) {
        mjContact c{};
        if (r.mujoco(g, c) > 0) deepest = std::max(deepest, -c.dist);
      }
      (deepest < target ? lo : hi) = mid;
    }
    r.set_joint(j1, lo);
    r.set_joint(j2, tilt - lo);
  }
  mj_kinematics(r.m, r.d);
}

// The object's signed distance at x (its body frame) where x is inside (negative), exact for
// a box, sphere, cylinder and prism, with its gradient (the outward normal of the nearest
// face); +1 outside (only inside points matter here).
double inside_distance(const ObjectSolid& o, const Vector3d& x, Vector3d* gradient = nullptr) {
  const auto& h = o.half_m;
  double sd = 1.0;
  Vector3d g = Vector3d::Zero();
  auto face = [&](double d, const Vector3d& n) {
    if (g.isZero() || d > sd) {
      sd = d;
      g = n;
    }
  };
  switch (o.shape) {
    case ObjectSolid::Shape::kBox:
      for (int i = 0; i < 3; ++i) face(std::abs(x[i]) - h[i], std::copysign(1.0, x[i]) * Vector3d::Unit(i));
      break;
    case ObjectSolid::Shape::kSphere:
      face(x.norm() - h[0], x.normalized());
      break;
    case ObjectSolid::Shape::kCylinder:
      face(std::hypot(x.x(), x.y()) - h[0], Vector3d(x.x(), x.y(), 0.0).normalized());
      face(std::abs(x.z()) - h[2], std::copysign(1.0, x.z()) * Vector3d::UnitZ());
      break;
    case ObjectSolid::Shape::kPrism: {
      face(std::abs(x.z()) - h[2], std::copysign(1.0, x.z()) * Vector3d::UnitZ());
      const auto& p = o.polygon_m;
      for (std::size_t i = 0; i < p.size(); ++i) {
        const auto& a = p[i];
        const auto& b = p[(i + 1) % p.size()];
        const Eigen::Vector2d n = Eigen::Vector2d(b[1] - a[1], a[0] - b[0]).normalized();
        face(n.x() * (x.x() - a[0]) + n.y() * (x.y() - a[1]), Vector3d(n.x(), n.y(), 0.0));
      }
      break;
    }
    case ObjectSolid::Shape::kEllipsoid:
      return 1.0;  // no closed form
  }
  if (gradient) *gradient = g;
  return sd < 0.0 ? sd : 1.0;
}

struct Deepest {
  double depth_m = 0.0;
  Vector3d at_world = Vector3d::Zero();
  Vector3d normal_world = Vector3d::Zero();  // into the object: its nearest face's, reversed
  bool edge = false;                         // an edge of the object pressed into the pad
  double spread_m = 0.0;                     // extent of the points within 0.5 um of the deepest (an area contact)
};

// The true column surface (ridge included) sampled every 20 um of arc length and 85 um of
// width: its point deepest inside the object.
Deepest exact_deepest(const Rig& r, int pad_side, int column) {
  const auto& e = r.extents[static_cast<std::size_t>(column)];
  const double mirror = pad_side == 0 ? 1.0 : -1.0;
  const int body = mj_name2id(r.m, mjOBJ_BODY, pad_side == 0 ? "L_dist" : "R_dist");
  using Mat = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
  const Eigen::Map<const Mat> Rp(r.d->xmat + 9 * body), Ro(r.d->xmat + 9 * r.object_body);
  const Eigen::Map<const Vector3d> tp(r.d->xpos + 3 * body), to(r.d->xpos + 3 * r.object_body);
  const double w_mid = 0.5 * (e.w_lo_m + e.w_hi_m), half = 0.5 * (e.w_hi_m - e.w_lo_m);
  Deepest best;
  std::vector<std::pair<double, Vector3d>> inside;
  constexpr int kWidthSteps = 40;
  for (double s = 0.0; s <= e.s_end_m + 1e-12; s += 20e-6) {
    const Eigen::Vector2d ab = remote::pad_point_in_distal(s), n = remote::pad_normal_in_distal(s);
    for (int k = 0; k <= kWidthSteps; ++k) {
      const double w = e.w_lo_m + (e.w_hi_m - e.w_lo_m) * k / kWidthSteps;
      const double ridge = kColumnCrown_m * std::max(0.0, 1.0 - std::abs(w - w_mid) / half);
      const Eigen::Vector2d p = ab + ridge * n;
      const Vector3d world = Rp * Vector3d(mirror * p.x(), p.y(), w) + tp;
      Vector3d grad;
      const double sd = inside_distance(r.solid, Ro.transpose() * (world - to), &grad);
      if (sd >= 0.0) continue;
      if (-sd > best.depth_m) {
        best.depth_m = -sd;
        best.at_world = world;
        best.normal_world = -(Ro * grad);
      }
      inside.emplace_back(-sd, world);
    }
  }
  for (const auto& [depth, x] : inside) {
    if (depth > best.depth_m - 0.5e-6) best.spread_m = std::max(best.spread_m, (x - best.at_world).norm());
  }
  // The other view, for an object's edge pressed into the pad (where the pad's deepest point
  // inside the object understates the least penetration): the object's edges along z
  // sampled every 20 um, each point's depth below the pad's surface (the planar part or the
  // arc, with the ridge), the deepest one moved out along the pad's normal (without the
  // ridge's facets: the normal of an edge across the ridge is anywhere in their +-1 deg).
  std::vector<Eigen::Vector2d> verts;
  if (r.solid.shape == ObjectSolid::Shape::kBox) {
    for (double sx : {-1.0, 1.0})
      for (double sy : {-1.0, 1.0}) verts.emplace_back(sx * r.solid.half_m[0], sy * r.solid.half_m[1]);
  } else if (r.solid.shape == ObjectSolid::Shape::kPrism) {
    for (const auto& v : r.solid.polygon_m) verts.emplace_back(v[0], v[1]);
  }
  const Eigen::Vector2d arc_c(kPadSurfaceOffset_m - kPadRadius_m, kPadStartB_m + kPadPlanarLength_m);
  const double phi_end = (e.s_end_m - kPadPlanarLength_m) / kPadRadius_m;
  const double hz = r.solid.half_m[2];
  for (const auto& v : verts) {
    for (double z = -hz; z <= hz + 1e-12; z += 20e-6) {
      const Vector3d world = Ro * Vector3d(v.x(), v.y(), z) + to;
      const Vector3d l = Rp.transpose() * (world - tp);
      const double a = mirror * l.x(), b = l.y(), w = l.z();
      if (w < e.w_lo_m || w > e.w_hi_m || a < 0.0 || b < kPadStartB_m) continue;
      const double ridge = kColumnCrown_m * std::max(0.0, 1.0 - std::abs(w - w_mid) / half);
      double top;
      Eigen::Vector2d n;
      if (b <= arc_c.y()) {
        top = kPadSurfaceOffset_m + ridge - a;
        n = Eigen::Vector2d(1.0, 0.0);
      } else {
        const Eigen::Vector2d rel = Eigen::Vector2d(a, b) - arc_c;
        if (std::atan2(rel.y(), rel.x()) > phi_end) continue;
        top = kPadRadius_m + ridge - rel.norm();
        n = rel.normalized();
      }
      // Its depth below the top only: pushing the object out through the column's side
      // takes the whole width the edge crosses (the column's sides are the slicing's, the
      // pad goes on beyond them).
      const double depth = top;
      if (depth > best.depth_m + 0.5e-6) {
        best.depth_m = depth;
        const Vector3d n_world = Rp * Vector3d(mirror * n.x(), n.y(), 0.0);
        best.at_world = world + depth * n_world;
        best.normal_world = n_world;
        best.spread_m = 0.0;
        best.edge = true;
      }
    }
  }
  return best;
}

struct Stats {
  int pairs = 0, compared = 0, fallback = 0, failures = 0;
  double worst_depth_m = 0, worst_normal_rad = 0, worst_position_m = 0;
};

void report(const char* against, const ObjectSpec& spec, const Stats& s) {
  std::printf(
      "%-8s %-16s %5d pairs, %4d contacts compared, %4d to MuJoCo (%2.0f %%): depth %5.1f um, normal %.2f deg, "
      "position %.3f mm, %d outside tolerance\n",
      against, spec.name.c_str(), s.pairs, s.compared, s.fallback, 100.0 * s.fallback / s.pairs, s.worst_depth_m * 1e6,
      s.worst_normal_rad / kDegToRad, s.worst_position_m * 1e3, s.failures);
}

double angle_between(const double* a, const double* b) {
  return std::acos(std::clamp(mju_dot3(a, b), -1.0, 1.0));
}

// The distance between two points with its part along the column's w axis beyond the
// column's half width removed: a line contact's point may lie anywhere along the ridge.
double across_the_line(const Rig& r, int pad, const double* a, const double* b) {
  const double* R = r.d->xmat + 9 * r.m->geom_bodyid[pad];
  const double w_axis[3] = {R[2], R[5], R[8]};
  double diff[3];
  mju_sub3(diff, a, b);
  const double along = mju_dot3(diff, w_axis);
  const double across = std::sqrt(std::max(0.0, mju_dot3(diff, diff) - along * along));
  return std::max(across, std::abs(along) - 0.5 * kColumnWidth_m);
}

// Calls each(rig, finger, column, geom) for every pad column on `poses` random poses.
template <class Each>
void for_every_column(const ObjectSpec& spec, int poses, double max_tilt_deg, unsigned seed, Each&& each) {
  Rig r(spec);
  std::mt19937_64 rng(seed);
  for (int pose = 0; pose < poses; ++pose) {
    random_pose(r, rng, max_tilt_deg);
    for (int f = 0; f < 2; ++f) {
      for (int c = 0; c < 6; ++c) each(r, pose, f, c, r.pads[f][static_cast<std::size_t>(c)]);
    }
  }
}

Stats against_mujoco(const ObjectSpec& spec, int poses, double max_tilt_deg, unsigned seed) {
  Stats st;
  for_every_column(spec, poses, max_tilt_deg, seed, [&](Rig& r, int pose, int, int, int g) {
    mjContact mine{}, theirs{};
    const int n_mine = r.mine(g, mine), n_theirs = r.mujoco(g, theirs);
    ++st.pairs;
    if (n_mine < 0) {
      ++st.fallback;
      return;
    }
    const double d_mine = n_mine ? -mine.dist : 0.0, d_theirs = n_theirs ? -theirs.dist : 0.0;
    const double depth_tol = kChordDepth_m + kMprDepthShare * std::max(d_mine, d_theirs);
    if (n_mine != n_theirs) {  // only a graze may be seen by one and not the other
      if (std::max(d_mine, d_theirs) > depth_tol) ++st.failures;
      return;
    }
    if (!n_mine) return;
    ++st.compared;
    const double dd = std::abs(d_mine - d_theirs), dn = angle_between(mine.frame, theirs.frame),
                 dp = across_the_line(r, g, mine.pos, theirs.pos);
    st.worst_depth_m = std::max(st.worst_depth_m, dd);
    st.worst_normal_rad = std::max(st.worst_normal_rad, dn);
    st.worst_position_m = std::max(st.worst_position_m, dp);
    const bool smooth = spec.shape == "sphere" || spec.shape == "cylinder" || spec.shape == "ellipsoid";
    if (dd > depth_tol || (smooth && dn > kMprNormal_rad) || dp > kMprPosition_m) {
      ++st.failures;
      std::fprintf(stderr,
                   "%s pose %d geom %d: mine %.1f um n(%.3f %.3f %.3f) p(%.2f %.2f %.2f) | MuJoCo %.1f um n(%.3f "
                   "%.3f %.3f) p(%.2f %.2f %.2f)\n",
                   spec.name.c_str(), pose, g, d_mine * 1e6, mine.frame[0], mine.frame[1], mine.frame[2],
                   mine.pos[0] * 1e3, mine.pos[1] * 1e3, mine.pos[2] * 1e3, d_theirs * 1e6, theirs.frame[0],
                   theirs.frame[1], theirs.frame[2], theirs.pos[0] * 1e3, theirs.pos[1] * 1e3, theirs.pos[2] * 1e3);
    }
  });
  report("MuJoCo", spec, st);
  return st;
}

Stats against_exact(const ObjectSpec& spec, int poses, double max_tilt_deg, unsigned seed) {
  Stats st;
  for_every_column(spec, poses, max_tilt_deg, seed, [&](Rig& r, int pose, int f, int c, int g) {
    mjContact mine{};
    const int n_mine = r.mine(g, mine);
    ++st.pairs;
    if (n_mine < 0) {
      ++st.fallback;
      return;
    }
    const Deepest ref = exact_deepest(r, f, c);
    const double d_mine = n_mine ? -mine.dist : 0.0;
    if ((n_mine > 0) != (ref.depth_m > 0.0)) {
      if (std::max(d_mine, ref.depth_m) > kExactDepth_m) {
        ++st.failures;
        std::fprintf(stderr, "%s pose %d column %d/%d: mine %d (%.2f um), exact %.2f um\n", spec.name.c_str(), pose, f,
                     c, n_mine, d_mine * 1e6, ref.depth_m * 1e6);
      }
      return;
    }
    if (!n_mine) return;
    ++st.compared;
    const double dd = std::abs(d_mine - ref.depth_m);
    // The collider's point is midway between the surfaces: the pad's deepest point moved
    // half the depth along the normal (from geom1 to geom2; into the object when the pad
    // is geom1).
    const double sign = r.ordered(g).first == g ? 1.0 : -1.0;
    double pad_point[3];
    for (int k = 0; k < 3; ++k) pad_point[k] = mine.pos[k] + sign * 0.5 * d_mine * mine.frame[k];
    const double dp = ref.spread_m > kExactPosition_m ? 0.0 : across_the_line(r, g, pad_point, ref.at_world.data());

    double into[3];
    for (int k = 0; k < 3; ++k) into[k] = sign * mine.frame[k];
    // An area contact (points within 0.5 um of the deepest spread beyond the position
    // tolerance): the reference's point is any of them, and with it its nearest face.
    const bool area = ref.spread_m > kExactPosition_m;
    const double dn = area ? 0.0 : angle_between(into, ref.normal_world.data());
    st.worst_depth_m = std::max(st.worst_depth_m, dd);
    st.worst_position_m = std::max(st.worst_position_m, dp);
    st.worst_normal_rad = std::max(st.worst_normal_rad, dn);
    if (dd > kExactDepth_m || dp > kExactPosition_m || dn > (ref.edge ? kExactEdgeNormal_rad : kExactNormal_rad)) {
      ++st.failures;
      std::fprintf(stderr,
                   "%s pose %d column %d/%d: depth %.2f vs exact %.2f um, point %.3f mm off: pad point (%.3f %.3f "
                   "%.3f) exact (%.3f %.3f %.3f) spread %.3f\n",
                   spec.name.c_str(), pose, f, c, d_mine * 1e6, ref.depth_m * 1e6, dp * 1e3, pad_point[0] * 1e3,
                   pad_point[1] * 1e3, pad_point[2] * 1e3, ref.at_world.x() * 1e3, ref.at_world.y() * 1e3,
                   ref.at_world.z() * 1e3, ref.spread_m * 1e3);
    }
  });
  report("exact", spec, st);
  return st;
}

// The line-ends collider against the per-column one on the same poses: it gives the solver a
// subset of the same contacts, bit for bit, and MuJoCo the same columns; withholds only
// columns inside a run of columns in touch (a column MuJoCo answers ends a run) whose depth lies on the chord between
// the kept columns either side (within the tolerance line_load.hpp states); and on a flat object keeps exactly a run's
// two ends.
struct EndsStats {
  int pads = 0, long_runs = 0, failures = 0;
  double contacts_columns = 0, contacts_ends = 0;
};

EndsStats line_ends_against_columns(const ObjectSpec& spec, int poses, double max_tilt_deg, unsigned seed) {
  EndsStats st;
  Rig r(spec);
  std::mt19937_64 rng(seed);
  const bool flat = spec.shape == "box" || spec.shape == "prism";
  auto fail = [&](int pose, int f, const char* what) {
    ++st.failures;
    std::fprintf(stderr, "%s pose %d pad %d: %s\n", spec.name.c_str(), pose, f, what);
  };
  for (int pose = 0; pose < poses; ++pose) {
    random_pose(r, rng, max_tilt_deg);
    for (int f = 0; f < 2; ++f) {
      std::array<mjContact, 6> col{}, end{};
      std::array<int, 6> n_col{}, n_end{};
      std::array<double, 6> depth{};
      std::uint32_t touching = 0, returned = 0;
      for (int c = 0; c < 6; ++c) {
        const int g = r.pads[f][static_cast<std::size_t>(c)];
        const auto k = static_cast<std::size_t>(c);
        n_col[k] = r.mine(g, col[k]);
        n_end[k] = r.line_ends(g, end[k]);
        if (n_col[k] > 0) touching |= 1u << c, depth[k] = -col[k].dist;
        if (n_end[k] > 0) returned |= 1u << c;
        if (n_end[k] > 0 && n_col[k] <= 0) fail(pose, f, "a contact given to the solver where the column has none");
        if ((n_end[k] < 0) != (n_col[k] < 0)) fail(pose, f, "the two colliders differ on what MuJoCo must answer");
      }
      if (!touching) continue;
      ++st.pads;
      st.contacts_columns += std::popcount(touching);
      st.contacts_ends += std::popcount(returned);
      if ((returned & ~touching) || r.ends->dropped_columns(f) != (touching & ~returned))
        fail(pose, f, "the withheld columns are not the touching ones the solver lacks");
      // Each contact given to the solver: the column's own, bit for bit, except for a run that
      // kept only its two ends, whose two contacts sit at Gauss's points between the end
      // columns' own contacts (line_load.hpp), standing for half the run each.
      for (int c = 0; c < 6; ++c) {
        if (!(returned >> c & 1u)) continue;
        const auto k = static_cast<std::size_t>(c);
        int a = c, b = c;
        while (a > 0 && (touching >> (a - 1) & 1u)) --a;
        while (b < 5 && (touching >> (b + 1) & 1u)) ++b;
        const bool two_ends = b - a >= 2 && std::popcount(returned >> a & ((2u << (b - a)) - 1u)) == 2;
        double weight = 1.0;
        for (int j = c - 1; j >= 0 && !(returned >> j & 1u) && (touching >> j & 1u); --j) weight += 0.5;
        for (int j = c + 1; j < 6 && !(returned >> j & 1u) && (touching >> j & 1u); ++j) weight += 0.5;
        if (r.ends->solver_weight(f, c) != weight)
          fail(pose, f, "a solver contact's weight is not its share of the line");
        if (!two_ends) {
          if (std::memcmp(&col[k].dist, &end[k].dist, sizeof col[k].dist) != 0 ||
              std::memcmp(col[k].pos, end[k].pos, sizeof col[k].pos) != 0 ||
              std::memcmp(col[k].frame, end[k].frame, sizeof col[k].frame) != 0)
            fail(pose, f, "a contact given to the solver differs from the column's own");
          continue;
        }
        const double t = line_end_fraction(b - a + 1), u = c == a ? t : 1.0 - t;
        const auto& ca = col[static_cast<std::size_t>(a)];
        const auto& cb = col[static_cast<std::size_t>(b)];
        double n[3], nn = 0.0;
        for (int i = 0; i < 3; ++i) n[i] = ca.frame[i] + u * (cb.frame[i] - ca.frame[i]), nn += n[i] * n[i];
        bool off = std::abs(end[k].dist - (ca.dist + u * (cb.dist - ca.dist))) > 1e-12;
        for (int i = 0; i < 3; ++i) {
          off = off || std::abs(end[k].pos[i] - (ca.pos[i] + u * (cb.pos[i] - ca.pos[i]))) > 1e-12 ||
                std::abs(end[k].frame[i] - n[i] / std::sqrt(nn)) > 1e-9;
        }
        if (off) fail(pose, f, "a line end's contact is not at Gauss's point between its end columns");
      }
      for (int a = 0; a < 6;) {  // each run a..b of columns in touch
        if (!(touching >> a & 1u)) {
          ++a;
          continue;
        }
        int b = a;
        while (b + 1 < 6 && (touching >> (b + 1) & 1u)) ++b;
        if (!(returned >> a & 1u) || !(returned >> b & 1u)) fail(pose, f, "a run's end was withheld");
        const double deepest = *std::max_element(depth.begin() + a, depth.begin() + b + 1);
        for (int k = a + 1; k < b; ++k) {
          if (returned >> k & 1u) continue;
          int lo = k, hi = k;
          while (!(returned >> lo & 1u)) --lo;
          while (!(returned >> hi & 1u)) ++hi;
          const double chord =
              depth[static_cast<std::size_t>(lo)] +
              (k - lo) * (depth[static_cast<std::size_t>(hi)] - depth[static_cast<std::size_t>(lo)]) / (hi - lo);
          if (std::abs(depth[static_cast<std::size_t>(k)] - chord) > kLineDepthTolerance * deepest)
            fail(pose, f, "a withheld column is off the chord of the kept ones");
        }
        if (b - a >= 2) {
          ++st.long_runs;
          if (flat && std::popcount(returned >> a & ((2u << (b - a)) - 1u)) != 2)
            fail(pose, f, "a flat face's line kept more than its two ends");
        }
        a = b + 1;
      }
    }
  }
  std::printf("%-16s line ends: %d pads in touch, %d runs of 3+ columns, contacts per pad %.2f -> %.2f\n",
              spec.name.c_str(), st.pads, st.long_runs, st.contacts_columns / std::max(1, st.pads),
              st.contacts_ends / std::max(1, st.pads));
  return st;
}

ObjectSpec shape(std::string name, std::string kind, std::vector<double> size_mm,
                 std::vector<std::pair<double, double>> vertices = {}) {
  ObjectSpec o;
  o.name = std::move(name);
  o.shape = std::move(kind);
  o.size_mm = std::move(size_mm);
  o.vertices_mm = std::move(vertices);
  return o;
}

struct Case {
  ObjectSpec spec;
  double max_tilt_deg;
};
std::vector<Case> made_here() {
  return {
      {shape("box_30x50x20", "box", {30, 50, 20}), 1.0},
      {shape("box_tilted", "box", {36, 36, 36}), 4.0},
      {shape("sphere_r10", "sphere", {10}), 3.0},
      {shape("sphere_r30", "sphere", {30}), 3.0},
      {shape("cylinder_r12", "cylinder", {12, 40}), 2.0},
      {shape("ellipsoid_20x12", "ellipsoid", {20, 12, 9}), 3.0},
      {shape("prism_penta", "prism", {25}, {{18, 0}, {5.6, 17.1}, {-14.6, 10.6}, {-14.6, -10.6}, {5.6, -17.1}}), 2.0}};
}

void expect_within(const Stats& s, const std::string& name) {
  EXPECT_EQ(s.failures, 0) << name;
  EXPECT_GE(s.compared, 30) << name << ": too few contacts compared for the test to mean anything";
}

TEST(PadCollider, AgreesWithMujocoOnEveryShippedObject) {
  for (const auto& name : shipped_object_names()) expect_within(against_mujoco(load_object(name), 150, 1.0, 7), name);
}

TEST(PadCollider, AgreesWithMujocoOnShapesNotShipped) {
  for (const auto& c : made_here()) expect_within(against_mujoco(c.spec, 150, c.max_tilt_deg, 11), c.spec.name);
}

TEST(PadCollider, GivesTheSolverALineContactsEndsOnly) {
  std::vector<Case> cases = made_here();
  for (const auto& name : shipped_object_names()) cases.push_back({load_object(name), 1.0});
  int long_runs = 0;
  for (const auto& c : cases) {
    const EndsStats st = line_ends_against_columns(c.spec, 150, c.max_tilt_deg, 17);
    EXPECT_EQ(st.failures, 0) << c.spec.name;
    EXPECT_GE(st.pads, 30) << c.spec.name << ": too few pads in touch for the test to mean anything";
    long_runs += st.long_runs;
  }
  EXPECT_GE(long_runs, 200) << "too few line contacts across three columns or more";
}

// Two tests, not one, so that ctest runs them side by side (the dense reference is slow).
void expect_exact_on(const std::vector<Case>& cases) {
  for (const auto& c : cases) {
    if (c.spec.shape == "ellipsoid") continue;  // no closed-form distance to compare with
    expect_within(against_exact(c.spec, 60, c.max_tilt_deg, 13), c.spec.name);
  }
}

TEST(PadCollider, MatchesTheExactSolidsOnShippedShapes) {
  std::vector<Case> cases;
  for (const char* name : {"box40", "cylinder_r20", "sphere_r15", "prism_hex"})
    cases.push_back({load_object(name), 1.0});
  expect_exact_on(cases);
}

TEST(PadCollider, MatchesTheExactSolidsOnShapesNotShipped) {
  expect_exact_on(made_here());
}

}  // namespace
}  // namespace telemanip::sim
