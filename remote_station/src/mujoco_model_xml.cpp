// MJCF text of the simulated SDH2 pinch with one object, generated from the geometry constants
// so the simulation and the kinematics used by the Checker cannot drift apart.
#include "mujoco_model_xml.hpp"

#include <cmath>

#include <fmt/format.h>

#include "telemanip/remote/finger_kinematics.hpp"
#include "telemanip/remote/sdh2_geometry.hpp"

namespace telemanip::remote {

using namespace sdh2;

namespace {

// Pad profile in the distal (a, b) plane, extruded over the pad width: convex by design.
std::string pad_mesh_vertices(double mirror) {
  std::string v;
  auto add = [&](double a, double b, double z) { v += fmt::format("{:.6f} {:.6f} {:.6f}  ", mirror * a, b, z); };
  constexpr int kArcSamples = 24;
  for (double z : {-kPadHalfWidth_m, kPadHalfWidth_m}) {
    add(0.0, kPadStartB_m, z);
    for (int i = 0; i <= kArcSamples; ++i) {
      const double s = kPadPlanarLength_m + (kPadLength_m - kPadPlanarLength_m) * i / kArcSamples;
      const auto p = pad_point_in_distal(i == 0 ? 0.0 : s);
      add(p.x(), p.y(), z);
      if (i == 0) {
        const auto q = pad_point_in_distal(kPadPlanarLength_m);
        add(q.x(), q.y(), z);
      }
    }
    add(0.0, pad_point_in_distal(kPadLength_m).y(), z);
  }
  return v;
}

std::string object_geom(const ObjectSpec& o) {
  const auto& s = o.size_mm;
  const std::string common = fmt::format(R"(name="object" mass="{}" friction="{} 0.005 0.0001" condim="4" solref="0.005 1" rgba="0.85 0.6 0.3 1")",
                                         o.mass_kg, o.friction);
  if (o.shape == "box") {
    return fmt::format(R"(<geom type="box" size="{} {} {}" {}/>)", 0.5e-3 * s[0], 0.5e-3 * s[1], 0.5e-3 * s[2], common);
  }
  if (o.shape == "cylinder") return fmt::format(R"(<geom type="cylinder" size="{} {}" {}/>)", 1e-3 * s[0], 0.5e-3 * s[1], common);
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

std::string finger(const char* prefix, double mirror, const MujocoHandParams& p) {
  // mirror = +1: left finger, flexion rotates about -z; -1: right finger, about +z.
  return fmt::format(R"(
    <body name="{0}_prox" pos="{1} {2} 0">
      <joint name="{0}_q1" type="hinge" axis="0 0 {3}" range="-90 90" armature="0.002" damping="0.02"/>
      <geom type="capsule" fromto="0 0 0 0 {4} 0" size="0.009" mass="0.15" contype="0" conaffinity="0" rgba="0.5 0.5 0.55 1"/>
      <body name="{0}_dist" pos="0 {4} 0">
        <joint name="{0}_q2" type="hinge" axis="0 0 {3}" range="-90 90" armature="0.002" damping="0.02"/>
        <geom type="capsule" fromto="0 0 0 0 {5} 0" size="0.008" mass="0.1" contype="0" conaffinity="0" rgba="0.5 0.5 0.55 1"/>
        <geom name="{0}_pad" type="mesh" mesh="{0}_pad_mesh" mass="0.005" friction="0.1 0.005 0.0001" condim="4" solref="0.005 1" rgba="0.2 0.2 0.2 1"/>
      </body>
    </body>)",
                     prefix, -mirror * kBaseHalfSpacing_m, kBaseToProximalJoint_m, -mirror, kProximalLength_m,
                     kDistalLength_m);
  (void)p;
}

std::string actuator(const char* joint, double kp, double kv) {
  return fmt::format(R"(<general joint="{0}" gainprm="{1}" biastype="affine" biasprm="0 {2} {3}" ctrllimited="true" ctrlrange="-1.5708 1.5708" forcelimited="true" forcerange="-2.5 2.5"/>)",
                     joint, kp, -kp, -kv);
}

}  // namespace

std::string make_hand_xml(const ObjectSpec& o, const MujocoHandParams& p, double object_y_m) {
  return fmt::format(R"(<mujoco model="sdh2_tip_pinch">
  <compiler angle="degree" autolimits="true"/>
  <option timestep="0.001" cone="elliptic" noslip_iterations="{noslip}" gravity="0 0 0"/>
  <asset>
    <mesh name="L_pad_mesh" vertex="{left_pad}"/>
    <mesh name="R_pad_mesh" vertex="{right_pad}"/>
    {object_mesh}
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
                     fmt::arg("noslip", p.noslip_iterations), fmt::arg("left_pad", pad_mesh_vertices(1.0)),
                     fmt::arg("right_pad", pad_mesh_vertices(-1.0)), fmt::arg("object_mesh", object_mesh_asset(o)),
                     fmt::arg("left", finger("L", 1.0, p)), fmt::arg("right", finger("R", -1.0, p)),
                     fmt::arg("object_y", object_y_m), fmt::arg("object_geom", object_geom(o)),
                     fmt::arg("a1", actuator("L_q1", p.servo_kp_nm_per_rad, p.servo_kv_nms_per_rad)),
                     fmt::arg("a2", actuator("L_q2", p.servo_kp_nm_per_rad, p.servo_kv_nms_per_rad)),
                     fmt::arg("a3", actuator("R_q1", p.servo_kp_nm_per_rad, p.servo_kv_nms_per_rad)),
                     fmt::arg("a4", actuator("R_q2", p.servo_kp_nm_per_rad, p.servo_kv_nms_per_rad)));
}

}  // namespace telemanip::remote
