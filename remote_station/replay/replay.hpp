#pragma once
// telemanip_replay's engine: the remote's decisions re-made offline from a recording (--record).
// The recorded Checker iterations (both tactile frames, the joints, the setpoint, the flags)
// and the commands the port took are fed, in the order the station saw them, to a fresh
// GraspController and RemotePort built from the recorded configuration (options changed on
// the command line override it); each decision is compared with the recorded one, field by
// field.
//
// What it is: the same pure code path as the station's (remote_station.cpp's checker_tick):
// estimate_contact() on each frame, GraspController::decide(), and the port. What it is not:
// a simulation. The hand's later joints and frames are the recorded ones, whatever the replay
// decides, so after the first decision that differs the later inputs are those the recorded
// decisions caused ("open loop"): the differences say what would have been decided on the
// states the run went through, not where a changed run would have gone.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "telemanip/remote/remote_station_config.hpp"

namespace telemanip::remote {

struct ReplayDifference {
  std::uint64_t iteration = 0;
  double t_s = 0.0;  // the iteration's time on the station clock [s]
  std::string field, recorded, replayed;
};

struct ReplayResult {
  std::uint64_t iterations = 0;            // iterations replayed
  std::uint64_t iterations_differing = 0;  // with at least one field different
  std::uint64_t b_differing = 0;           // of which B itself
  std::uint64_t commands_taken = 0;
  std::uint64_t iteration_gaps = 0;             // iterations missing from the recording (its queue was full)
  std::uint64_t unreadable = 0;                 // messages with fields missing or of the wrong type
  std::uint64_t first_differing_iteration = 0;  // 0: none
  std::vector<ReplayDifference> differences;    // every differing field, in order
  std::vector<std::pair<std::string, std::uint64_t>> by_field;  // how many iterations each field differs in
};

// The recorded station's configuration ("remote_config" metadata). Throws ConfigError with one
// line when the file is not a recording of a remote station.
RemoteStationConfig recorded_remote_config(const std::string& path);
// The same, or nullopt when the recording has no remote station (a local station's).
std::optional<RemoteStationConfig> recorded_remote_config_if_any(const std::string& path);

// Replays path with cfg (the recorded configuration, or one changed from it).
ReplayResult replay_recording(const std::string& path, const RemoteStationConfig& cfg);

}  // namespace telemanip::remote
