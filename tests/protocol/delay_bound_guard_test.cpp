// The delay bound at the receiver, on a fake clock: the two stations' clocks are offset and
// drift, only the bound's excess over the session's smallest delay is judged.
#include "telemanip/protocol/delay_bound_guard.hpp"

#include <cstdint>

#include <gtest/gtest.h>

#include "keyed_pair.hpp"

using telemanip::protocol::DelayBoundGuard;
using telemanip::protocol::testing::kMs;
using telemanip::protocol::testing::kS;

namespace {

// A peer whose clock reads receiver time + offset_ns, gaining ppm against it.
struct PeerClock {
  std::int64_t offset_ns;
  double ppm = 0.0;
  std::int64_t at(std::int64_t receiver_ns) const {
    return receiver_ns + offset_ns + static_cast<std::int64_t>(static_cast<double>(receiver_ns) * ppm * 1e-6);
  }
};
}  // namespace

TEST(DelayBoundGuard, ALateBurstIsRefusedAndTheStreamGoesOn) {
  DelayBoundGuard guard(0.65);
  const PeerClock peer{-123 * kS};  // unsynchronised clocks: only differences count
  std::int64_t t = 5 * kS;
  for (int i = 0; i < 1000; ++i, t += kMs) {
    const std::int64_t sent = peer.at(t - 200 * kMs);  // 0.2 s on the way
    ASSERT_TRUE(guard.accept(sent, t)) << i;
  }
  // Commands held back 3 s and delivered 20 s later.
  const std::int64_t held_from = t - 3 * kS;
  t += 20 * kS;
  for (int i = 0; i < 100; ++i) EXPECT_FALSE(guard.accept(peer.at(held_from + i * kMs), t + i * kMs)) << i;
  EXPECT_GT(guard.last_excess_ns(), 19 * kS);
  // The live stream resumes at its own delay.
  EXPECT_TRUE(guard.accept(peer.at(t + 200 * kMs - 200 * kMs), t + 200 * kMs));
}

TEST(DelayBoundGuard, ADelayThatGrowsToJustUnderTheBoundIsKept) {
  DelayBoundGuard guard(0.65);
  const PeerClock peer{7 * kS};
  int refused = 0;
  // 0.1 s, growing over 10 s to 0.1 + 0.95 x 0.65 s and staying there for a minute.
  for (std::int64_t t = 0; t < 70 * kS; t += kMs) {
    const double grow = std::min(static_cast<double>(t) / (10.0 * kS), 1.0);
    const auto delay = static_cast<std::int64_t>(100.0 * kMs + grow * 0.95 * 650.0 * kMs);
    if (!guard.accept(peer.at(t - delay), t)) ++refused;
  }
  EXPECT_EQ(refused, 0);
  EXPECT_GT(guard.largest_accepted_excess_ns(), 600 * kMs);
}

TEST(DelayBoundGuard, ClocksDriftingApartForAnHourRefuseNothing) {
  for (const double ppm : {100.0, -100.0}) {
    DelayBoundGuard guard(0.65);
    const PeerClock peer{-3 * kS, ppm};
    int refused = 0;
    // One datagram every 10 ms for an hour, the delay varying 0.2-0.65 s (the paper's channel).
    for (std::int64_t t = 0, i = 0; t < 3600 * kS; t += 10 * kMs, ++i) {
      const std::int64_t delay = 200 * kMs + (i * 7919 % 451) * kMs;
      if (!guard.accept(peer.at(t - delay), t)) ++refused;
    }
    EXPECT_EQ(refused, 0) << ppm << " ppm";
  }
}

TEST(DelayBoundGuard, OffPassesEverythingAndASendTimeThatOverflowsIsLate) {
  DelayBoundGuard off(0.0);
  EXPECT_TRUE(off.accept(0, 100 * kS));
  EXPECT_TRUE(off.accept(INT64_MIN, INT64_MAX));
  DelayBoundGuard on(0.65);
  EXPECT_TRUE(on.accept(0, kS));
  EXPECT_FALSE(on.accept(INT64_MIN, 2 * kS));
  EXPECT_TRUE(on.accept(kS, 2 * kS));
}

TEST(DelayBoundGuard, ANewSessionStartsItsOwnFloor) {
  DelayBoundGuard guard(0.65);
  EXPECT_TRUE(guard.accept(0, 100 * kMs));
  // The peer restarted with another clock: its first datagram looks 50 s late against the old floor.
  EXPECT_FALSE(guard.accept(-50 * kS, 200 * kMs));
  guard.restart();
  EXPECT_TRUE(guard.accept(-50 * kS, 300 * kMs));
  EXPECT_TRUE(guard.accept(-50 * kS + 100 * kMs, 400 * kMs));
}

TEST(DelayBoundGuard, TheRoundTripRaisesAFloorThatDriftLeftTooLow) {
  // The local's clock gains 1000 ppm on the remote's (five times the drift allowance): against
  // the floor alone the feedback looks later and later. Each feedback's round trip (its echo,
  // on the local's clock alone) bounds its delay, so the floor is raised and none is refused:
  // the excess stays below this delay plus the other direction's smallest (0.3 + 0.1 s).
  for (const bool with_round_trip : {true, false}) {
    DelayBoundGuard guard(0.65);
    const PeerClock remote{40 * kS, -1000.0};
    int refused = 0;
    for (std::int64_t t = 0, i = 0; t < 1800 * kS; t += 10 * kMs, ++i) {
      const std::int64_t down = 100 * kMs + (i * 7919 % 201) * kMs;  // 0.1-0.3 s each way
      const std::int64_t up = 100 * kMs + (i * 104729 % 201) * kMs;
      const std::int64_t rtt = with_round_trip ? up + down : -1;
      if (!guard.accept(remote.at(t - down), t, rtt)) ++refused;
    }
    if (with_round_trip) {
      EXPECT_EQ(refused, 0);
      EXPECT_GT(guard.floor_rebased(), 0u);
    } else {
      EXPECT_GT(refused, 1000);  // the check is what keeps them
    }
  }
}

TEST(DelayBoundGuard, AFeedbackReallyHeldBackIsStillRefusedWithItsRoundTrip) {
  DelayBoundGuard guard(0.65);
  const PeerClock remote{-9 * kS};
  std::int64_t t = 0;
  for (; t < 10 * kS; t += 10 * kMs) ASSERT_TRUE(guard.accept(remote.at(t - 100 * kMs), t, 200 * kMs));
  // Feedback held back 5 s: it echoes a command of 5 s before, so its round trip is >= 5 s.
  const std::int64_t sent = t - 5 * kS;
  EXPECT_FALSE(guard.accept(remote.at(sent), t, (t - sent) + 100 * kMs));
  EXPECT_EQ(guard.floor_rebased(), 0u);
}
