#pragma once
// The remote side built one way for remote_station, telemanip_sim and the tests. Two steps, so
// that a program checks everything before it creates any file or socket: prepare_remote()
// checks the options, loads the object and builds the hand; make_remote() puts the station on
// the caller's link and recorder.
#include <memory>

#include "telemanip/common/csv_recorder.hpp"
#include "telemanip/protocol/link.hpp"
#include "telemanip/remote/mujoco_hand.hpp"
#include "telemanip/remote/object_spec.hpp"
#include "telemanip/remote/remote_options.hpp"
#include "telemanip/remote/remote_station.hpp"

namespace telemanip::remote {

inline constexpr double kServoPeriodS = 0.001;  // Delta_r1: the hand's servo and physics tick [s]

struct RemoteParts {
  ObjectSpec object;                   // a real hand's object is unknown: name "unknown", no shape
  RemoteStationConfig config;          // the options resolved; pregrasp from the hand
  std::unique_ptr<MujocoHand> hand;    // the simulated hand (configured and active), or null
  std::unique_ptr<HandDriver> driver;  // a real hand's driver (active), or null
  HandDriver& active_hand() { return driver ? *driver : *hand; }
};

// A real SDH2 with its DSACON32m: the hand configuration file and the ports that override it.
struct RealHandOptions {
  std::string kind = "sim";  // sim | sdh2
  std::string config_file;   // TOML (empty: the SDH2's defaults)
  std::string sdh2_port, dsa_port;
};

// Finishes and checks the options (finish_remote_control_options), loads the object and builds
// the simulated hand; throws ConfigError with one line.
RemoteParts prepare_remote(RemoteControlOptions options);
// The same on a real hand (kind sdh2): the driver connects, tares and re-arms before this
// returns; ConfigError with the driver's one line if it cannot.
RemoteParts prepare_remote(RemoteControlOptions options, const RealHandOptions& real);
// The same from a station configuration of one's own (the tests).
RemoteParts prepare_remote(const ObjectSpec& object, RemoteStationConfig config, const MujocoHandParams& hand);

std::unique_ptr<RemoteStation> make_remote(RemoteParts& parts, protocol::RemoteLink& link, CsvRecorder* recorder);

}  // namespace telemanip::remote
