#pragma once
// The two messages of the system. Field comments carry units; every datagram also carries
// the header fields (session, sequence, send time) and a MAC (see codec.hpp).
#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

namespace telemanip::protocol {

// Grasp state of the remote station, sent in every feedback packet (seed 004's stages).
enum class GraspState : std::uint8_t {
  kIdle = 0,          // fingers open, not yet closing
  kClosing = 1,       // a2: closing until both pads report contact
  kRaisingForce = 2,  // a3: raising the grasp force to f_d
  kHolding = 3,       // a4: grasp acquired, accepting commands
  kLost = 4,          // contact lost on a pad / object dropped
  kCount = 5
};

// Watchdog and fault bits of FeedbackMsg::flags.
enum FeedbackFlags : std::uint16_t {
  kFlagCommandTimeout = 1u << 0,   // no valid command for longer than the watchdog timeout
  kFlagSafeStop = 1u << 1,         // a non-finite value was caught; station holds its safe state
  kFlagNoCommandYet = 1u << 2,     // no command received since start
  kFlagRefusedPositive = 1u << 3,  // B = 1 refuses a rotation toward larger gamma
  kFlagRefusedNegative = 1u << 4,  // B = 1 refuses a rotation toward smaller gamma
  // Why B = 1 (at most one set, only while B = 1), so the operator's side can name it:
  kFlagCauseReach = 1u << 5,         // the step is outside the fingers' IK / joint limits
  kFlagCauseFrictionCone = 1u << 6,  // the step would leave the friction cone (beta >= alpha)
  kFlagCauseNoContact = 1u << 7,     // a pad lost its contact
  kFlagCauseSlip = 1u << 8,          // the object slipped against the pads in the refused direction
  kFlagHandFault = 1u << 9,          // the hand's driver latched a fault: nothing moves (B = 1 both ways)
};
constexpr std::uint16_t kFlagCauseMask =
    kFlagCauseReach | kFlagCauseFrictionCone | kFlagCauseNoContact | kFlagCauseSlip | kFlagHandFault;

// "none", "reach", "friction_cone", "no_contact" or "slip", from a feedback's flags.
const char* b_cause_name(std::uint16_t flags);
// "idle", "closing", "raising-force", "holding", "LOST".
// The states' names, indexed by their number (the telemetry schema's levels, the logs).
inline constexpr std::array<std::string_view, 5> kGraspStateNames{"idle", "closing", "raising-force", "holding",
                                                                  "LOST"};
const char* to_string(GraspState s);

struct Header {
  std::uint64_t session_id = 0;   // random per process start
  std::uint64_t sequence = 0;     // strictly increasing per session
  std::int64_t send_time_ns = 0;  // sender's CLOCK_MONOTONIC when encoded [ns]
};

// Local -> remote.
// What the remote's port makes of a command (the local controller's scheme, README
// "Controllers"): the Checker follows gamma^l itself, or the wave variable's position, and
// the TDPA port also counts the energy carried.
enum class PortKind : std::uint8_t {
  kPosition = 0,  // port_value unused (0): pd, pd-damping, model
  kWave = 1,      // port_value = the wave variable u^l [sqrt(Nm rad / s)... per rad of gamma]
  kEnergy = 2,    // port_value = the energy that entered at the local port so far [J]
  kCount = 3
};

// Bits of CommandMsg::flags.
enum CommandFlags : std::uint8_t {
  // The operator's haptic device latched a fault (forces off, not yet re-armed): gamma^l is
  // not an operator's intent, so the remote holds the object where it is until it clears.
  kCommandFlagDeviceFault = 1u << 0,
};
constexpr std::uint8_t kCommandFlagsDefined = kCommandFlagDeviceFault;

struct CommandMsg {
  Header header;
  double gamma_l_rad = 0.0;  // commanded object orientation gamma^l [rad]
  double q_l_rad = 0.0;      // haptic joint angle q^l [rad] (for telemetry)
  double port_value = 0.0;   // the scheme's port variable (PortKind)
  PortKind port = PortKind::kPosition;
  std::uint8_t flags = 0;  // CommandFlags
};

// Remote -> local.
struct FeedbackMsg {
  Header header;
  double gamma_r_rad = 0.0;  // estimated object orientation gamma^r [rad]
  std::uint8_t b = 0;        // 1 = the commanded movement is not valid (unreachable or unsafe)
  GraspState grasp_state = GraspState::kIdle;
  std::uint16_t flags = 0;             // FeedbackFlags
  double f_k_n = 0.0;                  // mean grasp force of both pads [N]
  double beta1_rad = 0.0;              // angle between grasp line and pad normal, finger 1 [rad]
  double beta2_rad = 0.0;              // same, finger 2 [rad]
  double alpha_rad = 0.0;              // friction cone half-angle atan(mu) [rad]
  double d_k_mm = 0.0;                 // distance between contact points [mm]
  std::uint64_t echo_sequence = 0;     // sequence of the newest command held (0: none yet)
  std::int64_t echo_send_time_ns = 0;  // that command's send time, on the LOCAL clock [ns]
  std::int64_t echo_hold_ns = 0;       // how long the remote had held it when sending [ns]
  double port_value = 0.0;             // the remote port's variable: wave v^r, or energy in [J] (PortKind)
};

// The round trip T^l + T^r from a feedback's echo fields (our own send time of the echoed
// command and how long the remote held it), or nullopt where they make no sense (negative, or
// an overflow: with --insecure anyone can send them). The local station's round trip figure
// and the delay bound's round trip check both use it.
std::optional<std::int64_t> round_trip_ns(std::int64_t receive_ns, std::int64_t echo_send_ns,
                                          std::int64_t echo_hold_ns);

}  // namespace telemanip::protocol
