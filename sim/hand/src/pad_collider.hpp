#pragma once
// The narrow phase of a pad column against the object, computed from the shapes' own
// geometry instead of MuJoCo's generic MPR on the column's mesh.
//
// Why: MPR on the 12 column meshes was 47 % of a physics step on box40 and 56 % on
// cylinder_r20 (MuJoCo's timers, 2026-12-23). A column is a known solid: the pad profile
// (planar part, then an arc of R = 60 mm about a fixed axis) extruded over the column's width,
// with the 30 um ridge along its centre line (mujoco_model_xml.cpp says why the ridge).
// Against a convex object, the deepest penetration on the arc is R plus the ridge minus the
// distance from the arc's axis to the object, along the direction of the object's closest
// point; on the planar part it is the object's support point. Both are closed forms per shape
// (box, sphere, cylinder, ellipsoid, prism), so a contact costs a few closest-point queries.
//
// A line contact's ends only (line_load.hpp): the collider answers every column of a pad at
// once, the first time the collision pass asks about any of them, and gives the solver only
// the columns where the line's depth bends (two, for a face pressed flat across the pad). The
// others it reports apart, and remembers them as dropped: the hand gives the line's load back
// to them for the pressure image, and gives each end contact the constraint mass of the
// columns it stands for (solver_weight; MujocoHand applies it between mj_step1 and mj_step2),
// so that the pads press as deep as with a contact per column. Why: the constraint projection
// and the solver scale with the contact rows (12 condim-4 contacts are 48 rows): on box40,
// paper, MuJoCo's step went 23.4 -> 14.2 us (README 'Simulation speed').
//
// The collider answers only where its answer is exact: a contact on the arc or the planar
// part, the pad's axis outside the object, no margin. Anything else (the object touching the
// pad's tip, its start edge or its side, or a pose where the pads are pressed deep into the
// object) goes to MuJoCo's own function, and is counted. pad_collider_test compares both on
// random poses.
#include <mujoco/mujoco.h>

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "telemanip/sim/object_spec.hpp"

namespace telemanip::sim {

// One pad column's solid, in its distal body frame: a = mirror * x (inward), b = y (along
// the link), w = z.
struct PadColumnSolid {
  int geom = -1;
  int body = -1;
  int pad = 0;     // 0 left, 1 right
  int column = 0;  // across the pad, 0..kPadColumns-1
  double mirror = 1.0;
  double w_lo_m = 0.0, w_hi_m = 0.0;
  double s_end_m = 0.0;  // arc length where the column ends
  double crown_m = 0.0;  // ridge height along the column's centre line
  // The arc's end: its angle's cosine and sine, and where it ends along b [m] (from s_end_m,
  // kept here so the physics step needs no trigonometry).
  double cos_phi_end = 1.0, sin_phi_end = 0.0, b_end_m = 0.0;
};

// The object's solid in its body frame (the frame the shipped shapes are written in).
struct ObjectSolid {
  enum class Shape { kBox, kSphere, kCylinder, kEllipsoid, kPrism };
  Shape shape = Shape::kBox;
  int geom = -1;
  int body = -1;
  // box: half extents; sphere: radius; cylinder: radius, -, half length (z); ellipsoid:
  // semi-axes; prism: -, -, half length (z) [m]
  std::array<double, 3> half_m{0.0, 0.0, 0.0};
  std::vector<std::array<double, 2>> polygon_m;  // prism: convex, counter-clockwise, in x-y
  // Box and prism: each face's outward normal (unit) and the solid's extent along it [m]
  // (the axes two tests of the collider project on; none for the smooth solids).
  struct FaceAxis {
    Eigen::Vector3d normal;
    double lo_m, hi_m;
  };
  std::vector<FaceAxis> faces;
};

// One column's answer, in the object's frame (column_contact.hpp computes it).
struct ColumnContact {
  double depth_m = 0.0;
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();     // midway between the surfaces [m]
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // from the pad into the object
};

enum class ColumnAnswer : std::uint8_t {
  kContact,     // out is filled, depth > 0
  kApart,       // proven apart
  kNotAnswered  // a pose the closed forms do not cover: MuJoCo's own function decides
};

// Throws ConfigError for a shape the collider does not know.
ObjectSolid object_solid_of(const ObjectSpec& spec, int geom, int body);

struct PadColliderCounts {
  std::int64_t analytic = 0;  // contacts (or their absence) decided here
  std::int64_t fallback = 0;  // pairs handed to MuJoCo's own function
};

class PadCollider {
 public:
  // Registers for model m (it must outlive the collider) and installs the narrow-phase hook
  // for pad-column pairs in MuJoCo's table (once per process; other models, or a model whose
  // collider is not registered, keep MuJoCo's own functions).
  // line_ends: a line contact's ends only (above); false: a contact for every column in touch.
  PadCollider(const mjModel* m, std::vector<PadColumnSolid> columns, ObjectSolid object, bool line_ends);
  ~PadCollider();
  PadCollider(const PadCollider&) = delete;
  PadCollider& operator=(const PadCollider&) = delete;

  // The contact between geoms g1 and g2, MuJoCo's convention (normal from g1 to g2, dist < 0
  // when penetrating): 1 with con filled, 0 when apart, -1 when the pair is not a pad column
  // with the object or the pose is one the collider does not answer (MuJoCo's function must).
  int collide(const mjData* d, mjContact* con, int g1, int g2) const;
  const PadColliderCounts& counts() const { return counts_; }
  // The columns of pad (0 left, 1 right) pressed into the object in the last collision pass
  // that asked about the pad, whose contact was withheld from the solver (bit k: column k).
  std::uint32_t dropped_columns(int pad) const { return pass_[static_cast<std::size_t>(pad)].dropped; }
  // How many columns the solver contact on a column of pad stands for in the last pass: 1, plus
  // half the withheld columns on each side of it (a flat line across six columns: 3 at each end).
  double solver_weight(int pad, int column) const {
    return pass_[static_cast<std::size_t>(pad)].weight[static_cast<std::size_t>(column)];
  }

  // MuJoCo's own function for a pair of geom types (as it was before any hook).
  static mjfCollision mujoco_function(int type1, int type2);

 private:
  static constexpr int kMaxColumns = 8;
  // One pad's answers for the poses of one collision pass.
  struct PadPass {
    const mjData* d = nullptr;
    std::array<double, 24> poses{};  // the pad's and the object's xpos and xmat: the pass's key
    std::array<ColumnAnswer, kMaxColumns> answer{};
    std::array<ColumnContact, kMaxColumns> contact{};  // each column's own
    std::array<ColumnContact, kMaxColumns> solver{};   // what the solver is given for a returned column
    std::uint32_t returned = 0, dropped = 0;           // bit masks over the pad's columns
    std::array<double, kMaxColumns> weight{};          // solver_weight() of each returned column
  };

  int column_index(int geom) const;
  // MuJoCo's contact from a column's answer.
  static void fill(mjContact* con, const ColumnContact& c, const Eigen::Matrix3d& object_R,
                   const Eigen::Vector3d& object_t, bool pad_first);
  const PadPass& pass_of(const mjData* d, int pad) const;

  std::vector<PadColumnSolid> columns_;
  std::vector<int> column_of_geom_;  // geom id -> index in columns_, or -1
  ObjectSolid object_;
  std::vector<int> first_column_of_pad_;  // index in columns_ of each pad's column 0
  bool line_ends_ = true;
  mutable std::array<PadPass, 2> pass_{};
  int slot_ = -1;
  mutable PadColliderCounts counts_;  // one model is stepped by one thread
};

// The collider for a model made by make_hand_xml with this object (its pad geoms and bodies
// found by name). Throws ConfigError if the model lacks them.
std::unique_ptr<PadCollider> make_pad_collider(const mjModel* m, const ObjectSpec& object, bool line_ends);

}  // namespace telemanip::sim
