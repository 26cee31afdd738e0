#pragma once
// A simulated hand as the remote station and the programs that own one see it.
//
// The simulator is passive towards control code: the station reads its truth (for telemetry
// only; the Checker and the estimator never see it) and publishes its grasp state to an
// observer, and nothing it calls changes the simulated world. The world moves only when its
// owner (the runner, remote_station's loop, the emulator) steps it, once per servo period,
// before the station's step at the same instant.
#include <array>
#include <cstdint>

#include "telemanip/protocol/messages.hpp"
#include "telemanip/remote/finger_kinematics.hpp"
#include "telemanip/remote/slip_truth.hpp"

namespace telemanip::remote {

// What the simulator's contact solver applies on one distal pad: the ground truth that a
// tactile reading is judged against.
struct PadTruth {
  double normal_force_n = 0.0;  // sum of the normal forces of all contacts on the pad [N]
  PadPoint centre_of_pressure;  // normal-force-weighted mean contact point on the pad [m]
  int contacts = 0;             // contact points the solver used
};

// What only a simulator knows, read-only.
class SimulationTruth {
 public:
  virtual ~SimulationTruth() = default;
  // Object rotation about z since the grasp was acquired [rad].
  virtual double object_angle_rad() const = 0;
  virtual bool object_dropped() const = 0;
  // The pads [left, right] now, and at the instant the newest tactile frame was taken (the
  // instant a reading must be compared at).
  virtual std::array<PadTruth, 2> pads_now() const = 0;
  virtual std::array<PadTruth, 2> pads_at_last_frame() const = 0;
  // How the pads slide over the object (per physics step) and the slip events so far.
  virtual const SlipTruthMonitor& slip() const = 0;
};

// Told of each change of the station's grasp state, in the tick that made it (a simulator uses
// it to take the object out of its fixture once the grasp holds, as a person would let go).
class GraspObserver {
 public:
  virtual ~GraspObserver() = default;
  virtual void grasp_state_changed(protocol::GraspState from, protocol::GraspState to) = 0;
};

// The simulated world's own clock: one physics step of the servo period at now_ns.
class HandSimulation : public SimulationTruth, public GraspObserver {
 public:
  virtual void step(std::int64_t now_ns) = 0;
};

}  // namespace telemanip::remote
