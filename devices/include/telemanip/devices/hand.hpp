#pragma once
// The robot hand seam, below the remote station: the types a hand driver speaks in and the
// interface every hand (the MuJoCo simulation in sim/hand, the SDH2 driver, the tests' doubles)
// implements.
//
// The contract: no call blocks. A driver with real I/O runs it on a thread of its own and
// answers these calls from the newest state it has (a lock-free Snapshot,
// common/snapshot.hpp); the 1 kHz control thread never waits for a serial line.
#include <array>
#include <cstdint>
#include <string>

#include "telemanip/common/json_writer.hpp"

namespace telemanip::devices {

// One finger's two flexion joints [rad].
struct JointPair {
  double proximal_rad = 0.0;
  double distal_rad = 0.0;
};
using HandJoints = std::array<JointPair, 2>;  // the pinch's fingers [left, right]

// The distal pad's 68 active texels (DSA 9205, 13 rows) in the Checker's row-major layout.
constexpr int kTexels = 68;
constexpr std::uint16_t kTexelMaxRaw = 4095;
constexpr double kTexelFullScale_N = 3.0;  // a calibrated texel reads 4095 at 3 N

struct TactileFrame {
  std::int64_t stamp_ns = 0;                 // when the frame was taken, on the host's clock [ns]
  std::uint64_t sequence = 0;                // counts the frames of this pad from 1; 0 = no frame yet
  std::array<std::uint16_t, kTexels> raw{};  // calibrated: kTexelMaxRaw = kTexelFullScale_N
};

enum class HandStatus { kOk = 0, kNotActive, kFault };

// Why a hand is not OK, latched by the driver until it has re-armed.
struct HandFault {
  bool active = false;
  const char* reason = "";   // one line, static storage ("tactile: no frame for 250 ms")
  std::uint64_t faults = 0;  // faults latched since start
  std::uint64_t rearms = 0;  // recoveries since start
};

class HandDriver {
 public:
  virtual ~HandDriver() = default;
  virtual HandStatus configure(double servo_dt_s) = 0;
  virtual HandStatus activate() = 0;
  virtual HandStatus deactivate() = 0;
  // Joint position targets for the hand's own position servo [rad] (the pinch's axes).
  virtual HandStatus set_joint_targets(const HandJoints& q_d) = 0;
  // Measured joint angles [rad].
  virtual HandStatus read_joints(HandJoints& q) = 0;
  // Newest tactile frame of each distal pad [left, right]; a frame already returned comes
  // back with the same sequence number (the caller decides once per new frame).
  virtual HandStatus read_tactile(TactileFrame& left, TactileFrame& right) = 0;
  // The driver's call once per servo period: its status now (a threaded driver's I/O runs on
  // its own thread; a simulated hand's world is stepped by its owner, never from here).
  virtual HandStatus cycle(std::int64_t now_ns) = 0;
  virtual std::string name() const = 0;
  // The latched fault, if any (a simulation has none).
  virtual HandFault fault() const { return {}; }
  // How long after a target is posted the hand is there [s]: what a tactile frame taken now
  // shows is the result of the targets posted this long before (0 for the simulation, whose
  // servo and pads are read in the same step).
  virtual double actuation_lag_s() const { return 0.0; }
  // The targets the hand holds since its last re-arm, where the driver knows them: the station
  // resumes from these (after a stuck axis its own last setpoint has run ahead of the finger,
  // which would lunge there once the motor moves again). False: the station's last setpoint stands.
  virtual bool held_targets(HandJoints& q_d) const {
    (void)q_d;
    return false;
  }
  // True while a finger has not reached the targets posted (they lead it beyond its grip, see
  // Sdh2HandConfig::behind_deg): a rotation step planned now would start from a setpoint the
  // hand is not at, and the freed finger would lunge through all of them at once. The station
  // takes no rotation step meanwhile. A simulated hand's servo is always there (false).
  virtual bool behind() const { return false; }
  // The driver's own figures for the run's summary (counters, latencies); off the loop thread.
  virtual JsonObject summary() const { return {}; }
};

}  // namespace telemanip::devices
