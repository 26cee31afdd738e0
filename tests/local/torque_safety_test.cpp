// The safety limits that hold whatever the controller asks: slew, speed fade, released handle.
// The released-handle cases run the simulated PHANTOM joint (its rotor and operator).
#include <cmath>

#include <gtest/gtest.h>

#include "telemanip/devices/phantom/phantom_config.hpp"
#include "telemanip/local/torque_safety.hpp"
#include "telemanip/sim/simulated_haptic_device.hpp"

using telemanip::local::TorqueSafety;
using telemanip::local::TorqueSafetyLimits;
using telemanip::sim::OperatorProfile;
using telemanip::sim::SimulatedHapticDevice;

namespace {
// The limits the PHANTOM adapter ships with (devices/phantom).
TorqueSafetyLimits phantom_limits() {
  return telemanip::devices::PhantomConfig{}.safety;
}
}  // namespace

TEST(TorqueSafety, OffLimitsPassTheTorqueThrough) {
  TorqueSafety s({}, 0.001);
  EXPECT_EQ(s.shape(0.0, 1.5), 1.5);
  EXPECT_EQ(s.shape(0.1, -1.5), -1.5);
  EXPECT_FALSE(s.take_released());
}

TEST(TorqueSafety, TheSlewLimitBoundsEveryStep) {
  TorqueSafety s(phantom_limits(), 0.001);
  double last = 0.0;
  for (int i = 0; i < 30; ++i) {
    const double tau = s.shape(0.0, i < 15 ? 1.5 : -1.5);
    EXPECT_LE(std::abs(tau - last), 0.08 + 1e-12);
    last = tau;
  }
  EXPECT_GT(s.slew_limited_ticks(), 20u);
}

TEST(TorqueSafety, TheTorqueFadesWithJointSpeed) {
  TorqueSafetyLimits l = phantom_limits();
  l.torque_rate_nm_per_s = 0.0;
  TorqueSafety s(l, 0.001);
  double q = 0.0, tau = 0.0;
  for (int i = 0; i < 20; ++i) tau = s.shape(q += 0.003, 1.0);  // 3 rad/s: below the fade
  EXPECT_DOUBLE_EQ(tau, 1.0);
  for (int i = 0; i < 20; ++i) tau = s.shape(q += 0.005, 1.0);  // 5 rad/s: halfway
  EXPECT_NEAR(tau, 0.5, 1e-6);
  for (int i = 0; i < 20; ++i) tau = s.shape(q += 0.007, 1.0);  // 7 rad/s: none
  EXPECT_EQ(tau, 0.0);
}

// The operator moves the joint into a wall (a spring from q = 0.2 rad) and keeps pushing; the
// wall's torque pushes back. release_at: the tick the operator lets go (-1: never).
struct WallRun {
  int released_seen_at = -1;  // the tick the detector saw it
  double torque_after_50ms = NAN;
};
WallRun push_into_wall(int release_at, int ticks) {
  SimulatedHapticDevice device(OperatorProfile::from_points("push", {{0.0, 0.0}, {1.0, 0.3}, {30.0, 0.3}}), 0.4);
  device.configure(0.001);
  device.activate();
  TorqueSafety s(phantom_limits(), 0.001);
  WallRun run;
  double fade = 1.0;  // what the station's latch does once told: a 20 ms fade
  for (int i = 0; i < ticks; ++i) {
    if (i == release_at) device.set_handle_released(true);
    double q = 0.0;
    device.read(q);
    const double wall = q > 0.2 ? -5.0 * (q - 0.2) : 0.0;
    if (run.released_seen_at >= 0) fade = std::max(0.0, fade - 0.05);
    const double tau = s.shape(q, fade * wall);
    device.write(tau);
    device.step();
    if (s.take_released() && run.released_seen_at < 0) run.released_seen_at = i;
    if (release_at >= 0 && i == release_at + 50) run.torque_after_50ms = tau;
  }
  return run;
}

TEST(TorqueSafety, AHandleHeldAgainstAWallIsNotReleased) {
  EXPECT_EQ(push_into_wall(-1, 8000).released_seen_at, -1);
}

TEST(TorqueSafety, AHandleLetGoAtAWallIsSeenAndItsTorqueFadesWithin50ms) {
  const WallRun run = push_into_wall(3000, 3200);
  ASSERT_GE(run.released_seen_at, 3000) << "no false alarm before the release";
  EXPECT_LE(run.released_seen_at - 3000, 25) << "ms to notice";
  EXPECT_LT(std::abs(run.torque_after_50ms), 0.1 * 1.22);  // below 10 % of the wall's hold
}
