#pragma once
// The remote station's control options, shared by remote_station and the virtual-time runner.
// Defaults are the paper's values (f_d 5 N, lambda 0.1, Delta_gamma 0.25 deg, mu 0.4).
#include <string>

#include "telemanip/common/option_table.hpp"

#include "telemanip/remote/remote_station.hpp"

namespace telemanip::remote {

// The station's own options, for any hand (the simulated hand's: sim/simulated_remote.hpp).
struct RemoteControlOptions {
  RemoteStationConfig station;
};

// Each option's name, unit, range, conversion and help (Delta_gamma and the joint margin are
// given in deg and stored in rad); the table checks the ranges (OptionTable::finish).
void add_remote_control_options(OptionTable& table, RemoteControlOptions& o);
// The fields derived from others (the station's pregrasp tilt from the hand's).
void finish_remote_control_options(RemoteControlOptions& o);

}  // namespace telemanip::remote
