#include "telemanip/remote/slip_statistics.hpp"

#include <algorithm>
#include <cmath>

#include "telemanip/common/clock.hpp"
#include "telemanip/common/units.hpp"

namespace telemanip::remote {

void SlipStatistics::alarm(std::int64_t now_ns) {
  recent_alarms_ns_[alarms_ % recent_alarms_ns_.size()] = now_ns;
  ++alarms_;
}

bool SlipStatistics::alarm_between(std::int64_t from_ns, std::int64_t to_ns) const {
  const std::uint64_t kept = std::min<std::uint64_t>(alarms_, recent_alarms_ns_.size());
  for (std::uint64_t k = 0; k < kept; ++k) {
    const std::int64_t t = recent_alarms_ns_[(alarms_ - 1 - k) % recent_alarms_ns_.size()];
    if (t >= from_ns && t <= to_ns) return true;
  }
  return false;
}

void SlipStatistics::judge_pending(std::int64_t now_ns, const SlipTruthMonitor& truth, bool final) {
  std::size_t kept = 0;
  for (std::size_t i = 0; i < pending_count_; ++i) {
    const Pending p = pending_[i];
    const SlipEvent& e = truth.event(p.index);
    const std::int64_t deadline = e.onset_ns + s_to_ns(kDetectWithin_s);
    if (now_ns <= deadline && !final) {
      pending_[kept++] = p;
      continue;
    }
    ++events_;
    if (alarm_between(e.onset_ns - s_to_ns(kEarly_s), deadline)) ++detected_;
    ++events_by_push_[p.push_sign < 0.0 ? 1 : 0];
    max_angle_lost_rad_ = std::max(max_angle_lost_rad_, e.angle_lost_rad);
  }
  pending_count_ = kept;
}

void SlipStatistics::sample(std::int64_t now_ns, const SlipTruthMonitor* truth, double push_sign) {
  if (!truth) return;
  truth_ = truth;
  if (!started_) {
    // Only what happens while holding counts: events and slipping before the grasp are skipped.
    started_ = true;
    next_event_ = truth->event_count();
    start_time_s_ = truth->slipping_time_s();
    start_distance_mm_ = truth->distance_mm();
  }
  last_time_s_ = truth->slipping_time_s();
  last_distance_mm_ = truth->distance_mm();
  for (; next_event_ < truth->event_count(); ++next_event_) {
    if (pending_count_ < pending_.size()) pending_[pending_count_++] = {next_event_, push_sign};
  }
  judge_pending(now_ns, *truth, false);
}

void SlipStatistics::add_to(JsonObject& parent, double mu_hat, bool has_truth) const {
  // Events still inside their window at the end are judged with the alarms so far.
  SlipStatistics s = *this;
  if (truth_) s.judge_pending(0, *truth_, true);
  const bool t = has_truth && truth_;
  JsonObject slip;
  slip.add("alarms", alarms_)
      .add("mu_hat_final", mu_hat)
      .add("true_events", t ? static_cast<double>(s.events_) : NAN)
      .add("true_events_detected", t ? static_cast<double>(s.detected_) : NAN)
      .add("true_events_detected_fraction",
           t ? (s.events_ ? static_cast<double>(s.detected_) / static_cast<double>(s.events_) : 1.0) : NAN)
      .add("true_events_positive_push", t ? static_cast<double>(s.events_by_push_[0]) : NAN)
      .add("true_events_negative_push", t ? static_cast<double>(s.events_by_push_[1]) : NAN)
      .add("true_angle_lost_max_rad", t ? s.max_angle_lost_rad_ : NAN)
      .add("true_slipping_time_s", t ? last_time_s_ - start_time_s_ : NAN)
      .add("true_distance_mm", t ? last_distance_mm_ - start_distance_mm_ : NAN);
  parent.add("slip", slip);
}

}  // namespace telemanip::remote
