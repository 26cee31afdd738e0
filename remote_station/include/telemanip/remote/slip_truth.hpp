#pragma once
// The simulator's truth about slip: how fast each pad's contact slides over the object, and
// the slip events it makes. Stepped once per physics step (1 kHz) with the tangential slip
// speed of each pad; never seen by the Checker or the slip detector (they judge from the
// tactile frames and the joints alone). Fixed storage: no allocation per step.
//
// A slip event is the definition of issue #24: the true slip speed of either pad above
// kEventSpeed_mm_s for at least kEventMinDuration_s. Its onset is the first step above the
// speed; it ends at the first step below it.
#include <array>
#include <cstdint>

namespace telemanip::remote {

struct SlipEvent {
  std::int64_t onset_ns = 0;        // first step above the event speed [ns]
  std::int64_t end_ns = -1;         // first step below it again (-1: still slipping) [ns]
  double distance_mm = 0.0;         // distance slid over the event, the faster pad [mm]
  double peak_mm_s = 0.0;           // highest slip speed in the event [mm/s]
  double angle_at_onset_rad = 0.0;  // the object's true angle at the onset [rad]
  double angle_lost_rad = 0.0;      // largest |true angle - angle at onset| during the event [rad]
};

class SlipTruthMonitor {
 public:
  static constexpr double kEventSpeed_mm_s = 2.0;
  static constexpr double kEventMinDuration_s = 0.050;
  static constexpr std::size_t kCapacity = 1024;  // events kept; later ones are counted only

  // One physics step at now_ns: each pad's tangential slip speed [mm/s] and the true angle.
  void step(std::int64_t now_ns, double dt_s, const std::array<double, 2>& slip_mm_s, double true_angle_rad);

  const std::array<double, 2>& speed_mm_s() const { return speed_mm_s_; }
  // Time with either pad above the event speed [s] and the distance slid by the faster pad [mm]
  // since the start (cumulative: a reader takes differences over the span it cares about).
  double slipping_time_s() const { return slipping_time_s_; }
  double distance_mm() const { return distance_mm_; }
  // Events that have lasted the minimum duration (the last one may still be running).
  std::uint64_t event_count() const { return events_; }
  const SlipEvent& event(std::uint64_t i) const { return log_[static_cast<std::size_t>(i % kCapacity)]; }

 private:
  std::array<double, 2> speed_mm_s_{0.0, 0.0};
  double slipping_time_s_ = 0.0, distance_mm_ = 0.0;
  bool above_ = false;  // the current step is above the event speed
  SlipEvent run_;       // the run above the speed in progress (an event once long enough)
  bool run_is_event_ = false;
  std::uint64_t events_ = 0;
  std::array<SlipEvent, kCapacity> log_{};
};

}  // namespace telemanip::remote
