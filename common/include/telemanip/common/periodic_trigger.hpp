#pragma once
// The schedule of a multi-rate part of a tick (the Checker's Delta_r2, the channel's Delta_r3,
// the CSV rows): due() is true on the ticks where the part runs, on a fixed grid of period_ns.
// After a stall longer than a period, kCatchUp runs the missed slots on the next ticks (the
// control schedule keeps its count), kReanchor skips them and restarts the grid from now
// (telemetry rows).
#include <cstdint>

namespace telemanip {

class PeriodicTrigger {
 public:
  enum class AfterStall { kCatchUp, kReanchor };

  PeriodicTrigger(std::int64_t period_ns, AfterStall after_stall, std::int64_t first_ns = 0)
      : period_ns_(period_ns), after_stall_(after_stall), next_ns_(first_ns) {}

  // Puts the next slot at now_ns (the first tick of a run).
  void start(std::int64_t now_ns) { next_ns_ = now_ns; }
  // True when a slot is due at now_ns; the schedule moves to the next slot.
  bool due(std::int64_t now_ns) {
    if (now_ns < next_ns_) return false;
    const bool stalled = now_ns - next_ns_ > period_ns_;
    next_ns_ = after_stall_ == AfterStall::kReanchor && stalled ? now_ns + period_ns_ : next_ns_ + period_ns_;
    return true;
  }
  std::int64_t next_ns() const { return next_ns_; }

 private:
  std::int64_t period_ns_;
  AfterStall after_stall_;
  std::int64_t next_ns_;
};

}  // namespace telemanip
