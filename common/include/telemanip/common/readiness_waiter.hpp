#pragma once
// What a station's loop waits on besides its next deadline: its socket. A datagram that
// arrives between two ticks is then verified and timestamped when it arrives, not at the next
// tick; its value is used at the next control step, so the control rates do not change.
#include <cstdint>

#include "telemanip/common/clock.hpp"

namespace telemanip {

class ReadinessWaiter {
 public:
  virtual ~ReadinessWaiter() = default;
  // Blocks until the source is readable (true) or until deadline_ns on the loop's clock
  // passes (false). Never throws.
  virtual bool wait_readable_until(std::int64_t deadline_ns) = 0;
};

// A file descriptor, with ppoll(2) up to the deadline itself: the timeout is counted from
// just before the call, so the wait never ends early, and the tick then needs no second sleep
// (one wake-up and one syscall per tick). It ends late by the calling thread's timer slack:
// the loop sets it to 1 ns (set_precise_timer_slack), not Linux's 50 us default.
class FdReadinessWaiter final : public ReadinessWaiter {
 public:
  FdReadinessWaiter(int fd, const Clock& clock) : fd_(fd), clock_(clock) {}
  bool wait_readable_until(std::int64_t deadline_ns) override;

 private:
  int fd_;
  const Clock& clock_;
};

}  // namespace telemanip
