#pragma once
// The remote side built one way for remote_station, telemanip_sim and the tests. Two steps, so
// that a program checks everything before it creates any file or socket: a prepare function
// checks the options and builds the hand (prepare_real_remote here; the simulated hand's is
// sim::prepare_simulated_remote); make_remote() puts the station on the caller's link and
// recorder.
//
// Whoever runs the loop steps a simulated world itself, once per servo period and before the
// station's step at the same instant (step_remote below); the station never moves it.
#include <memory>
#include <string>

#include "telemanip/common/csv_recorder.hpp"
#include "telemanip/protocol/link.hpp"
#include "telemanip/remote/hand_driver.hpp"
#include "telemanip/remote/hand_simulation.hpp"
#include "telemanip/remote/remote_options.hpp"
#include "telemanip/remote/remote_station.hpp"

namespace telemanip::remote {

inline constexpr double kServoPeriodS = 0.001;  // Delta_r1: the hand's servo and physics tick [s]

struct RemoteParts {
  std::string object_name = "unknown";  // a real hand's object is unknown to the station
  std::string object_description = "an unknown object";
  RemoteStationConfig config;            // the options resolved; pregrasp from the hand
  std::unique_ptr<HandDriver> hand;      // configured and active
  HandSimulation* simulation = nullptr;  // the same hand when it is simulated (its truth, its clock)
};

// A real SDH2 with its DSACON32m: the hand configuration file and the ports that override it.
struct RealHandOptions {
  std::string kind = "sim";  // sim | sdh2
  std::string config_file;   // TOML (empty: the SDH2's defaults)
  std::string sdh2_port, dsa_port;
};

// A real hand (kind sdh2): the driver connects, tares and re-arms before this returns;
// ConfigError with the driver's one line if it cannot.
RemoteParts prepare_real_remote(const RemoteControlOptions& options, const RealHandOptions& real);

std::unique_ptr<RemoteStation> make_remote(RemoteParts& parts, protocol::RemoteLink& link, CsvRecorder* recorder);

// One servo period at now_ns: the simulated world's physics first (if the hand is simulated),
// then the station.
inline void step_remote(RemoteParts& parts, RemoteStation& station, std::int64_t now_ns) {
  if (parts.simulation) parts.simulation->step(now_ns);
  station.step(now_ns);
}

}  // namespace telemanip::remote
