// MJCF text of the simulated SDH2 pinch with one object, generated from the geometry constants
// so the simulation and the kinematics used by the Checker cannot drift apart.
#include "mujoco_model_xml.hpp"

#include <cmath>
#include <cstring>
#include <memory>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "telemanip/common/config_error.hpp"
#include "telemanip/remote/finger_kinematics.hpp"
#include "telemanip/remote/sdh2_geometry.hpp"

namespace telemanip::sim {

using namespace remote::sdh2;
using namespace remote;

namespace {

// One texel column of the pad: the pad profile in the distal (a, b) plane from row 1 to the
// column's last row, extruded over the column's width [w_lo, w_hi], with a shallow ridge
// (kColumnCrown_m) along the column's centre line. Convex by design.
// Why slices: MuJoCo 2.2.2 returns ONE contact point per geom pair, so a single pad geom
// pressed on a face that is straight along the rotation axis (a line contact across the
// pad) puts the whole force at an arbitrary point of that line, often off the sensing area.
// One piece per texel column yields one contact per column the line crosses, spread over
// the pad as the real pressure is. The slices share one profile, so the surface is
// seamless in the rolling direction (s).
// Why the ridge: against a face that is flat across the column, the collision test would
// still put the column's contact anywhere in its 3.4 mm width; the ridge (0.5 deg of slope)
// makes it the column's centre line, so a line contact is sampled at the texel centres.

std::string pad_column_vertices(double mirror, double w_lo, double w_hi, double s_end) {
  std::string v;
  auto add = [&](const Eigen::Vector2d& ab, double z) {
    v += fmt::format("{:.7f} {:.7f} {:.7f}  ", mirror * ab.x(), ab.y(), z);
  };
  // 12 chords on the R = 60 mm arc: 6 um from the true arc, far below a contact's
  // penetration; fewer vertices make each collision test cheaper (measured: 24 -> 12, -5 %).
  constexpr int kArcSamples = 12;
  const double arc_len = s_end - kPadPlanarLength_m;
  const double w_mid = 0.5 * (w_lo + w_hi);
  for (double z : {w_lo, w_mid, w_hi}) {
    const double crown = z == w_mid ? kColumnCrown_m : 0.0;
    auto surface = [&](double s_m) -> Eigen::Vector2d {
      return pad_point_in_distal(s_m) + crown * pad_normal_in_distal(s_m);
    };
    add(Eigen::Vector2d(0.0, kPadStartB_m), z);
    add(surface(0.0), z);
    for (int i = 0; i <= kArcSamples; ++i) add(surface(kPadPlanarLength_m + arc_len * i / kArcSamples), z);
    add(Eigen::Vector2d(0.0, pad_point_in_distal(s_end).y()), z);
  }
  return v;
}

}  // namespace

std::vector<PadColumnExtent> pad_column_extents() {
  std::vector<PadColumnExtent> cols;
  const double h = kTexelPitch_m;
  const double wide = kPadWideRows * h, all = kPadRows * h;
  for (int c = 0; c < kPadColumns; ++c) {
    const double w_lo = (c - 0.5 * kPadColumns) * h;
    const bool outer = c == 0 || c == kPadColumns - 1;  // rows 9-13 are only 4 texels wide
    cols.push_back({w_lo, w_lo + h, outer ? wide : all});
  }
  return cols;
}

namespace {

std::string object_geom(const ObjectSpec& o) {
  const auto& s = o.size_mm;
  const std::string common = fmt::format(
      R"(name="object" mass="{}" friction="{} 0.005 0.0001" condim="4" solref="0.005 1" rgba="0.85 0.6 0.3 1")",
      o.mass_kg, o.friction);
  if (o.shape == "box") {
    return fmt::format(R"(<geom type="box" size="{} {} {}" {}/>)", 0.5e-3 * s[0], 0.5e-3 * s[1], 0.5e-3 * s[2], common);
  }
  if (o.shape == "cylinder")
    return fmt::format(R"(<geom type="cylinder" size="{} {}" {}/>)", 1e-3 * s[0], 0.5e-3 * s[1], common);
  if (o.shape == "sphere") return fmt::format(R"(<geom type="sphere" size="{}" {}/>)", 1e-3 * s[0], common);
  if (o.shape == "ellipsoid") {
    return fmt::format(R"(<geom type="ellipsoid" size="{} {} {}" {}/>)", 1e-3 * s[0], 1e-3 * s[1], 1e-3 * s[2], common);
  }
  return fmt::format(R"(<geom type="mesh" mesh="object_mesh" {}/>)", common);
}

std::string object_mesh_asset(const ObjectSpec& o) {
  if (o.shape != "prism") return "";
  std::string v;
  for (double z : {-0.5e-3 * o.size_mm[0], 0.5e-3 * o.size_mm[0]}) {
    for (const auto& [x, y] : o.vertices_mm) v += fmt::format("{} {} {}  ", 1e-3 * x, 1e-3 * y, z);
  }
  return fmt::format(R"(<mesh name="object_mesh" vertex="{}"/>)", v);
}

std::string pad_mesh_assets() {
  std::string out;
  const auto cols = pad_column_extents();
  for (const auto& [prefix, mirror] : {std::pair{"L", 1.0}, std::pair{"R", -1.0}}) {
    for (std::size_t c = 0; c < cols.size(); ++c) {
      out += fmt::format(R"(    <mesh name="{}_pad{}_mesh" vertex="{}"/>
)",
                         prefix, c, pad_column_vertices(mirror, cols[c].w_lo_m, cols[c].w_hi_m, cols[c].s_end_m));
    }
  }
  return out;
}

std::string pad_geoms(const char* prefix) {
  std::string out;
  const auto n = pad_column_extents().size();
  for (std::size_t c = 0; c < n; ++c) {
    out += fmt::format(
        R"(<geom name="{0}{1}{2}" type="mesh" mesh="{0}_pad{2}_mesh" mass="{3}" friction="0.1 0.005 0.0001" condim="4" solref="0.005 1" rgba="0.2 0.2 0.2 1"/>
        )",
        prefix, kPadGeomInfix, c, 0.005 / static_cast<double>(n));
  }
  return out;
}

std::string finger(const char* prefix, double mirror, const MujocoHandParams& p) {
  // mirror = +1: left finger, flexion rotates about -z; -1: right finger, about +z.
  return fmt::format(R"(
    <body name="{0}_prox" pos="{1} {2} 0">
      <joint name="{0}_q1" type="hinge" axis="0 0 {3}" range="-90 90" armature="0.002" damping="0.02"/>
      <geom type="capsule" fromto="0 0 0 0 {4} 0" size="0.009" mass="0.15" contype="0" conaffinity="0" rgba="0.5 0.5 0.55 1"/>
      <body name="{0}_dist" pos="0 {4} 0">
        <joint name="{0}_q2" type="hinge" axis="0 0 {3}" range="-90 90" armature="0.002" damping="0.02"/>
        <geom type="capsule" fromto="0 0 0 0 {5} 0" size="0.008" mass="0.1" contype="0" conaffinity="0" rgba="0.5 0.5 0.55 1"/>
        {6}
      </body>
    </body>)",
                     prefix, -mirror * kBaseHalfSpacing_m, kBaseToProximalJoint_m, -mirror, kProximalLength_m,
                     kDistalLength_m, pad_geoms(prefix));
  (void)p;
}

std::string actuator(const char* joint, double kp, double kv) {
  return fmt::format(
      R"(<general joint="{0}" gainprm="{1}" biastype="affine" biasprm="0 {2} {3}" ctrllimited="true" ctrlrange="-1.5708 1.5708" forcelimited="true" forcerange="-2.5 2.5"/>)",
      joint, kp, -kp, -kv);
}

}  // namespace

std::string make_hand_xml(const ObjectSpec& o, const MujocoHandParams& p, double object_y_m) {
  return fmt::format(R"(<mujoco model="sdh2_tip_pinch">
  <compiler angle="degree" autolimits="true"/>
  <option timestep="0.001" cone="{cone}" iterations="{iterations}" tolerance="{tolerance}" noslip_iterations="{noslip}" noslip_tolerance="{noslip_tolerance}" impratio="{impratio}" gravity="0 0 0"/>
  <asset>
{pad_meshes}    {object_mesh}
  </asset>
  <worldbody>
    <light pos="0 0.1 0.5" dir="0 0 -1"/>
    <geom name="palm" type="box" pos="0 -0.01 0" size="0.05 0.01 0.03" contype="0" conaffinity="0" rgba="0.3 0.3 0.35 1"/>
    {left}
    {right}
    <body name="object" pos="0 {object_y} 0">
      <freejoint name="object_free"/>
      {object_geom}
    </body>
  </worldbody>
  <actuator>
    {a1}
    {a2}
    {a3}
    {a4}
  </actuator>
</mujoco>
)",
                     fmt::arg("noslip", p.noslip_iterations), fmt::arg("noslip_tolerance", p.noslip_tolerance),
                     fmt::arg("impratio", p.impratio), fmt::arg("cone", p.elliptic_cones ? "elliptic" : "pyramidal"),
                     fmt::arg("iterations", p.solver_iterations), fmt::arg("tolerance", p.solver_tolerance),
                     fmt::arg("pad_meshes", pad_mesh_assets()), fmt::arg("object_mesh", object_mesh_asset(o)),
                     fmt::arg("left", finger("L", 1.0, p)), fmt::arg("right", finger("R", -1.0, p)),
                     fmt::arg("object_y", object_y_m), fmt::arg("object_geom", object_geom(o)),
                     fmt::arg("a1", actuator("L_q1", p.servo_kp_nm_per_rad, p.servo_kv_nms_per_rad)),
                     fmt::arg("a2", actuator("L_q2", p.servo_kp_nm_per_rad, p.servo_kv_nms_per_rad)),
                     fmt::arg("a3", actuator("R_q1", p.servo_kp_nm_per_rad, p.servo_kv_nms_per_rad)),
                     fmt::arg("a4", actuator("R_q2", p.servo_kp_nm_per_rad, p.servo_kv_nms_per_rad)));
}

mjModel* load_hand_model(const std::string& xml) {
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* fname = "sdh2_pinch.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), fname, static_cast<int>(xml.size())) != 0) {
    throw ConfigError("MuJoCo VFS is full");
  }
  std::memcpy(vfs->filedata[vfs->nfile - 1], xml.data(), xml.size());
  char error[1000] = "";
  mjModel* m = mj_loadXML(fname, vfs.get(), error, sizeof error);
  mj_deleteVFS(vfs.get());
  if (!m) throw ConfigError(std::string("MuJoCo rejected the hand model: ") + error);
  return m;
}

}  // namespace telemanip::sim
