#pragma once
// The remote station's control options, shared by remote_station and the virtual-time runner.
// Defaults are the paper's values (f_d 5 N, lambda 0.1, Delta_gamma 0.25 deg, mu 0.4).
#include <string>

#include <CLI/CLI.hpp>

#include "telemanip/remote/mujoco_hand.hpp"
#include "telemanip/remote/remote_station.hpp"

namespace telemanip::remote {

struct RemoteControlOptions {
  RemoteStationConfig station;
  MujocoHandParams hand;
  std::string object = "box40";
  std::string estimator = "eq15";
  std::string feedback = "periodic";
  double dgamma_deg = 0.25;
  double joint_margin_deg = 5.0;
};

void add_remote_control_options(CLI::App& app, RemoteControlOptions& o);
// Range checks; fills the derived fields (Delta_gamma in rad, estimator kind). Throws
// ConfigError with one line.
void finish_remote_control_options(RemoteControlOptions& o);

}  // namespace telemanip::remote
