#pragma once
// A fixed-rate loop on absolute deadlines (next += period; sleep_until(next)), the
// ros2_control way: wake-up lateness goes into a histogram, a tick that starts more than
// one period late counts as an overrun and the schedule is re-anchored instead of bursting
// to catch up.
#include <cstdint>

#include "telemanip/common/clock.hpp"
#include "telemanip/common/latency_histogram.hpp"
#include "telemanip/common/readiness_waiter.hpp"

namespace telemanip {

class FixedRateLoop {
 public:
  FixedRateLoop(Clock& clock, std::int64_t period_ns) : clock_(clock), period_ns_(period_ns) {}

  // Anchors the schedule: the first wait_next() returns one period from now.
  void start() { next_deadline_ns_ = clock_.now_ns() + period_ns_; }

  // Sleeps until the next deadline and returns the deadline [ns] the tick belongs to.
  std::int64_t wait_next();

  // The same, but while it waits it calls on_readable(now_ns) whenever `source` becomes
  // readable; on_readable returns false when this tick's receive budget is spent, and the
  // loop then stops listening until the next tick (a flood cannot keep it awake).
  template <typename OnReadable>
  std::int64_t wait_next(ReadinessWaiter& source, OnReadable&& on_readable) {
    while (source.wait_readable_until(next_deadline_ns_)) {
      ++readable_wakeups_;
      if (!on_readable(clock_.now_ns())) break;
    }
    return wait_next();
  }
  std::uint64_t readable_wakeups() const { return readable_wakeups_; }

  std::int64_t period_ns() const { return period_ns_; }
  const LatencyHistogram& lateness() const { return lateness_; }
  std::uint64_t overruns() const { return overruns_; }
  std::uint64_t ticks() const { return ticks_; }

 private:
  Clock& clock_;
  std::int64_t period_ns_;
  std::int64_t next_deadline_ns_ = 0;
  LatencyHistogram lateness_;
  std::uint64_t overruns_ = 0;
  std::uint64_t ticks_ = 0;
  std::uint64_t readable_wakeups_ = 0;
};

}  // namespace telemanip
