#include "pad_collider.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <string>

#include <Eigen/Core>

#include "column_contact.hpp"
#include "line_load.hpp"
#include "mujoco_model_xml.hpp"
#include "telemanip/common/config_error.hpp"
#include "telemanip/remote/sdh2_geometry.hpp"

namespace telemanip::sim {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using namespace remote::sdh2;

namespace {

// Models with a collider: a fixed table scanned by the hook (no lock, no allocation on the
// physics step). 32 hands at once in one process is far more than any program here builds.
constexpr int kSlots = 32;
std::array<std::atomic<const mjModel*>, kSlots> g_models{};
std::array<std::atomic<const PadCollider*>, kSlots> g_colliders{};
mjfCollision g_mujoco[mjNGEOMTYPES][mjNGEOMTYPES];
std::once_flag g_install_once;

int pad_collision_hook(const mjModel* m, const mjData* d, mjContact* con, int g1, int g2, mjtNum margin) {
  if (margin == 0.0) {
    for (int i = 0; i < kSlots; ++i) {
      if (g_models[static_cast<std::size_t>(i)].load(std::memory_order_acquire) != m) continue;
      if (const PadCollider* c = g_colliders[static_cast<std::size_t>(i)].load(std::memory_order_acquire)) {
        const int n = c->collide(d, con, g1, g2);
        if (n >= 0) return n;
      }
      break;
    }
  }
  return g_mujoco[m->geom_type[g1]][m->geom_type[g2]](m, d, con, g1, g2, margin);
}

void install_hook() {
  std::call_once(g_install_once, [] {
    for (int a = 0; a < mjNGEOMTYPES; ++a) {
      for (int b = 0; b < mjNGEOMTYPES; ++b) g_mujoco[a][b] = mjCOLLISIONFUNC[a][b];
    }
    for (int t : {mjGEOM_SPHERE, mjGEOM_ELLIPSOID, mjGEOM_CYLINDER, mjGEOM_BOX, mjGEOM_MESH}) {
      if (mjCOLLISIONFUNC[t][mjGEOM_MESH]) mjCOLLISIONFUNC[t][mjGEOM_MESH] = pad_collision_hook;
      if (mjCOLLISIONFUNC[mjGEOM_MESH][t]) mjCOLLISIONFUNC[mjGEOM_MESH][t] = pad_collision_hook;
    }
  });
}

struct Pose {
  Matrix3d R;  // body to world
  Vector3d t;
};
Pose pose_of(const mjData* d, int body) {
  Pose p;
  p.R = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->xmat + 9 * body);
  p.t = Eigen::Map<const Vector3d>(d->xpos + 3 * body);
  return p;
}

}  // namespace

ObjectSolid object_solid_of(const ObjectSpec& spec, int geom, int body) {
  ObjectSolid o;
  o.geom = geom;
  o.body = body;
  const auto& s = spec.size_mm;
  if (spec.shape == "box") {
    o.shape = ObjectSolid::Shape::kBox;
    o.half_m = {0.5e-3 * s[0], 0.5e-3 * s[1], 0.5e-3 * s[2]};
  } else if (spec.shape == "sphere") {
    o.shape = ObjectSolid::Shape::kSphere;
    o.half_m = {1e-3 * s[0], 1e-3 * s[0], 1e-3 * s[0]};
  } else if (spec.shape == "cylinder") {
    o.shape = ObjectSolid::Shape::kCylinder;
    o.half_m = {1e-3 * s[0], 1e-3 * s[0], 0.5e-3 * s[1]};
  } else if (spec.shape == "ellipsoid") {
    o.shape = ObjectSolid::Shape::kEllipsoid;
    o.half_m = {1e-3 * s[0], 1e-3 * s[1], 1e-3 * s[2]};
  } else if (spec.shape == "prism") {
    o.shape = ObjectSolid::Shape::kPrism;
    o.half_m = {0.0, 0.0, 0.5e-3 * s[0]};
    for (const auto& [x, y] : spec.vertices_mm) o.polygon_m.push_back({1e-3 * x, 1e-3 * y});
  } else {
    throw ConfigError("pad collider: unknown object shape '" + spec.shape + "'");
  }
  const auto& h = o.half_m;
  if (o.shape == ObjectSolid::Shape::kBox) {
    for (int i = 0; i < 3; ++i)
      o.faces.push_back({Vector3d::Unit(i), -h[static_cast<std::size_t>(i)], h[static_cast<std::size_t>(i)]});
  } else if (o.shape == ObjectSolid::Shape::kPrism) {
    const auto& poly = o.polygon_m;
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const auto& a = poly[i];
      const auto& b = poly[(i + 1) % poly.size()];
      const Vector3d e = Vector3d(b[1] - a[1], a[0] - b[0], 0.0).normalized();  // outward (ccw)
      double lo = INFINITY;
      for (const auto& v : poly) lo = std::min(lo, e.x() * v[0] + e.y() * v[1]);
      o.faces.push_back({e, lo, e.x() * a[0] + e.y() * a[1]});
    }
    o.faces.push_back({Vector3d::UnitZ(), -h[2], h[2]});
  }
  return o;
}

PadCollider::PadCollider(const mjModel* m, std::vector<PadColumnSolid> columns, ObjectSolid object, bool line_ends)
    : columns_(std::move(columns)),
      column_of_geom_(static_cast<std::size_t>(m->ngeom), -1),
      object_(std::move(object)),
      first_column_of_pad_(2, -1),
      line_ends_(line_ends) {
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    const auto& c = columns_[i];
    if (c.pad < 0 || c.pad > 1 || c.column < 0 || c.column >= kMaxColumns)
      throw ConfigError("pad collider: a column outside the two pads' " + std::to_string(kMaxColumns) + " columns");
    column_of_geom_[static_cast<std::size_t>(c.geom)] = static_cast<int>(i);
    if (c.column == 0) first_column_of_pad_[static_cast<std::size_t>(c.pad)] = static_cast<int>(i);
  }
  // One pad's columns are consecutive in columns_, in order (pass_of relies on it).
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    const auto& c = columns_[i];
    const int first = first_column_of_pad_[static_cast<std::size_t>(c.pad)];
    if (first < 0 || first + c.column != static_cast<int>(i) ||
        columns_[static_cast<std::size_t>(first)].body != c.body)
      throw ConfigError("pad collider: a pad's columns must be listed in order, on one body");
  }
  install_hook();
  for (int i = 0; i < kSlots; ++i) {
    const mjModel* empty = nullptr;
    auto& key = g_models[static_cast<std::size_t>(i)];
    if (key.load() != nullptr) continue;
    g_colliders[static_cast<std::size_t>(i)].store(this, std::memory_order_release);
    if (key.compare_exchange_strong(empty, m, std::memory_order_acq_rel)) {
      slot_ = i;
      break;
    }
  }
  // No free slot: this model keeps MuJoCo's own functions (slower, the same physics).
}

PadCollider::~PadCollider() {
  if (slot_ < 0) return;
  g_models[static_cast<std::size_t>(slot_)].store(nullptr, std::memory_order_release);
}

mjfCollision PadCollider::mujoco_function(int type1, int type2) {
  install_hook();
  return g_mujoco[type1][type2];
}

int PadCollider::column_index(int geom) const {
  return geom >= 0 && geom < static_cast<int>(column_of_geom_.size()) ? column_of_geom_[static_cast<std::size_t>(geom)]
                                                                      : -1;
}

int PadCollider::collide(const mjData* d, mjContact* con, int g1, int g2) const {
  int col = column_index(g1);
  bool pad_first = true;
  if (col < 0 || g2 != object_.geom) {
    col = column_index(g2);
    pad_first = false;
    if (col < 0 || g1 != object_.geom) return -1;
  }
  const PadColumnSolid& column = columns_[static_cast<std::size_t>(col)];
  const PadPass& pass = pass_of(d, column.pad);
  const auto k = static_cast<std::size_t>(column.column);
  switch (pass.answer[k]) {
    case ColumnAnswer::kNotAnswered:
      ++counts_.fallback;
      return -1;
    case ColumnAnswer::kApart:
      ++counts_.analytic;
      return 0;
    case ColumnAnswer::kContact:
      break;
  }
  ++counts_.analytic;
  if (!(pass.returned >> k & 1u)) return 0;
  const Pose obj = pose_of(d, object_.body);
  fill(con, pass.solver[k], obj.R, obj.t, pad_first);
  return 1;
}

const PadCollider::PadPass& PadCollider::pass_of(const mjData* d, int pad) const {
  PadPass& pass = pass_[static_cast<std::size_t>(pad)];
  const int first = first_column_of_pad_[static_cast<std::size_t>(pad)];
  const int body = columns_[static_cast<std::size_t>(first)].body;
  std::array<double, 24> poses;
  std::copy_n(d->xpos + 3 * body, 3, poses.begin());
  std::copy_n(d->xmat + 9 * body, 9, poses.begin() + 3);
  std::copy_n(d->xpos + 3 * object_.body, 3, poses.begin() + 12);
  std::copy_n(d->xmat + 9 * object_.body, 9, poses.begin() + 15);
  if (pass.d == d && pass.poses == poses) return pass;  // this pass has asked about the pad before
  pass.d = d;
  pass.poses = poses;
  const Pose pad_pose = pose_of(d, body), obj = pose_of(d, object_.body);
  const ColumnPlacement place{obj.R.transpose() * pad_pose.R, obj.R.transpose() * (pad_pose.t - obj.t)};
  std::uint32_t touching = 0;
  std::array<double, kMaxColumns> depth_m{};
  int n = 0;
  for (int i = first; i < static_cast<int>(columns_.size()) && columns_[static_cast<std::size_t>(i)].pad == pad;
       ++i, ++n) {
    const auto k = static_cast<std::size_t>(n);
    pass.answer[k] = column_contact(columns_[static_cast<std::size_t>(i)], object_, place, pass.contact[k]);
    if (pass.answer[k] == ColumnAnswer::kContact) {
      touching |= 1u << n;
      depth_m[k] = pass.contact[k].depth_m;
    }
  }
  // A column MuJoCo's function answers (the object at a column's tip or edge) breaks the runs
  // of columns in touch: the line is reduced only where every column of it is known here.
  // Without line ends every column in touch goes to the solver, as it is.
  pass.returned =
      line_ends_ ? line_contact_columns(std::span(depth_m.data(), static_cast<std::size_t>(n)), touching) : touching;
  pass.dropped = touching & ~pass.returned;
  for (int k = 0; k < n; ++k) {
    double w = 1.0;
    for (int j = k - 1; j >= 0 && (pass.dropped >> j & 1u); --j) w += 0.5;
    for (int j = k + 1; j < n && (pass.dropped >> j & 1u); ++j) w += 0.5;
    pass.weight[static_cast<std::size_t>(k)] = w;
    pass.solver[static_cast<std::size_t>(k)] = pass.contact[static_cast<std::size_t>(k)];
  }
  // A run that kept only its two ends: its contacts move in to Gauss's points (line_load.hpp),
  // on the straight line between the two end columns' own contacts.
  for (int a = 0; a < n; ++a) {
    if (!(pass.returned >> a & 1u)) continue;
    int b = a + 1;
    while (b < n && (pass.dropped >> b & 1u)) ++b;
    if (b == a + 1 || b >= n || !(pass.returned >> b & 1u)) continue;
    const std::uint32_t in_touch = pass.returned | pass.dropped;
    const bool run_start = a == 0 || !(in_touch >> (a - 1) & 1u);
    const bool run_end = b == n - 1 || !(in_touch >> (b + 1) & 1u);
    if (!run_start || !run_end) continue;  // a bend on either side: the columns' own contacts
    const double t = line_end_fraction(b - a + 1);
    const ColumnContact& ca = pass.contact[static_cast<std::size_t>(a)];
    const ColumnContact& cb = pass.contact[static_cast<std::size_t>(b)];
    auto at = [&](double u) {
      ColumnContact c;
      c.depth_m = ca.depth_m + u * (cb.depth_m - ca.depth_m);
      c.pos = ca.pos + u * (cb.pos - ca.pos);
      c.normal = (ca.normal + u * (cb.normal - ca.normal)).normalized();
      return c;
    };
    pass.solver[static_cast<std::size_t>(a)] = at(t);
    pass.solver[static_cast<std::size_t>(b)] = at(1.0 - t);
    a = b - 1;
  }
  return pass;
}

void PadCollider::fill(mjContact* con, const ColumnContact& c, const Matrix3d& object_R, const Vector3d& object_t,
                       bool pad_first) {
  // MuJoCo's normal runs from geom1 to geom2.
  const Vector3d n = object_R * (pad_first ? c.normal : Vector3d(-c.normal));
  const Vector3d p = object_R * c.pos + object_t;
  con->dist = -c.depth_m;
  for (int k = 0; k < 3; ++k) {
    con->pos[k] = p[k];
    con->frame[k] = n[k];
    con->frame[3 + k] = 0.0;
    con->frame[6 + k] = 0.0;
  }
}

std::unique_ptr<PadCollider> make_pad_collider(const mjModel* m, const ObjectSpec& object, bool line_ends) {
  auto id_of = [&](mjtObj type, const std::string& name) {
    const int id = mj_name2id(m, type, name.c_str());
    if (id < 0) throw ConfigError("pad collider: the hand model has no " + name);
    return id;
  };
  const auto extents = pad_column_extents();
  std::vector<PadColumnSolid> columns;
  for (int f = 0; f < 2; ++f) {
    const std::string side = f == 0 ? "L" : "R";
    const int body = id_of(mjOBJ_BODY, side + "_dist");
    for (std::size_t c = 0; c < extents.size(); ++c) {
      PadColumnSolid col;
      col.geom = id_of(mjOBJ_GEOM, side + kPadGeomInfix + std::to_string(c));
      col.body = body;
      col.pad = f;
      col.column = static_cast<int>(c);
      col.mirror = f == 0 ? 1.0 : -1.0;
      col.w_lo_m = extents[c].w_lo_m;
      col.w_hi_m = extents[c].w_hi_m;
      col.s_end_m = extents[c].s_end_m;
      col.crown_m = kColumnCrown_m;
      const double phi_end = (col.s_end_m - kPadPlanarLength_m) / kPadRadius_m;
      col.cos_phi_end = std::cos(phi_end);
      col.sin_phi_end = std::sin(phi_end);
      col.b_end_m = kPadStartB_m + kPadPlanarLength_m + kPadRadius_m * col.sin_phi_end;
      columns.push_back(col);
    }
  }
  return std::make_unique<PadCollider>(
      m, std::move(columns), object_solid_of(object, id_of(mjOBJ_GEOM, "object"), id_of(mjOBJ_BODY, "object")),
      line_ends);
}

}  // namespace telemanip::sim
