#include "telemanip/remote/slip_truth.hpp"

#include <algorithm>
#include <cmath>

#include "telemanip/common/clock.hpp"
#include "telemanip/common/units.hpp"

namespace telemanip::remote {

void SlipTruthMonitor::step(std::int64_t now_ns, double dt_s, const std::array<double, 2>& slip_mm_s,
                            double true_angle_rad) {
  speed_mm_s_ = slip_mm_s;
  const double fastest = std::max(slip_mm_s[0], slip_mm_s[1]);
  distance_mm_ += fastest * dt_s;
  const bool above = fastest > kEventSpeed_mm_s;
  if (above) slipping_time_s_ += dt_s;
  if (above && !above_) {
    run_ = SlipEvent{};
    run_.onset_ns = now_ns;
    run_.angle_at_onset_rad = true_angle_rad;
    run_is_event_ = false;
  }
  if (above) {
    run_.distance_mm += fastest * dt_s;
    run_.peak_mm_s = std::max(run_.peak_mm_s, fastest);
    run_.angle_lost_rad =
        std::max(run_.angle_lost_rad, std::abs(std::remainder(true_angle_rad - run_.angle_at_onset_rad, 2.0 * kPi)));
    if (!run_is_event_ && now_ns - run_.onset_ns >= s_to_ns(kEventMinDuration_s)) {
      run_is_event_ = true;
      ++events_;
    }
  } else if (above_) {
    run_.end_ns = now_ns;
  }
  // The newest event's record follows the run as it grows, and gets its end when it stops.
  if (run_is_event_) log_[static_cast<std::size_t>((events_ - 1) % kCapacity)] = run_;
  if (!above) run_is_event_ = false;
  above_ = above;
}

}  // namespace telemanip::remote
