#include "telemanip/common/readiness_waiter.hpp"

#include <poll.h>

#include <ctime>

namespace telemanip {

bool FdReadinessWaiter::wait_readable_until(std::int64_t deadline_ns) {
  const std::int64_t wait_ns = deadline_ns - clock_.now_ns();
  if (wait_ns <= 0) return false;
  pollfd pfd{fd_, POLLIN, 0};
  const timespec timeout{static_cast<time_t>(wait_ns / kNsPerSecond), static_cast<long>(wait_ns % kNsPerSecond)};
  // EINTR (a signal) or a timeout both end the wait: the loop sleeps out the tick and checks
  // its stop flag there.
  return ::ppoll(&pfd, 1, &timeout, nullptr) > 0 && (pfd.revents & (POLLIN | POLLERR)) != 0;
}

}  // namespace telemanip
