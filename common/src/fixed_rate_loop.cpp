#include "telemanip/common/fixed_rate_loop.hpp"

namespace telemanip {

std::int64_t FixedRateLoop::wait_next() {
  clock_.sleep_until_ns(next_deadline_ns_);
  const std::int64_t woke_ns = clock_.now_ns();
  const std::int64_t tick_ns = next_deadline_ns_;
  const std::int64_t late_ns = woke_ns - tick_ns;
  lateness_.record(late_ns);
  ++ticks_;
  if (late_ns > period_ns_) {
    // Missed at least one whole period: skip the missed ticks rather than run them back to back.
    ++overruns_;
    next_deadline_ns_ = woke_ns + period_ns_;
  } else {
    next_deadline_ns_ += period_ns_;
  }
  return tick_ns;
}

}  // namespace telemanip
