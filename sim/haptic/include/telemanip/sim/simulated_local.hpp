#pragma once
// The local side on the simulated PHANTOM joint, pushed by the --operator profile. The program
// that runs the loop steps the device (local::step_local).
#include "telemanip/local/local_assembly.hpp"

namespace telemanip::sim {

// Loads the operator profile, builds the simulated device and prepares the station on it
// (local::prepare_local); throws ConfigError with one line.
local::LocalParts prepare_simulated_local(const local::LocalControlOptions& options);

}  // namespace telemanip::sim
