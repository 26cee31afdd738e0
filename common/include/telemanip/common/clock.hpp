#pragma once
// Time sources. Every timed component takes a Clock& so tests drive it with FakeClock
// instead of sleeping; the binaries use MonotonicClock (CLOCK_MONOTONIC, shared by all
// processes on one host, which is what makes one-way delay measurable on one machine).
#include <cstdint>

namespace telemanip {

constexpr std::int64_t kNsPerSecond = 1'000'000'000;
constexpr std::int64_t kNsPerMs = 1'000'000;
constexpr std::int64_t kNsPerUs = 1'000;

inline double ns_to_s(std::int64_t ns) {
  return static_cast<double>(ns) * 1e-9;
}
// Saturates at the int64 range (a huge or infinite duration must not overflow); NaN -> 0.
inline std::int64_t s_to_ns(double s) {
  const double ns = s * 1e9;
  if (!(ns == ns)) return 0;
  if (ns >= 9.2e18) return INT64_MAX;
  if (ns <= -9.2e18) return INT64_MIN;
  return static_cast<std::int64_t>(ns);
}
// out = a - b; false where that would overflow (for times that come off the network).
inline bool checked_sub_ns(std::int64_t a, std::int64_t b, std::int64_t& out) {
  return !__builtin_sub_overflow(a, b, &out);
}

class Clock {
 public:
  virtual ~Clock() = default;
  // Current time [ns] on this clock's epoch.
  virtual std::int64_t now_ns() const = 0;
  // Blocks until now_ns() >= deadline_ns (absolute deadline, so no drift accumulates).
  virtual void sleep_until_ns(std::int64_t deadline_ns) = 0;
};

class MonotonicClock final : public Clock {
 public:
  std::int64_t now_ns() const override;
  void sleep_until_ns(std::int64_t deadline_ns) override;
};

// Virtual time: sleeping jumps the clock forward to the deadline.
class FakeClock final : public Clock {
 public:
  explicit FakeClock(std::int64_t start_ns = 0) : now_ns_(start_ns) {}
  std::int64_t now_ns() const override { return now_ns_; }
  void sleep_until_ns(std::int64_t deadline_ns) override {
    if (deadline_ns > now_ns_) now_ns_ = deadline_ns + sleep_lateness_ns_;
  }
  void advance_ns(std::int64_t dt_ns) { now_ns_ += dt_ns; }
  void set_ns(std::int64_t t_ns) { now_ns_ = t_ns; }
  // Lets a test inject wake-up lateness into every sleep.
  void set_sleep_lateness_ns(std::int64_t lateness_ns) { sleep_lateness_ns_ = lateness_ns; }

 private:
  std::int64_t now_ns_;
  std::int64_t sleep_lateness_ns_ = 0;
};

// CLOCK_MONOTONIC now [ns], for code that needs no injection (log stamps).
std::int64_t monotonic_now_ns();
// CLOCK_REALTIME [ns since 1970]: what a browser's clock compares with (the console's stamps).
std::int64_t realtime_now_ns();

}  // namespace telemanip
