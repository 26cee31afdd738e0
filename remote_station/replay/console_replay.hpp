#pragma once
// telemanip_replay FILE.mcap --console ADDR:PORT: a recording played into the operator console
// at --speed times real time (1 by default), so a recorded run is seen as it was live: the same
// pages, the same frames, built by the same remote_console_frame() / local_console_frame() from
// views rebuilt out of the recording (the CSV rows, the tactile frames and joints, the newest
// feedback, the receivers' verdicts so far). A runner's recording shows both stations, a
// station's its own side. It returns when the recording has been played.
#include <string>

#include "telemanip/console/console_server.hpp"

namespace telemanip::remote {

struct ConsoleReplayResult {
  double played_s = 0.0;     // recorded time played [s]
  std::uint64_t frames = 0;  // views published (one per recorded row)
  std::uint64_t frames_sent = 0;
};

ConsoleReplayResult replay_into_console(const std::string& recording, const console::ConsoleOptions& options,
                                        double speed);

}  // namespace telemanip::remote
