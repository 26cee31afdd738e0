#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "telemanip/common/clock.hpp"
#include "telemanip/common/config_error.hpp"
#include "telemanip/common/endpoint.hpp"
#include "telemanip/common/fixed_rate_loop.hpp"
#include "telemanip/common/json_writer.hpp"
#include "telemanip/common/latency_histogram.hpp"
#include "telemanip/common/periodic_trigger.hpp"
#include "telemanip/common/readiness_waiter.hpp"
#include "telemanip/common/realtime.hpp"

using namespace telemanip;

TEST(LatencyHistogram, Percentiles) {
  LatencyHistogram h;
  for (int i = 1; i <= 1000; ++i) h.record(i * 1000);  // 1..1000 us
  EXPECT_EQ(h.count(), 1000u);
  EXPECT_EQ(h.percentile_ns(0.5), 500'000 + 1000);  // upper edge of the 500 us bin
  EXPECT_EQ(h.percentile_ns(0.99), 990'000 + 1000);
  EXPECT_EQ(h.max_ns(), 1'000'000);
  h.record(50'000'000);  // beyond the last bin: max still exact
  EXPECT_EQ(h.max_ns(), 50'000'000);
  EXPECT_EQ(h.percentile_ns(1.0), 50'000'000);
}

TEST(FixedRateLoop, TicksOnAbsoluteDeadlinesAndCountsOverruns) {
  FakeClock clock(1'000);
  FixedRateLoop loop(clock, kNsPerMs);
  loop.start();
  clock.set_sleep_lateness_ns(30'000);  // every wake-up 30 us late
  EXPECT_EQ(loop.wait_next(), 1'000 + kNsPerMs);
  EXPECT_EQ(loop.wait_next(), 1'000 + 2 * kNsPerMs);  // no drift from the lateness
  clock.advance_ns(5 * kNsPerMs);                     // a 5 ms stall inside a step
  const auto t = loop.wait_next();
  EXPECT_EQ(t, 1'000 + 3 * kNsPerMs);
  EXPECT_EQ(loop.overruns(), 1u);
  // Re-anchored: the next tick is one period after the late wake-up, not a burst.
  const std::int64_t woke_after_stall_ns = clock.now_ns();
  EXPECT_EQ(loop.wait_next(), woke_after_stall_ns + kNsPerMs);
  EXPECT_EQ(loop.lateness().count(), 4u);
  EXPECT_GE(loop.lateness().max_ns(), 4 * kNsPerMs);
}

TEST(Endpoint, ParsesAndRejects) {
  const auto e = parse_endpoint("127.0.0.1:47001");
  EXPECT_EQ(e.address, "127.0.0.1");
  EXPECT_EQ(e.port, 47001);
  EXPECT_EQ(parse_endpoint("[::1]:5").address, "::1");
  for (const char* bad : {"127.0.0.1", "127.0.0.1:", ":80", "h:70000", "h:0", "h:12x"}) {
    EXPECT_THROW(parse_endpoint(bad), ConfigError) << bad;
  }
  EXPECT_NO_THROW(parse_endpoint("h:0", true));
}

TEST(JsonObject, RendersNestedAndEscapes) {
  JsonObject inner;
  inner.add("p99_us", 12.5);
  JsonObject o;
  o.add("name", "a\"b").add("n", 3).add("ok", true).add("nan", std::nan("")).add("lat", inner);
  EXPECT_EQ(o.str(),
            "{\n  \"name\": \"a\\\"b\",\n  \"n\": 3,\n  \"ok\": true,\n  \"nan\": null,\n"
            "  \"lat\": {\n    \"p99_us\": 12.5\n  }\n}");
}

TEST(Clock, SecondsToNanosecondsSaturatesInsteadOfOverflowing) {
  EXPECT_EQ(telemanip::s_to_ns(1.5), 1'500'000'000);
  EXPECT_EQ(telemanip::s_to_ns(1e300), INT64_MAX);
  EXPECT_EQ(telemanip::s_to_ns(-1e300), INT64_MIN);
  EXPECT_EQ(telemanip::s_to_ns(std::numeric_limits<double>::infinity()), INT64_MAX);
  EXPECT_EQ(telemanip::s_to_ns(std::numeric_limits<double>::quiet_NaN()), 0);
  std::int64_t d = 0;
  EXPECT_FALSE(telemanip::checked_sub_ns(INT64_MAX, -1, d));
  EXPECT_FALSE(telemanip::checked_sub_ns(INT64_MIN, 1, d));
  EXPECT_TRUE(telemanip::checked_sub_ns(10, 3, d));
  EXPECT_EQ(d, 7);
}

namespace {
// Readable at scripted times on a FakeClock: wait_readable_until jumps the clock to the next
// event when it comes before the deadline.
class ScriptedWaiter final : public telemanip::ReadinessWaiter {
 public:
  ScriptedWaiter(telemanip::FakeClock& clock, std::vector<std::int64_t> events_ns)
      : clock_(clock), events_(std::move(events_ns)) {}
  bool wait_readable_until(std::int64_t deadline_ns) override {
    if (next_ < events_.size() && events_[next_] < deadline_ns) {
      clock_.set_ns(std::max(clock_.now_ns(), events_[next_++]));
      return true;
    }
    return false;
  }

 private:
  telemanip::FakeClock& clock_;
  std::vector<std::int64_t> events_;
  std::size_t next_ = 0;
};
}  // namespace

TEST(FixedRateLoop, WakesOnItsSourceBetweenTicksAndStillTicksOnTime) {
  using namespace telemanip;
  FakeClock clock(0);
  FixedRateLoop loop(clock, kNsPerMs);
  ScriptedWaiter source(clock, {300'000, 600'000, 1'400'000});
  std::vector<std::int64_t> seen;
  loop.start();
  auto on_readable = [&](std::int64_t now) {
    seen.push_back(now);
    return true;
  };
  EXPECT_EQ(loop.wait_next(source, on_readable), kNsPerMs);
  EXPECT_EQ(seen, (std::vector<std::int64_t>{300'000, 600'000}));  // handled when they arrived
  EXPECT_EQ(clock.now_ns(), kNsPerMs);                             // and the tick is on time
  EXPECT_EQ(loop.wait_next(source, on_readable), 2 * kNsPerMs);
  EXPECT_EQ(seen.back(), 1'400'000);
  EXPECT_EQ(loop.overruns(), 0u);
  EXPECT_EQ(loop.lateness().max_ns(), 0);
  EXPECT_EQ(loop.readable_wakeups(), 3u);
}

TEST(FixedRateLoop, StopsListeningForTheRestOfATickWhenTheBudgetIsSpent) {
  using namespace telemanip;
  FakeClock clock(0);
  FixedRateLoop loop(clock, kNsPerMs);
  ScriptedWaiter source(clock, {100'000, 200'000, 300'000});
  int calls = 0;
  loop.start();
  EXPECT_EQ(loop.wait_next(source, [&](std::int64_t) { return ++calls < 1; }), kNsPerMs);
  EXPECT_EQ(calls, 1) << "a spent budget must end the listening for this tick";
  EXPECT_EQ(clock.now_ns(), kNsPerMs);
}

TEST(FdReadinessWaiter, ReturnsAtOnceWhenReadableAndAtTheDeadlineWhenNot) {
  using namespace telemanip;
  int fds[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_DGRAM, 0, fds), 0);
  MonotonicClock clock;
  FdReadinessWaiter waiter(fds[0], clock);
  const std::int64_t deadline = clock.now_ns() + 3 * kNsPerMs;
  EXPECT_FALSE(waiter.wait_readable_until(deadline));
  EXPECT_GE(clock.now_ns(), deadline) << "the wait must not end before the deadline";
  const char byte = 1;
  ASSERT_EQ(::write(fds[1], &byte, 1), 1);
  EXPECT_TRUE(waiter.wait_readable_until(clock.now_ns() + kNsPerSecond));
  ::close(fds[0]);
  ::close(fds[1]);
}

TEST(PeriodicTrigger, CatchUpKeepsTheCountAndReanchorRestartsTheGrid) {
  PeriodicTrigger control(10, PeriodicTrigger::AfterStall::kCatchUp), rows(10, PeriodicTrigger::AfterStall::kReanchor);
  control.start(0);
  rows.start(0);
  int control_runs = 0, row_runs = 0;
  for (std::int64_t t = 0; t < 100; ++t) {  // on time: 10 slots in 100 ns
    control_runs += control.due(t);
    row_runs += rows.due(t);
  }
  EXPECT_EQ(control_runs, 10);
  EXPECT_EQ(row_runs, 10);
  // A 45 ns stall: the control schedule runs its missed slots on the next ticks, the row
  // schedule skips them and restarts from the tick after the stall.
  control_runs = row_runs = 0;
  for (std::int64_t t = 145; t < 150; ++t) {
    control_runs += control.due(t);
    row_runs += rows.due(t);
  }
  EXPECT_EQ(control_runs, 5);  // slots 100..140
  EXPECT_EQ(row_runs, 1);
  EXPECT_EQ(rows.next_ns(), 155);
}

TEST(LoopThread, AFairSliceKeepsTheThreadsNice) {
  using namespace telemanip;
  // In a thread of its own: nice and the slice are per thread on Linux.
  bool supported = true;
  int nice_after = 0;
  std::thread t([&] {
    setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), 5);
    supported = request_fair_slice(kLoopFairSliceNs);
    nice_after = getpriority(PRIO_PROCESS, static_cast<id_t>(gettid()));
  });
  t.join();
  if (!supported) GTEST_SKIP() << "this kernel takes no custom fair slice (Linux < 6.12)";
  EXPECT_EQ(nice_after, 5) << "sched_setattr must keep the thread's nice";
}
