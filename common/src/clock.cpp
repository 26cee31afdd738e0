#include "telemanip/common/clock.hpp"

#include <cerrno>
#include <ctime>

namespace telemanip {

std::int64_t monotonic_now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

std::int64_t realtime_now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

std::int64_t MonotonicClock::now_ns() const {
  return monotonic_now_ns();
}

void MonotonicClock::sleep_until_ns(std::int64_t deadline_ns) {
  // A deadline already past (a loop that waited on its socket up to it) costs no syscall: on
  // this VM a syscall is a trip through the hypervisor.
  if (monotonic_now_ns() >= deadline_ns) return;
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / kNsPerSecond);
  ts.tv_nsec = static_cast<long>(deadline_ns % kNsPerSecond);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace telemanip
