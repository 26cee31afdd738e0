#pragma once
// The remote station's configuration: the Checker's parameters, the rates, the grasp stages'
// thresholds, the slip detector and the pregrasp pose (from the hand).
#include "telemanip/protocol/scheme_ports.hpp"
#include "telemanip/remote/checker.hpp"
#include "telemanip/remote/gamma_estimator.hpp"
#include "telemanip/remote/hand_driver.hpp"
#include "telemanip/remote/sdh2_geometry.hpp"
#include "telemanip/remote/slip_detector.hpp"

namespace telemanip::remote {

struct RemoteStationConfig {
  CheckerParams checker;
  EstimatorKind estimator = EstimatorKind::kEq15;
  double checker_period_s = 0.05;  // Delta_r2 (SDH2 tactile delivers <= 30 frames/s)
  double channel_period_s = 0.01;  // Delta_r3
  // true: a fresh command is also answered at once (the next servo tick) with feedback; the
  // Delta_r3 schedule still runs, so feedback never stops when commands do (--feedback).
  bool feedback_on_command = false;
  double watchdog_timeout_s = 1.0;  // no valid command for longer -> flag, keep last target
  double close_rate_rad_s = 0.17;   // proximal closing speed while acquiring the grasp (~10 deg/s)
  double contact_force_n = 0.3;     // a pad is "in contact" above this
  double settle_band_n = 0.5;       // force within f_d +- this for settle_iterations -> holding
  int settle_iterations = 5;
  double contact_loss_s = 0.06;      // a pad below contact_force_n for longer -> LOST
  double stale_frame_s = 0.1;        // the Checker refuses to decide on an older tactile frame
  SlipDetectorParams slip;           // the tactile slip detector
  bool slip_response = true;         // false: slips are detected and logged only (the Checker
                                     // neither learns nor re-bases: the behaviour before #24)
  HandJoints pregrasp{};             // open pose to close from
  protocol::SchemePortParams ports;  // wave, tdpa: the port parameters (equal to the local's)
  double pregrasp_tilt_rad = sdh2::kPregraspTilt_rad;
};

}  // namespace telemanip::remote
