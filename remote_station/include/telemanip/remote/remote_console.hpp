#pragma once
// What the robot side's console shows of the remote station: a trivially copyable view the
// loop publishes through a Snapshot (no allocation, no lock), and the JSON texts the console
// thread builds from it. The drawing of the fingers, contacts and friction cones is computed
// here with the same SDH2 kinematics the Checker uses, so the page draws, never models.
#include <cstdint>
#include <string>

#include "telemanip/protocol/message_receiver.hpp"
#include "telemanip/remote/remote_station.hpp"

namespace telemanip::remote {

struct RemoteConsoleView {
  std::int64_t tick_ns = 0;   // the tick's time, on the loop's clock [ns]
  std::int64_t start_ns = 0;  // the station's first step on that clock (status.t_s counts from it)
  RemoteStatus status;
  HandReading reading;           // tactile frames, joints, contacts of the newest Checker iteration
  protocol::ReceiveCounters rx;  // the command receiver's counters, rejections by reason
  std::uint64_t safe_stops = 0;
  std::uint64_t hand_errors = 0;
};

struct RemoteConsoleConfig {
  std::string object;
  double f_d_n = 5.0;
  double force_band_n = 1.5;
  double alpha_rad = 0.0;
  double tbar_r_s = 0.65;
};

// Sent once per client: the configuration and the tactile pad's texel layout.
std::string remote_console_hello(const RemoteConsoleConfig& config);
// One frame; unix_offset_ns maps the loop's clock to CLOCK_REALTIME.
std::string remote_console_frame(const RemoteConsoleView& view, const RemoteConsoleConfig& config,
                                 std::int64_t unix_offset_ns);

}  // namespace telemanip::remote
