// The device fault latch: off at once or faded, off until a re-arm, then a ramp.
#include <gtest/gtest.h>

#include "telemanip/common/clock.hpp"
#include "telemanip/local/fault_latch.hpp"

using telemanip::kNsPerMs;
using telemanip::local::FaultLatch;

TEST(FaultLatch, ArmedAtStartWithFullGain) {
  FaultLatch latch(1.0, 0.02);
  EXPECT_FALSE(latch.latched());
  EXPECT_EQ(latch.gain(0), 1.0);
  EXPECT_EQ(latch.reason(), nullptr);
}

TEST(FaultLatch, ADeviceErrorTakesTheGainToZeroAtOnceAndKeepsItThere) {
  FaultLatch latch(1.0, 0.02);
  latch.trip_now("HD_DEVICE_FAULT", 5 * kNsPerMs);
  EXPECT_TRUE(latch.latched());
  EXPECT_EQ(latch.gain(5 * kNsPerMs), 0.0);
  EXPECT_EQ(latch.gain(60'000 * kNsPerMs), 0.0);  // a minute later: still off
  EXPECT_STREQ(latch.reason(), "HD_DEVICE_FAULT");
  latch.trip_now("a later one", 6 * kNsPerMs);
  EXPECT_STREQ(latch.reason(), "HD_DEVICE_FAULT");  // the first reason stands
  EXPECT_EQ(latch.off_ns(1005 * kNsPerMs), 1000 * kNsPerMs);
}

TEST(FaultLatch, AReleasedHandleFadesLinearlyFromWhereItIs) {
  FaultLatch latch(1.0, 0.02);
  latch.trip_fading("released", 0);
  EXPECT_DOUBLE_EQ(latch.gain(0), 1.0);
  EXPECT_NEAR(latch.gain(10 * kNsPerMs), 0.5, 1e-12);
  EXPECT_EQ(latch.gain(20 * kNsPerMs), 0.0);
  EXPECT_EQ(latch.gain(500 * kNsPerMs), 0.0);
}

TEST(FaultLatch, ARearmRampsTheGainUpOverTheRampTime) {
  FaultLatch latch(1.0, 0.02);
  latch.trip_now("x", 0);
  latch.rearm(100 * kNsPerMs);
  EXPECT_FALSE(latch.latched());
  EXPECT_EQ(latch.gain(100 * kNsPerMs), 0.0);
  EXPECT_NEAR(latch.gain(350 * kNsPerMs), 0.25, 1e-12);
  EXPECT_NEAR(latch.gain(1099 * kNsPerMs), 0.999, 1e-12);
  EXPECT_EQ(latch.gain(1100 * kNsPerMs), 1.0);
  // A trip during the ramp fades from the ramp's gain, not from 1.
  latch.trip_fading("released", 600 * kNsPerMs);
  EXPECT_NEAR(latch.gain(600 * kNsPerMs), 0.5, 1e-12);
  EXPECT_NEAR(latch.gain(610 * kNsPerMs), 0.25, 1e-12);
}
