#pragma once
// The robot's decisions, one per new tactile frame: the grasp stages of seed 004 (close, raise
// the force, hold), the Checker, the gamma^r estimator and the tactile slip detector. Pure:
// the contacts, the joints, the setpoint in force and the command's target in; the setpoint to
// post and the Checker's decision out. No hand, no socket, no clock of its own, no allocation.
// RemoteStation feeds it, posts what it decides, and publishes and records the rest.
#include <array>
#include <cstdint>

#include "telemanip/remote/checker.hpp"
#include "telemanip/remote/contact_estimator.hpp"
#include "telemanip/remote/gamma_estimator.hpp"
#include "telemanip/remote/grasp_sequencer.hpp"
#include "telemanip/remote/remote_port.hpp"
#include "telemanip/remote/remote_station_config.hpp"
#include "telemanip/remote/slip_detector.hpp"

namespace telemanip::remote {

struct GraspInput {
  std::array<ContactEstimate, 2> contact{};  // from this frame's pads [left, right]
  HandJoints q{};                            // measured joints
  HandJoints q_d{};                          // the setpoint the hand holds now
  std::int64_t frame_stamp_ns = 0;           // when the frame was taken
  std::int64_t now_ns = 0;
  bool have_command = false;           // a command has arrived (the operator is there)
  bool command_stale = false;          // the watchdog has flagged the command
  bool operator_device_fault = false;  // the command says the operator's device is faulted: hold
  double actuation_lag_s = 0.0;        // HandDriver::actuation_lag_s(): what this frame shows lags the targets
  bool hand_behind = false;            // HandDriver::behind(): the fingers have not reached q_d yet
};

struct GraspDecision {
  CheckerOutput out;          // the decision: B, its cause, the diagnostics
  bool post_targets = false;  // post targets to the hand (the station checks them first)
  HandJoints targets{};
  bool acquired = false;       // the grasp was acquired on this frame (q(0) recorded)
  bool holding_stage = false;  // the hold stage ran (HOLDING or LOST): the holding figures apply
  // The slip detector (hold stage only): its verdict on this frame, its residual and the
  // contact normals' directions (NaN without a valid grasp).
  bool slip_alarm = false;
  bool slip_observed = false;  // the detector looked at this frame (slip_residual_rad is its residual)
  double slip_residual_rad = 0.0;
  std::array<double, 2> psi_rad{NAN, NAN};
};

class GraspController {
 public:
  explicit GraspController(const RemoteStationConfig& cfg);

  // The fingers leave the pregrasp pose (IDLE -> CLOSING).
  void start() { sequencer_.start(); }
  // One decision on a new tactile frame; port gives the command's target (the scheme's remote half).
  GraspDecision decide(const GraspInput& in, RemotePort& port);

  protocol::GraspState state() const { return sequencer_.state(); }
  bool holding_or_lost() const { return sequencer_.holding_or_lost(); }
  // gamma^r as the operator is told it (0 before the grasp holds).
  double gamma_r_rad() const;
  const GammaEstimator& estimator() const { return estimator_; }
  const Checker& checker() const { return checker_; }

 private:
  GraspDecision close_fingers(const GraspInput& in, GraspDecision d);
  GraspDecision raise_force(const GraspInput& in, GraspDecision d);
  GraspDecision hold(const GraspInput& in, GraspDecision d, RemotePort& port);
  void watch_for_slip(const GraspGeometry& grasp, const GraspInput& gin, CheckerInput& in, GraspDecision& d);
  double steps_at(std::int64_t t_ns) const;

  RemoteStationConfig cfg_;
  Checker checker_;
  GammaEstimator estimator_;
  GraspSequencer sequencer_;
  SlipDetector slip_detector_;
  double last_d_k_mm_ = 0.0;             // the last decision's d_k (a frame without a valid grasp keeps it)
  std::int64_t observed_stamp_ns_ = -1;  // the newest frame the detector has seen
  // The rotation steps commanded per decision, newest last: a real hand's tactile frame shows
  // the steps of actuation_lag_s before it was taken (the slip detector's reference). A
  // fixed ring: no allocation.
  struct StepsAt {
    std::int64_t t_ns;
    double steps_rad;
  };
  std::array<StepsAt, 128> steps_history_{};
  std::size_t steps_count_ = 0;
};

}  // namespace telemanip::remote
