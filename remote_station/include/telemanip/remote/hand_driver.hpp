#pragma once
// The narrow interface between the remote control loop and a robot hand, with the same
// lifecycle as the haptic side. An SDHLibrary-based driver implements it for a real SDH2:
// see the README section "Writing a real hand driver". Per-cycle calls never throw.
#include <array>
#include <string>

#include "telemanip/remote/checker.hpp"
#include "telemanip/remote/slip_truth.hpp"
#include "telemanip/remote/tactile_pad.hpp"

namespace telemanip::remote {

enum class HandStatus { kOk = 0, kNotActive, kFault };

class HandDriver {
 public:
  virtual ~HandDriver() = default;
  virtual HandStatus configure(double servo_dt_s) = 0;
  virtual HandStatus activate() = 0;
  virtual HandStatus deactivate() = 0;
  // Joint position targets for the hand's own position servo [rad] (axes 1, 2, 5, 6).
  virtual HandStatus set_joint_targets(const HandJoints& q_d) = 0;
  // Measured joint angles [rad].
  virtual HandStatus read_joints(HandJoints& q) = 0;
  // Newest tactile frame of each distal pad [left, right], with its time stamp.
  virtual HandStatus read_tactile(TactileFrame& left, TactileFrame& right) = 0;
  // One servo period: a real driver exchanges with the hand here; the simulation steps physics.
  virtual HandStatus cycle(std::int64_t now_ns) = 0;
  virtual std::string name() const = 0;
};

// What the simulator's contact solver applies on one distal pad: the ground truth that a
// tactile reading is judged against (never seen by the Checker).
struct PadTruth {
  double normal_force_n = 0.0;  // sum of the normal forces of all contacts on the pad [N]
  PadPoint centre_of_pressure;  // normal-force-weighted mean contact point on the pad [m]
  int contacts = 0;             // contact points the solver used
};

// What only a simulator knows. Kept out of HandDriver on purpose: the Checker and the
// estimator never see it (the object is unknown to the controller); the remote station
// hands it to the telemetry recorder only.
class SimulationTruth {
 public:
  virtual ~SimulationTruth() = default;
  // Object rotation about z since the grasp completed [rad].
  virtual double object_angle_rad() const = 0;
  virtual bool object_dropped() const = 0;
  // The object rests in a fixture (gravity off) until the grasp is acquired; this removes it.
  virtual void release_fixture() = 0;
  // Marks the current object orientation as gamma = 0.
  virtual void mark_reference_orientation() = 0;
  // The pads [left, right] now, and at the instant the newest tactile frame was taken (the
  // instant a reading must be compared at).
  virtual std::array<PadTruth, 2> pads_now() const = 0;
  virtual std::array<PadTruth, 2> pads_at_last_frame() const = 0;
  // How the pads slide over the object (per physics step) and the slip events so far.
  virtual const SlipTruthMonitor& slip() const = 0;
};

}  // namespace telemanip::remote
