#include "telemanip/sim/mujoco_hand.hpp"
#include "telemanip/common/units.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <vector>

#include <fmt/format.h>

#include "line_load.hpp"
#include "mujoco_model_xml.hpp"
#include "pad_collider.hpp"
#include "telemanip/common/clock.hpp"
#include "telemanip/common/config_error.hpp"
#include "telemanip/remote/sdh2_geometry.hpp"

namespace telemanip::sim {

using namespace remote::sdh2;
using namespace remote;  // the hand's kinematics and types

namespace {
constexpr int kMaxPadContacts = 32;  // per pad and step: 6 pieces, one contact each for convex pairs
}

struct MujocoHand::Impl {
  MujocoHandParams params;
  mjModel* m = nullptr;
  mjData* d = nullptr;
  int joint_qpos[2][2] = {{0, 0}, {0, 0}};
  std::vector<std::int8_t> geom_pad;             // geom id -> pad (0 left, 1 right) or -1
  std::vector<std::int8_t> geom_column;          // geom id -> column across its pad, or -1
  std::array<double, kPadColumns> column_w_m{};  // each column's centre line across the pad [m]
  int dist_body[2] = {-1, -1};
  int object_body = -1;
  int object_geom = -1;
  int object_qpos = 0;
  HandJoints target{};
  double ctrl[2][2] = {{0, 0}, {0, 0}};
  bool active = false;
  bool diverged = false;  // the last step left a non-finite state
  bool fixture_released = false;
  double dt_s = 0.001;
  TactileSynthesizer synth[2];
  TactileFrame frame[2];
  std::int64_t next_frame_ns = 0;
  std::array<PadContact, kMaxPadContacts> contacts[2];  // the pressure image's: lines spread over their columns
  int ncontacts[2] = {0, 0};
  std::array<PadContact, kMaxPadContacts> solver_contacts[2];
  std::array<std::int8_t, kMaxPadContacts> solver_columns[2];
  int nsolver[2] = {0, 0};
  std::array<PadTruth, 2> truth_at_frame{};
  double ref_yaw = 0.0;
  double start_pos[3] = {0, 0, 0};
  SlipTruthMonitor slip;
  std::unique_ptr<PadCollider> pad_collider;  // null: MuJoCo's own narrow phase for the pads

  Impl(const MujocoHandParams& p)
      : params(p), synth{TactileSynthesizer(p.patch, p.seed), TactileSynthesizer(p.patch, p.seed + 1)} {}
  ~Impl() {
    pad_collider.reset();  // unregisters the model before it is freed
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }
  // The contacts on each pad, in pad coordinates with their normal forces. kMaxPadContacts is
  // far above what occurs (6 pieces per pad, one contact each for convex pairs).
  // columns (may be null): each contact's column across its pad, or -1.
  void collect_pad_contacts(std::array<PadContact, kMaxPadContacts>* out, int* n,
                            std::array<std::int8_t, kMaxPadContacts>* columns = nullptr) const;
  // The pressure image's contacts of one pad from the solver's: each line whose middle columns
  // the collider withheld, spread back over them (line_load.hpp); other contacts as they are.
  void spread_lines(int pad, std::span<const PadContact> solver, std::span<const std::int8_t> columns,
                    std::array<PadContact, kMaxPadContacts>& out, int& n) const;
  // The pad (0 left, 1 right) a contact touches, or -1 for a contact of no pad.
  int pad_of(const mjContact& c) const {
    const int pad = geom_pad[static_cast<std::size_t>(c.geom1)];
    return pad >= 0 ? pad : geom_pad[static_cast<std::size_t>(c.geom2)];
  }
  // The column across its pad a contact touches, or -1 for a contact of no pad.
  int column_of(const mjContact& c) const {
    return std::max(geom_column[static_cast<std::size_t>(c.geom1)], geom_column[static_cast<std::size_t>(c.geom2)]);
  }
  // Gives each solver contact standing for w pad columns the constraint mass of w contacts:
  // efc_R / w (and efc_D = 1 / R, and the diagonal of efc_AR that noslip reads). Why: a soft
  // contact's force for a given penetration and approach speed is proportional to 1 / R, so
  // two contacts at a line's ends then press as the six along it did (the same penetration,
  // stiffness and damping ratio). Measured on box40: 65 um mean depth either way; without the
  // weights one line over four columns sat 161 um deep, and the slip grid's 44 mm boxes lost
  // more angle unseen.
  void weigh_line_ends();
  // Each pad's tangential slip speed now [mm/s]: the object's velocity relative to the pad at
  // the pad's contact points, in each contact's tangent plane, weighted by normal force (0 where
  // the pad touches nothing).
  std::array<double, 2> pad_slip_speeds_mm_s() const;
  double yaw() const {
    const mjtNum* q = d->xquat + 4 * object_body;  // w x y z
    // Rotation about z of the object's x axis, projected on the pinch plane.
    const double r00 = 1 - 2 * (q[2] * q[2] + q[3] * q[3]);
    const double r10 = 2 * (q[1] * q[2] + q[0] * q[3]);
    return std::atan2(r10, r00);
  }
};

namespace {
// Height of the contact point for a pure distal tilt, where the simulator places the object
// so that both pads meet it on the curved section.
double contact_height_for(const ObjectSpec& o, const MujocoHandParams& p) {
  // Find q1 with the tilted pad's contact at x = -half_width (bisection on the left finger).
  const double half = o.half_width_x_m();
  const double s_contact = kPadPlanarLength_m + kPadRadius_m * p.pregrasp_tilt_rad;
  const auto ab = pad_point_in_distal(s_contact);
  double lo = -60 * kDegToRad, hi = 60 * kDegToRad;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    const JointPair q{mid, p.pregrasp_tilt_rad - mid};
    if (distal_to_world(FingerSide::kLeft, q, ab).x() < -half)
      lo = mid;
    else
      hi = mid;
  }
  const JointPair q{lo, p.pregrasp_tilt_rad - lo};
  return distal_to_world(FingerSide::kLeft, q, ab).y();
}
}  // namespace

MujocoHand::MujocoHand(const ObjectSpec& object, const MujocoHandParams& params)
    : impl_(std::make_unique<Impl>(params)) {
  xml_ = make_hand_xml(object, params, contact_height_for(object, params));
  impl_->m = load_hand_model(xml_);
  impl_->d = mj_makeData(impl_->m);
  if (params.analytic_pad_contacts) impl_->pad_collider = make_pad_collider(impl_->m, object, params.pad_line_ends);
  const char* joints[2][2] = {{"L_q1", "L_q2"}, {"R_q1", "R_q2"}};
  for (int f = 0; f < 2; ++f) {
    for (int j = 0; j < 2; ++j) {
      const int id = mj_name2id(impl_->m, mjOBJ_JOINT, joints[f][j]);
      impl_->joint_qpos[f][j] = impl_->m->jnt_qposadr[id];
    }
  }
  impl_->geom_pad.assign(static_cast<std::size_t>(impl_->m->ngeom), -1);
  impl_->geom_column.assign(static_cast<std::size_t>(impl_->m->ngeom), -1);
  for (int f = 0; f < 2; ++f) {
    for (int c = 0; c < kPadColumns; ++c) {
      const std::string name = fmt::format("{}{}{}", f == 0 ? "L" : "R", kPadGeomInfix, c);
      const int id = mj_name2id(impl_->m, mjOBJ_GEOM, name.c_str());
      if (id < 0) throw ConfigError("hand model has no pad geom " + name);
      impl_->geom_pad[static_cast<std::size_t>(id)] = static_cast<std::int8_t>(f);
      impl_->geom_column[static_cast<std::size_t>(id)] = static_cast<std::int8_t>(c);
    }
  }
  const auto extents = pad_column_extents();
  for (std::size_t c = 0; c < extents.size() && c < impl_->column_w_m.size(); ++c)
    impl_->column_w_m[c] = 0.5 * (extents[c].w_lo_m + extents[c].w_hi_m);
  impl_->dist_body[0] = mj_name2id(impl_->m, mjOBJ_BODY, "L_dist");
  impl_->dist_body[1] = mj_name2id(impl_->m, mjOBJ_BODY, "R_dist");
  impl_->object_body = mj_name2id(impl_->m, mjOBJ_BODY, "object");
  impl_->object_geom = mj_name2id(impl_->m, mjOBJ_GEOM, "object");
  impl_->object_qpos = impl_->m->jnt_qposadr[mj_name2id(impl_->m, mjOBJ_JOINT, "object_free")];
}

MujocoHand::~MujocoHand() = default;

std::string MujocoHand::name() const {
  return "MuJoCo " + std::string(mj_versionString()) + " SDH2 tip pinch";
}

HandJoints MujocoHand::pregrasp_pose() const {
  const auto& p = impl_->params;
  const JointPair q{p.pregrasp_proximal_rad, p.pregrasp_tilt_rad - p.pregrasp_proximal_rad};
  return {q, q};
}

HandStatus MujocoHand::configure(double servo_dt_s) {
  if (std::abs(servo_dt_s - impl_->m->opt.timestep) > 1e-9) return HandStatus::kFault;
  impl_->dt_s = servo_dt_s;
  mj_resetData(impl_->m, impl_->d);
  const auto q0 = pregrasp_pose();
  for (int f = 0; f < 2; ++f) {
    const double v[2] = {q0[f].proximal_rad, q0[f].distal_rad};
    for (int j = 0; j < 2; ++j) {
      impl_->d->qpos[impl_->joint_qpos[f][j]] = v[j];
      impl_->ctrl[f][j] = v[j];
    }
    impl_->target[f] = q0[f];
  }
  mj_forward(impl_->m, impl_->d);
  std::memcpy(impl_->start_pos, impl_->d->xpos + 3 * impl_->object_body, sizeof impl_->start_pos);
  impl_->ref_yaw = impl_->yaw();
  return HandStatus::kOk;
}

HandStatus MujocoHand::activate() {
  impl_->active = true;
  return HandStatus::kOk;
}

HandStatus MujocoHand::deactivate() {
  impl_->active = false;
  return HandStatus::kOk;
}

HandStatus MujocoHand::set_joint_targets(const HandJoints& q_d) {
  if (!impl_->active) return HandStatus::kNotActive;
  for (const auto& f : q_d) {
    if (!std::isfinite(f.proximal_rad) || !std::isfinite(f.distal_rad)) return HandStatus::kFault;
  }
  impl_->target = q_d;
  return HandStatus::kOk;
}

HandStatus MujocoHand::read_joints(HandJoints& q) {
  for (int f = 0; f < 2; ++f) {
    q[f].proximal_rad = impl_->d->qpos[impl_->joint_qpos[f][0]];
    q[f].distal_rad = impl_->d->qpos[impl_->joint_qpos[f][1]];
  }
  return HandStatus::kOk;
}

HandStatus MujocoHand::read_tactile(TactileFrame& left, TactileFrame& right) {
  left = impl_->frame[0];
  right = impl_->frame[1];
  return HandStatus::kOk;
}

namespace {
// Sums the truth of one pad from its contacts.
std::array<PadTruth, 2> truth_of(const std::array<PadContact, kMaxPadContacts>* contacts, const int* n) {
  std::array<PadTruth, 2> t{};
  for (int pad = 0; pad < 2; ++pad) {
    double s_acc = 0.0, w_acc = 0.0;
    for (int i = 0; i < n[pad]; ++i) {
      const auto& c = contacts[pad][static_cast<std::size_t>(i)];
      t[pad].normal_force_n += c.normal_force_n;
      s_acc += c.normal_force_n * c.at.s_m;
      w_acc += c.normal_force_n * c.at.w_m;
    }
    t[pad].contacts = n[pad];
    if (t[pad].normal_force_n > 0.0) {
      t[pad].centre_of_pressure = {s_acc / t[pad].normal_force_n, w_acc / t[pad].normal_force_n};
    }
  }
  return t;
}
}  // namespace

void MujocoHand::Impl::collect_pad_contacts(std::array<PadContact, kMaxPadContacts>* out, int* n,
                                            std::array<std::int8_t, kMaxPadContacts>* columns) const {
  n[0] = n[1] = 0;
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    const int pad = pad_of(c);
    if (pad < 0 || n[pad] >= kMaxPadContacts) continue;
    if (columns) columns[pad][static_cast<std::size_t>(n[pad])] = static_cast<std::int8_t>(column_of(c));
    mjtNum force[6];
    mj_contactForce(m, d, i, force);
    // Contact position in the distal body frame: a inward (mirrored for the right finger).
    const mjtNum* xp = d->xpos + 3 * dist_body[pad];
    const mjtNum* xm = d->xmat + 9 * dist_body[pad];
    const double r[3] = {c.pos[0] - xp[0], c.pos[1] - xp[1], c.pos[2] - xp[2]};
    double local[3];
    for (int k = 0; k < 3; ++k) local[k] = xm[k] * r[0] + xm[3 + k] * r[1] + xm[6 + k] * r[2];
    const double a = pad == 0 ? local[0] : -local[0];
    PadContact& pc = out[pad][static_cast<std::size_t>(n[pad]++)];
    pc.at.s_m = pad_arc_length_of(Eigen::Vector2d(a, local[1]));
    pc.at.w_m = local[2];
    pc.normal_force_n = std::abs(force[0]);
  }
}

void MujocoHand::Impl::weigh_line_ends() {
  const bool elliptic = m->opt.cone == mjCONE_ELLIPTIC;
  const bool sparse = mj_isSparse(m);
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    const int pad = pad_of(c);
    if (pad < 0 || c.efc_address < 0) continue;
    const double w = pad_collider->solver_weight(pad, column_of(c));
    if (w == 1.0) continue;
    const int rows = c.dim == 1 ? 1 : elliptic ? c.dim : 2 * (c.dim - 1);
    for (int r = c.efc_address; r < c.efc_address + rows; ++r) {
      const mjtNum old_r = d->efc_R[r];
      d->efc_R[r] = old_r / w;
      d->efc_D[r] = 1.0 / d->efc_R[r];
      if (sparse) {
        for (int k = d->efc_AR_rowadr[r]; k < d->efc_AR_rowadr[r] + d->efc_AR_rownnz[r]; ++k) {
          if (d->efc_AR_colind[k] == r) d->efc_AR[k] += d->efc_R[r] - old_r;
        }
      } else {
        d->efc_AR[static_cast<std::size_t>(r) * static_cast<std::size_t>(d->nefc) + static_cast<std::size_t>(r)] +=
            d->efc_R[r] - old_r;
      }
    }
  }
}

namespace {
// Velocity of the material point p of a body [m/s] from its spatial velocity (rot; lin at xpos).
void point_velocity(const mjtNum* vel6, const mjtNum* body_pos, const mjtNum* p, double* v) {
  const double r[3] = {p[0] - body_pos[0], p[1] - body_pos[1], p[2] - body_pos[2]};
  v[0] = vel6[3] + vel6[1] * r[2] - vel6[2] * r[1];
  v[1] = vel6[4] + vel6[2] * r[0] - vel6[0] * r[2];
  v[2] = vel6[5] + vel6[0] * r[1] - vel6[1] * r[0];
}
}  // namespace

std::array<double, 2> MujocoHand::Impl::pad_slip_speeds_mm_s() const {
  mjtNum object_vel[6], pad_vel[2][6];
  mj_objectVelocity(m, d, mjOBJ_BODY, object_body, object_vel, 0);
  for (int pad = 0; pad < 2; ++pad) mj_objectVelocity(m, d, mjOBJ_BODY, dist_body[pad], pad_vel[pad], 0);
  double sum_v[2][3] = {{0, 0, 0}, {0, 0, 0}}, sum_f[2] = {0, 0};
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    const int pad = pad_of(c);
    if (pad < 0) continue;
    mjtNum force[6];
    mj_contactForce(m, d, i, force);
    const double f = std::abs(force[0]);
    if (!(f > 0.0)) continue;
    double vo[3], vp[3];
    point_velocity(object_vel, d->xpos + 3 * object_body, c.pos, vo);
    point_velocity(pad_vel[pad], d->xpos + 3 * dist_body[pad], c.pos, vp);
    double rel[3] = {vo[0] - vp[0], vo[1] - vp[1], vo[2] - vp[2]};
    const mjtNum* n = c.frame;  // the contact normal
    const double along = rel[0] * n[0] + rel[1] * n[1] + rel[2] * n[2];
    for (int k = 0; k < 3; ++k) sum_v[pad][k] += f * (rel[k] - along * n[k]);
    sum_f[pad] += f;
  }
  std::array<double, 2> speed{0.0, 0.0};
  for (int pad = 0; pad < 2; ++pad) {
    if (sum_f[pad] > 0.0) {
      speed[static_cast<std::size_t>(pad)] =
          1e3 *
          std::sqrt(sum_v[pad][0] * sum_v[pad][0] + sum_v[pad][1] * sum_v[pad][1] + sum_v[pad][2] * sum_v[pad][2]) /
          sum_f[pad];
    }
  }
  return speed;
}

void MujocoHand::Impl::spread_lines(int pad, std::span<const PadContact> solver, std::span<const std::int8_t> columns,
                                    std::array<PadContact, kMaxPadContacts>& out, int& n) const {
  constexpr int kNone = -1, kSeveral = -2;
  std::array<int, kPadColumns> at_column;  // the solver contact on each column
  at_column.fill(kNone);
  for (std::size_t i = 0; i < solver.size(); ++i) {
    const int c = columns[i];
    if (c < 0) continue;
    auto& slot = at_column[static_cast<std::size_t>(c)];
    slot = slot == kNone ? static_cast<int>(i) : kSeveral;
  }
  const std::uint32_t dropped = pad_collider ? pad_collider->dropped_columns(pad) : 0u;
  // Segments: two columns with one solver contact each and only withheld columns between.
  std::array<int, kMaxPadContacts> segments_of{};  // per solver contact: the segments it ends
  std::array<std::array<int, 2>, kPadColumns> segment{};
  int nseg = 0;
  for (int a = 0; a < kPadColumns; ++a) {
    if (at_column[static_cast<std::size_t>(a)] < 0) continue;
    int b = a + 1;
    while (b < kPadColumns && (dropped >> b & 1u) && at_column[static_cast<std::size_t>(b)] == kNone) ++b;
    if (b == a + 1 || b >= kPadColumns || at_column[static_cast<std::size_t>(b)] < 0) continue;
    segment[static_cast<std::size_t>(nseg++)] = {a, b};
    ++segments_of[static_cast<std::size_t>(at_column[static_cast<std::size_t>(a)])];
    ++segments_of[static_cast<std::size_t>(at_column[static_cast<std::size_t>(b)])];
  }
  n = 0;
  for (std::size_t i = 0; i < solver.size(); ++i) {
    if (segments_of[i] == 0 && n < kMaxPadContacts) out[static_cast<std::size_t>(n++)] = solver[i];
  }
  for (int g = 0; g < nseg; ++g) {
    const auto [a, b] = segment[static_cast<std::size_t>(g)];
    const PadContact& ca = solver[static_cast<std::size_t>(at_column[static_cast<std::size_t>(a)])];
    const PadContact& cb = solver[static_cast<std::size_t>(at_column[static_cast<std::size_t>(b)])];
    // A contact between two segments shares its force between them equally.
    const double fa = ca.normal_force_n / segments_of[static_cast<std::size_t>(at_column[static_cast<std::size_t>(a)])];
    const double fb = cb.normal_force_n / segments_of[static_cast<std::size_t>(at_column[static_cast<std::size_t>(b)])];
    // Where the two contacts sit between the end columns' centre lines (0 and 1; a line that
    // kept only its ends has them at Gauss's points, line_load.hpp), and the same load as two
    // forces at the end columns (the same total and centre).
    const double wa = column_w_m[static_cast<std::size_t>(a)], wb = column_w_m[static_cast<std::size_t>(b)];
    double ta = (ca.at.w_m - wa) / (wb - wa), tb = (cb.at.w_m - wa) / (wb - wa);
    if (!(std::abs(tb - ta) > 1e-6)) ta = 0.0, tb = 1.0;
    const double total = std::max(0.0, fa) + std::max(0.0, fb);
    const double centre =
        total > 0.0 ? std::clamp((std::max(0.0, fa) * ta + std::max(0.0, fb) * tb) / total, 0.0, 1.0) : 0.5;
    std::array<double, kPadColumns> share{};
    const auto len = static_cast<std::size_t>(b - a + 1);
    spread_segment_load(total * (1.0 - centre), total * centre, std::span(share.data(), len));
    for (std::size_t k = 0; k < len && n < kMaxPadContacts; ++k) {
      // Column k's point on the straight line through the two contacts.
      const double u = (static_cast<double>(k) / static_cast<double>(len - 1) - ta) / (tb - ta);
      PadContact& pc = out[static_cast<std::size_t>(n++)];
      pc.at.s_m = ca.at.s_m + u * (cb.at.s_m - ca.at.s_m);
      pc.at.w_m = ca.at.w_m + u * (cb.at.w_m - ca.at.w_m);
      pc.normal_force_n = share[k];
    }
  }
}

void MujocoHand::gather_contacts() {
  auto& I = *impl_;
  I.collect_pad_contacts(I.solver_contacts, I.nsolver, I.solver_columns);
  I.truth_at_frame = truth_of(I.solver_contacts, I.nsolver);
  for (int pad = 0; pad < 2; ++pad) {
    const auto n = static_cast<std::size_t>(I.nsolver[pad]);
    I.spread_lines(pad, std::span(I.solver_contacts[pad].data(), n), std::span(I.solver_columns[pad].data(), n),
                   I.contacts[pad], I.ncontacts[pad]);
  }
}

std::array<PadTruth, 2> MujocoHand::pads_now() const {
  std::array<PadContact, kMaxPadContacts> contacts[2];
  int n[2];
  impl_->collect_pad_contacts(contacts, n);
  return truth_of(contacts, n);
}

std::array<PadTruth, 2> MujocoHand::pads_at_last_frame() const {
  return impl_->truth_at_frame;
}

HandStatus MujocoHand::cycle(std::int64_t /*now_ns*/) {
  if (!impl_->active) return HandStatus::kNotActive;
  return impl_->diverged ? HandStatus::kFault : HandStatus::kOk;
}

void MujocoHand::step(std::int64_t now_ns) {
  auto& I = *impl_;
  if (!I.active) return;
  // The hand's servo: targets approach the commanded ones at the SDH2 joint velocity limits.
  const double vmax[2] = {I.params.proximal_max_velocity_rad_s, I.params.distal_max_velocity_rad_s};
  for (int f = 0; f < 2; ++f) {
    const double tgt[2] = {I.target[f].proximal_rad, I.target[f].distal_rad};
    for (int j = 0; j < 2; ++j) {
      const double step = vmax[j] * I.dt_s;
      I.ctrl[f][j] += std::clamp(tgt[j] - I.ctrl[f][j], -step, step);
      I.d->ctrl[2 * f + j] = I.ctrl[f][j];
    }
  }
  if (I.pad_collider && I.params.pad_line_ends) {
    // A line's end contacts stand for the columns withheld between them (pad_collider.hpp):
    // each gets their share of the constraint's stiffness before the solver runs.
    mj_step1(I.m, I.d);
    I.weigh_line_ends();
    mj_step2(I.m, I.d);
  } else {
    mj_step(I.m, I.d);
  }
  I.diverged = false;
  for (int k = 0; k < I.m->nq; ++k) {
    if (!std::isfinite(I.d->qpos[k])) I.diverged = true;
  }
  if (I.diverged) return;
  I.slip.step(now_ns, I.dt_s, I.pad_slip_speeds_mm_s(), object_angle_rad());
  if (now_ns >= I.next_frame_ns) {
    I.next_frame_ns = now_ns + static_cast<std::int64_t>(1e9 / I.params.tactile_rate_hz);
    gather_contacts();
    for (int pad = 0; pad < 2; ++pad) {
      I.synth[pad].synthesize(
          std::span<const PadContact>(I.contacts[pad].data(), static_cast<std::size_t>(I.ncontacts[pad])),
          I.frame[pad]);
      I.frame[pad].stamp_ns = now_ns;
      ++I.frame[pad].sequence;
    }
  }
}

void MujocoHand::grasp_state_changed(protocol::GraspState from, protocol::GraspState to) {
  if (from != protocol::GraspState::kRaisingForce || to != protocol::GraspState::kHolding) return;
  mark_reference_orientation();
  release_fixture();
}

double MujocoHand::object_angle_rad() const {
  return std::remainder(impl_->yaw() - impl_->ref_yaw, 2.0 * kPi);
}

bool MujocoHand::object_dropped() const {
  const mjtNum* p = impl_->d->xpos + 3 * impl_->object_body;
  const double dx = p[0] - impl_->start_pos[0], dy = p[1] - impl_->start_pos[1], dz = p[2] - impl_->start_pos[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz) > 0.025;
}

void MujocoHand::release_fixture() {
  impl_->m->opt.gravity[2] = -9.81;
  impl_->fixture_released = true;
}

bool MujocoHand::fixture_released() const {
  return impl_->fixture_released;
}

void MujocoHand::mark_reference_orientation() {
  impl_->ref_yaw = impl_->yaw();
}

const SlipTruthMonitor& MujocoHand::slip() const {
  return impl_->slip;
}

PadPairCounts MujocoHand::pad_pair_counts() const {
  if (!impl_->pad_collider) return {};
  const auto& c = impl_->pad_collider->counts();
  return {c.analytic, c.fallback};
}

namespace {
mjtNum steady_clock_ns() {
  return static_cast<mjtNum>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
          .count());
}
}  // namespace

void MujocoHand::enable_stage_timers() {
  mjcb_time = steady_clock_ns;
}

MujocoHand::StageSeconds MujocoHand::stage_seconds() const {
  const mjTimerStat* t = impl_->d->timer;
  auto s = [&](int i) { return 1e-9 * t[i].duration; };
  StageSeconds out;
  out.step = s(mjTIMER_STEP);
  out.collision = s(mjTIMER_POS_COLLISION);
  out.make_constraint = s(mjTIMER_POS_MAKE);
  out.project_constraint = s(mjTIMER_POS_PROJECT);
  out.solver = s(mjTIMER_CONSTRAINT);
  out.kinematics = s(mjTIMER_POS_KINEMATICS) + s(mjTIMER_POS_INERTIA);
  out.velocity = s(mjTIMER_VELOCITY);
  return out;
}

double MujocoHand::sim_time_s() const {
  return impl_->d->time;
}

}  // namespace telemanip::sim
