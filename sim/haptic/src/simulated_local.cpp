#include "telemanip/sim/simulated_local.hpp"

#include "telemanip/sim/simulated_haptic_device.hpp"

namespace telemanip::sim {

local::LocalParts prepare_simulated_local(const local::LocalControlOptions& options) {
  auto device = std::make_unique<SimulatedHapticDevice>(OperatorProfile::from_name_or_file(options.operator_profile),
                                                        options.station.controller.fk_scale);
  SimulatedHapticDevice* simulation = device.get();
  local::LocalParts parts = local::prepare_local(options, std::move(device));
  parts.simulation = simulation;
  return parts;
}

}  // namespace telemanip::sim
