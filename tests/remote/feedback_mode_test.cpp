// --feedback on-command: a fresh command is answered at the next servo tick, so the feedback
// the operator's station holds is at most a tick old instead of up to Delta_r3; the periodic
// schedule still runs underneath (feedback never stops when commands do).
#include <gtest/gtest.h>

#include "remote_harness.hpp"

using namespace telemanip;

namespace {
struct Measured {
  std::uint64_t feedback_sent = 0;
  double max_age_ms = 0.0;  // how old the newest feedback held by the local side gets
};

Measured run_with(bool on_command, std::int64_t command_period_ms, bool commands_stop_halfway) {
  remote::RemoteStationConfig cfg;
  cfg.feedback_on_command = on_command;
  test::RemoteHarness h("box40", cfg);
  EXPECT_TRUE(h.acquire(10.0));
  h.command_period_ms = command_period_ms;
  const double t0 = h.now_s();
  const std::uint64_t sent_before = h.remote_link().counters().sent;
  Measured m;
  for (double t = t0; t < t0 + 1.0; t += 0.001) {
    const bool commanding = !commands_stop_halfway || t < t0 + 0.5;
    h.run_until(t, [&](double) { return commanding ? 0.0 : NAN; });
    const auto& rx = h.local_link().receiver();
    if (commanding && rx.has_message() && t > t0 + 0.1) {
      const double age_ms = 1e3 * (h.now_s() - 1e-9 * static_cast<double>(rx.newest().header.send_time_ns));
      m.max_age_ms = std::max(m.max_age_ms, age_ms);
    }
  }
  m.feedback_sent = h.remote_link().counters().sent - sent_before;
  return m;
}
}  // namespace

TEST(FeedbackMode, PeriodicSendsEveryDeltaR3WhateverTheCommandRate) {
  const auto m = run_with(false, 1, false);
  EXPECT_NEAR(static_cast<double>(m.feedback_sent), 100.0, 2.0);  // Delta_r3 = 10 ms
  EXPECT_GT(m.max_age_ms, 8.0);  // the newest feedback ages up to Delta_r3 between answers
}

TEST(FeedbackMode, OnCommandAnswersEveryFreshCommandAtTheNextTick) {
  const auto m = run_with(true, 1, false);
  EXPECT_NEAR(static_cast<double>(m.feedback_sent), 1000.0, 10.0);  // one per 1 kHz command
  EXPECT_LE(m.max_age_ms, 2.0 + 1e-6);                              // a tick for the answer, a tick for the loop
  const auto slow = run_with(true, 10, false);                      // commands at 100 Hz: one answer each, no more
  EXPECT_NEAR(static_cast<double>(slow.feedback_sent), 100.0, 3.0);
}

TEST(FeedbackMode, OnCommandKeepsThePeriodicFeedbackWhenCommandsStop) {
  const auto m = run_with(true, 1, true);  // 500 commands in the first half, none after
  EXPECT_NEAR(static_cast<double>(m.feedback_sent), 500.0 + 50.0, 10.0);
}
