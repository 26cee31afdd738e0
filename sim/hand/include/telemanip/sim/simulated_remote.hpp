#pragma once
// The remote side on the simulated hand: the options only a simulated hand has (the object,
// the servo, the texel noise) and the assembly of the station's parts around a MujocoHand.
// The program that runs the loop steps the world (remote::step_remote).
#include <string>

#include "telemanip/common/option_table.hpp"
#include "telemanip/remote/remote_assembly.hpp"
#include "telemanip/sim/mujoco_hand.hpp"
#include "telemanip/sim/object_spec.hpp"

namespace telemanip::sim {

struct SimulatedHandOptions {
  MujocoHandParams params;
  std::string object = "box40";
};

void add_simulated_hand_options(OptionTable& table, SimulatedHandOptions& o);

// Loads the object and builds the simulated hand (configured and active); throws ConfigError
// with one line.
remote::RemoteParts prepare_simulated_remote(const remote::RemoteControlOptions& control,
                                             const SimulatedHandOptions& sim);
// The same from a station configuration of one's own (the tests).
remote::RemoteParts prepare_simulated_remote(const ObjectSpec& object, remote::RemoteStationConfig config,
                                             const MujocoHandParams& hand);

}  // namespace telemanip::sim
