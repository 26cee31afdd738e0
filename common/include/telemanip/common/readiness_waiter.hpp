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

// A file descriptor, with ppoll(2). The wait ends kPrecisionGuardNs before the deadline so
// that the loop's own absolute sleep (clock_nanosleep) times the tick exactly, as without a
// socket; a datagram in that last sliver is read at the tick itself.
class FdReadinessWaiter final : public ReadinessWaiter {
 public:
  static constexpr std::int64_t kPrecisionGuardNs = 50'000;
  FdReadinessWaiter(int fd, const Clock& clock) : fd_(fd), clock_(clock) {}
  bool wait_readable_until(std::int64_t deadline_ns) override;

 private:
  int fd_;
  const Clock& clock_;
};

}  // namespace telemanip
