#pragma once
// The local station's control options, shared by local_station and the virtual-time runner
// so both take the same option names and config files. Defaults are the paper's values.
#include <string>

#include <CLI/CLI.hpp>

#include "telemanip/local/local_station.hpp"

namespace telemanip::local {

struct LocalControlOptions {
  LocalStationConfig station;
  std::string operator_profile = "paper";
  bool allow_unsafe_gains = false;
};

void add_local_control_options(CLI::App& app, LocalControlOptions& o);

// Range checks and condition (3) against the configured bounds and this station's own
// outgoing delay bound; throws ConfigError with one line naming the numbers.
void validate_local_control_options(const LocalControlOptions& o, double outgoing_max_delay_s);

}  // namespace telemanip::local
