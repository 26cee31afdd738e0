#pragma once
// The summary's slip figures over the holding iterations: the detector's alarms against the
// simulator's true slip events (SlipTruthMonitor). Fed once per Checker iteration; fixed
// storage, no allocation (it runs inside the 1 kHz step).
//
// A true event counts as detected when an alarm falls within [onset - kEarly_s, onset +
// kDetectWithin_s]: an alarm up to kEarly_s before the onset saw the slip begin while it was
// still slower than the event speed.
#include <array>
#include <cstdint>

#include "telemanip/common/json_writer.hpp"
#include "telemanip/remote/slip_truth.hpp"

namespace telemanip::remote {

class SlipStatistics {
 public:
  static constexpr double kDetectWithin_s = 0.100;
  static constexpr double kEarly_s = 0.300;

  void alarm(std::int64_t now_ns);
  // One holding iteration: the truth (null for a real hand) and the sign of the rotation the
  // hand is making or last made (the push an event belongs to).
  void sample(std::int64_t now_ns, const SlipTruthMonitor* truth, double push_sign);
  // Adds the "slip" block (truth figures NaN without truth).
  void add_to(JsonObject& parent, double mu_hat, bool has_truth) const;

 private:
  bool alarm_between(std::int64_t from_ns, std::int64_t to_ns) const;
  void judge_pending(std::int64_t now_ns, const SlipTruthMonitor& truth, bool final);

  const SlipTruthMonitor* truth_ = nullptr;
  std::uint64_t alarms_ = 0;
  std::array<std::int64_t, 64> recent_alarms_ns_{};
  // Truth, over the holding iterations only.
  bool started_ = false;
  std::uint64_t next_event_ = 0;  // index of the first true event not yet seen
  // The truth's cumulative counters when holding began and at the last holding iteration.
  double start_time_s_ = 0.0, start_distance_mm_ = 0.0, last_time_s_ = 0.0, last_distance_mm_ = 0.0;
  std::uint64_t events_ = 0, detected_ = 0, events_by_push_[2] = {0, 0};
  double max_angle_lost_rad_ = 0.0;
  // Events waiting for their detection window to close: truth index and push sign.
  struct Pending {
    std::uint64_t index;
    double push_sign;
  };
  std::array<Pending, 32> pending_{};
  std::size_t pending_count_ = 0;
};

}  // namespace telemanip::remote
