#pragma once
// The simulated hand: a MuJoCo 2.2.2 simulation of the SDH2 tip pinch. It is the station's
// HandDriver (targets in, joints and tactile frames out, like the real hand) and a passive
// HandSimulation: its physics advances only in step(), which the program that owns it calls
// once per servo period; the driver calls never move the world.
//
// Orientation: the palm is vertical and the pinch plane horizontal, so gravity acts along
// -z, the rotation axis: the object's weight is carried by friction at the pads and never
// turns the object. Each finger has two hinge joints driven by the hand's position servo
// (MuJoCo general actuator, kp/kv, target rate-limited to the SDH2 joint velocities); each
// distal link carries one smooth convex pad mesh (planar part + R = 60 mm curved part) that
// is the only finger geometry in contact. Contact settings from PAPER-NOTES: elliptic cones,
// condim 4, solref 0.005 1, noslip iterations, 1 ms step. The pads' friction is set low so
// that MuJoCo's max-combination yields the object's own mu.
#include <cstdint>
#include <memory>
#include <string>

#include "telemanip/common/units.hpp"
#include "telemanip/remote/hand_driver.hpp"
#include "telemanip/remote/hand_simulation.hpp"
#include "telemanip/remote/sdh2_geometry.hpp"
#include "telemanip/sim/object_spec.hpp"
#include "telemanip/sim/tactile_synthesizer.hpp"

namespace telemanip::sim {

namespace sdh2 = remote::sdh2;
using remote::HandJoints;
using remote::HandStatus;
using remote::PadTruth;
using remote::SlipTruthMonitor;
using remote::TactileFrame;

struct MujocoHandParams {
  double servo_kp_nm_per_rad = 20.0;
  double servo_kv_nms_per_rad = 0.4;
  double proximal_max_velocity_rad_s = sdh2::kProximalMaxVelocity_rad_s;
  double distal_max_velocity_rad_s = sdh2::kDistalMaxVelocity_rad_s;
  double tactile_rate_hz = 30.0;                       // SDH2 DSA controller: at most 30 frames/s
  double pregrasp_tilt_rad = sdh2::kPregraspTilt_rad;  // distal inward tilt (q1 + q2)
  double pregrasp_proximal_rad = sdh2::kPregraspProximal_rad;
  int noslip_iterations = 8;
  double noslip_tolerance = 1e-6;  // MuJoCo's default
  // MuJoCo's main solver (Newton): its iteration cap and tolerance, and the friction cone
  // (elliptic or pyramidal). README 'Simulation speed' measures each against the truth.
  int solver_iterations = 100;
  double solver_tolerance = 1e-8;
  bool elliptic_cones = true;
  // The ratio of the friction rows' impedance to the normal's (MuJoCo's impratio): above 1 the
  // main solver itself keeps a contact inside its cone from creeping, the alternative to noslip
  // that PAPER-NOTES names (100). README 'Simulation speed' measures it.
  double impratio = 1.0;
  // Pad-column contacts from the shapes' closed forms (pad_collider.hpp) instead of MuJoCo's
  // MPR on the column meshes; false only to compare the two.
  bool analytic_pad_contacts = true;
  // With the analytic collider: the solver gets a line contact's ends only, and the pressure
  // image the line's load spread back over its columns (pad_collider.hpp, line_load.hpp);
  // false: one solver contact per column in touch, as before.
  bool pad_line_ends = true;
  // Texel noise 4 raw (1 mN, 0.1 % of full scale) by default: the SDH's own contact threshold
  // of 10 raw sits at 2.5 standard deviations, where the DSA firmware is set to reject its
  // noise floor; a noise-free pad is an idealisation no real sensor gives (--tactile-noise 0).
  PatchModel patch{.radius_at_5n_m = 0.0035, .noise_raw = 4.0};
  std::uint64_t seed = 1;
};

// Pad-column pairs the narrow phase was asked about: decided by the analytic collider, or
// handed to MuJoCo's own MPR (poses it does not answer exactly; pad_collider.hpp).
struct PadPairCounts {
  std::int64_t analytic = 0;
  std::int64_t mujoco = 0;
};

class MujocoHand final : public remote::HandDriver, public remote::HandSimulation {
 public:
  // Builds the model; throws ConfigError if MuJoCo rejects it.
  MujocoHand(const ObjectSpec& object, const MujocoHandParams& params = {});
  ~MujocoHand() override;

  HandStatus configure(double servo_dt_s) override;
  HandStatus activate() override;
  HandStatus deactivate() override;
  HandStatus set_joint_targets(const HandJoints& q_d) override;
  HandStatus read_joints(HandJoints& q) override;
  HandStatus read_tactile(TactileFrame& left, TactileFrame& right) override;
  // The driver's per-tick call: no physics here (step() does it); kFault once the
  // simulation has diverged (a non-finite state), kNotActive when not active.
  HandStatus cycle(std::int64_t now_ns) override;
  std::string name() const override;

  // One physics step of the servo period at now_ns (the hand's servo, contacts, the slip
  // truth, a tactile frame every 1 / tactile_rate_hz); nothing while not active.
  void step(std::int64_t now_ns) override;
  // The station's grasp has been acquired (raising-force -> holding): the object's angle is
  // measured from here and its fixture (gravity off) is removed.
  void grasp_state_changed(protocol::GraspState from, protocol::GraspState to) override;

  double object_angle_rad() const override;
  bool object_dropped() const override;
  std::array<PadTruth, 2> pads_now() const override;
  std::array<PadTruth, 2> pads_at_last_frame() const override;
  const SlipTruthMonitor& slip() const override;

  // For the world's owner only (the emulator, which sees the pads press instead of a grasp
  // state): the object's angle is measured from its orientation now; gravity is turned on.
  void mark_reference_orientation();
  void release_fixture();
  bool fixture_released() const;

  // The pose the hand starts in (open, pre-grasp).
  HandJoints pregrasp_pose() const;
  const std::string& model_xml() const { return xml_; }
  double sim_time_s() const;
  PadPairCounts pad_pair_counts() const;
  // MuJoCo's own stage timers (collision, constraint assembly, the solver...), for a profile:
  // turned on for every model of the process (MuJoCo's time callback is global), so never in
  // a run whose speed matters otherwise. Seconds per stage since the timers were turned on.
  static void enable_stage_timers();
  struct StageSeconds {
    double step = 0, collision = 0, make_constraint = 0, project_constraint = 0, solver = 0, kinematics = 0,
           velocity = 0;
  };
  StageSeconds stage_seconds() const;

 private:
  void gather_contacts();
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string xml_;
};

}  // namespace telemanip::sim
