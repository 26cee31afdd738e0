#pragma once
// The real hand: a Schunk SDH2 over its ASCII protocol and its DSACON32m pads, behind the
// HandDriver seam. Two I/O threads (the SDH2's exchanges, the DSA reader) and lock-free
// mailboxes, so that no call from the 1 kHz control thread waits for a line:
//   set_joint_targets() posts the pinch targets; read_joints() and read_tactile() take the
//   newest state; cycle() only reports the latched fault.
// The SDH2 thread cycles tpap (all seven targets out, actual angles back), m (start the move),
// vel (actual velocities); the axes outside the pinch stay where they were found, axis 0 at
// the configured base angle. Every exchange has a timeout and a resync; repeated failures, a
// closed line or an axis that does not follow latch a fault. Re-arm after a reconnect: the
// hand's own held targets are kept where it kept its power (the grip is their offset into the
// object: the actual angles as targets would let go of it); where it lost power, the actual
// angles become the targets and the currents ramp back. The control side's targets are
// followed again only once it has posted new ones. Never power=0 while holding: on the real
// hand that drops the object.
#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "telemanip/common/clock.hpp"
#include "telemanip/common/latency_histogram.hpp"
#include "telemanip/common/snapshot.hpp"
#include "telemanip/devices/device_health.hpp"
#include "telemanip/devices/dsa/dsa_reader.hpp"
#include "telemanip/devices/hand.hpp"
#include "telemanip/devices/io/byte_stream.hpp"
#include "telemanip/devices/sdh2/sdh2_hand_config.hpp"
#include "telemanip/devices/sdh2/sdh2_protocol.hpp"

namespace telemanip::devices {

struct Sdh2Counters {
  std::atomic<std::uint64_t> cycles{0}, timeouts{0}, firmware_errors{0}, malformed{0}, resyncs{0};
  std::atomic<std::uint64_t> faults{0}, rearms{0}, connects{0};
  std::atomic<std::uint64_t> behind_cycles{0};  // exchange cycles with a pinch axis behind its target
};

class Sdh2Hand final : public HandDriver {
 public:
  Sdh2Hand(const Sdh2HandConfig& cfg, Clock& clock);
  ~Sdh2Hand() override;

  HandStatus configure(double servo_dt_s) override;
  // Starts both threads and waits (start-up only) until the hand answers, the pads are tared
  // and frames flow; kFault if not within the boot time (fault().reason says why).
  HandStatus activate() override;
  HandStatus deactivate() override;
  HandStatus set_joint_targets(const HandJoints& q_d) override;
  // The measured angles moved on by the targets posted since the ones the hand was following
  // when they were read: one exchange cycle (~30 ms at 115200 baud) would otherwise reach
  // the Checker as a lag, and its incremental IK would count the last step twice.
  HandStatus read_joints(HandJoints& q) override;
  HandStatus read_tactile(TactileFrame& left, TactileFrame& right) override;
  HandStatus cycle(std::int64_t now_ns) override;
  std::string name() const override;
  HandFault fault() const override;
  bool held_targets(HandJoints& q_d) const override;
  bool behind() const override { return behind_.load(std::memory_order_relaxed); }
  JsonObject summary() const override;
  // From a target's post to its tpap leaving, plus one exchange cycle (the move), smoothed.
  double actuation_lag_s() const override {
    return static_cast<double>(actuation_lag_ns_.load(std::memory_order_relaxed)) * 1e-9;
  }

  const Sdh2Counters& counters() const { return counters_; }
  const DsaReader& tactile() const { return dsa_; }
  // From a tactile frame's arrival to the targets it caused leaving on the SDH2 line.
  LatencyHistogram frame_to_targets() const;
  const char* start_error() const { return start_error_.load(); }

 private:
  struct Targets {
    HandJoints q{};
    std::uint64_t sequence = 0;
    std::int64_t frame_arrival_ns = 0;  // the frame the Checker decided on
    std::int64_t posted_ns = 0;
  };
  struct Measured {
    HandJoints q{}, qdot{};
    HandJoints in_effect{};                // the targets the hand was following when q was read
    std::uint64_t in_effect_sequence = 0;  // their sequence (0: the hand's own held targets)
    std::int64_t stamp_ns = 0;
    std::uint64_t sequence = 0;
  };

  void run();
  bool connect();
  bool rearm();
  bool exchange(std::string_view command, const char* line, std::size_t len, sdh2::Reply& reply);
  bool exchange_query(std::string_view command, sdh2::Reply& reply);
  bool exchange_set(std::string_view command, const sdh2::AxisValues& values, sdh2::Reply& reply);
  void resync();
  void fault(const char* reason);
  bool cycle_once();
  sdh2::AxisValues axes_from(const HandJoints& q) const;
  HandJoints joints_from(const sdh2::AxisValues& deg) const;
  bool check_following(const sdh2::AxisValues& target, const sdh2::AxisValues& actual, const sdh2::AxisValues& previous,
                       std::array<bool, sdh2::kAxes>& behind);

  Sdh2HandConfig cfg_;
  Clock& clock_;
  DsaReader dsa_;
  std::unique_ptr<ByteStream> line_;
  sdh2::LineAssembler lines_;
  sdh2::AxisValues hold_{};  // the axes outside the pinch, as found
  sdh2::AxisValues last_actual_{};
  std::int64_t last_actual_ns_ = 0;  // when last_actual_ was read
  sdh2::AxisValues held_target_{};   // what the hand holds until the control side posts again
  sdh2::AxisValues sent_target_{};   // the targets of the last tpap (followed since its m)
  std::uint64_t sent_target_sequence_ = 0;
  std::uint64_t followed_sequence_ = 0;  // targets at or below this were posted before the re-arm
  std::int64_t not_following_since_ns_ = -1;
  // Per axis, target - actual while the axis follows closely, smoothed: its grip (the
  // target's offset into the object). A re-arm after a stuck axis puts the targets there
  // again from the actual angles, not where the setpoint ran while the motor did not move.
  sdh2::AxisValues following_offset_{};
  bool stuck_ = false;  // the last fault was an axis that did not follow
  int failures_ = 0;
  bool armed_ = false;
  bool ever_armed_ = false;
  std::uint64_t last_sent_sequence_ = 0;

  Snapshot<Targets> targets_;
  Snapshot<Measured> measured_;
  struct Rearmed {
    HandJoints q{};                   // the targets the hand re-armed with
    std::uint64_t posted_before = 0;  // the control side's targets posted before that re-arm
    bool valid = false;
  };
  Snapshot<Rearmed> rearmed_;                  // published by each re-arm (held_targets())
  std::uint64_t posted_ = 0;                   // control thread only
  std::int64_t decided_frame_arrival_ns_ = 0;  // control thread only
  LineHealth health_;
  Sdh2Counters counters_;
  mutable std::mutex latency_mutex_;  // the SDH2 thread records, the summary reads (never the loop)
  LatencyHistogram latency_{10'000};  // 10 us bins: up to 200 ms
  std::atomic<bool> stop_{false}, active_{false}, behind_{false};
  std::atomic<double> max_lead_deg_{0.0};  // the largest turn lead beyond the grips (SDH2 thread writes, summary reads)
  std::atomic<std::int64_t> actuation_lag_ns_{0};
  double post_to_send_ns_ = 0.0, cycle_ns_ = 0.0;  // SDH2 thread: smoothed (1/8 per sample)
  std::int64_t last_cycle_ns_ = 0;
  std::atomic<const char*> start_error_{"not started"};
  bool trace_ = false;  // TELEMANIP_SDH2_TRACE=1: every line both ways on stderr (the I/O thread)
  std::thread thread_;
};

}  // namespace telemanip::devices
