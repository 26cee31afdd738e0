#pragma once
// The hand seam as the remote station sees it: the interface itself lives in the device layer
// (telemanip/devices/hand.hpp); what only a simulator knows is declared here.
#include <array>
#include <string>

#include "telemanip/devices/hand.hpp"
#include "telemanip/remote/checker.hpp"
#include "telemanip/remote/slip_truth.hpp"
#include "telemanip/remote/tactile_pad.hpp"

namespace telemanip::remote {

using devices::HandDriver;
using devices::HandFault;
using devices::HandStatus;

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
