// The remote half of each scheme in front of the Checker (RemotePort).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "telemanip/remote/remote_port.hpp"

using namespace telemanip;
using namespace telemanip::remote;
using protocol::CommandMsg;
using protocol::PortKind;

namespace {
constexpr double kPeriod = 0.05;  // Delta_r2 [s]

CommandMsg command(PortKind kind, double gamma_l, double value, std::int64_t send_ns) {
  CommandMsg c;
  c.header.send_time_ns = send_ns;
  c.gamma_l_rad = gamma_l;
  c.port_value = value;
  c.port = kind;
  return c;
}
}  // namespace

TEST(RemotePort, APositionCommandIsTheTargetItself) {
  RemotePort port({});
  port.take(command(PortKind::kPosition, 0.3, 0.0, 0), 650'000'000);
  EXPECT_EQ(port.target(0.1, kPeriod, false), 0.3);
  EXPECT_EQ(port.feedback_value(), 0.0);
}

TEST(RemotePort, AWaveMovesTheTargetAtTheOperatorsRateWhenTheCheckerKeepsUp) {
  protocol::SchemePortParams p;
  p.wave_drift_gain_per_s = 0.0;  // the bare transform (the correction has its own test)
  RemotePort port(p);
  // The Checker reaches each target by the next iteration (gamma^r = the last target). The
  // implicit step x' = x + dt (sqrt(2b) u - K (x' - gamma^r)) / b then moves the target by
  // dt sqrt(2b) u / (b + dt K) per iteration, and the spring holds F = K times that step.
  const double b = p.wave_b_nms_per_rad, k = p.port_k_nm_per_rad;
  const double u = 0.3;
  port.take(command(PortKind::kWave, 0.0, u, 0), 650'000'000);
  double target = 0.0;
  for (int i = 0; i < 20; ++i) target = port.target(target, kPeriod, false);
  const double step = kPeriod * std::sqrt(2.0 * b) * u / (b + kPeriod * k);
  EXPECT_NEAR(target, 20 * step, 1e-12);
  // The wave back: u minus the slave force's share.
  EXPECT_NEAR(port.feedback_value(), u - std::sqrt(2.0 / b) * k * step, 1e-12);
  // The watchdog fired: no wave, the target stays.
  const double held = port.target(target, kPeriod, true);
  EXPECT_NEAR(port.target(held, kPeriod, true), held, 1e-12);
}

TEST(RemotePort, AWaveAgainstAFrozenCheckerReportsTheForceBack) {
  const protocol::SchemePortParams p;
  RemotePort port(p);
  port.take(command(PortKind::kWave, 0.0, 0.5, 0), 650'000'000);
  for (int i = 0; i < 40; ++i) port.target(0.0, kPeriod, false);  // gamma^r stays at 0: a wall
  // v = u - sqrt(2/b) F^r with F^r = K x_d > 0: less comes back than went out.
  EXPECT_LT(port.feedback_value(), 0.5);
  EXPECT_GT(port.summary().str().find("\"final_target_minus_gamma_l_rad\""), 0u);
}

TEST(RemotePort, TdpaHoldsTheTargetShortWithoutEnergyAndLetsItGoWhenEnergyArrives) {
  const protocol::SchemePortParams p;
  RemotePort port(p);
  port.take(command(PortKind::kEnergy, 0.2, 0.0, 0), 650'000'000);  // no energy in yet
  EXPECT_EQ(port.target(0.0, kPeriod, false), 0.0);
  // Energy for a step K x^2 of 0.1 rad but not 0.2: the target moves part of the way.
  const double e = p.port_k_nm_per_rad * 0.2 * 0.1;
  port.take(command(PortKind::kEnergy, 0.2, e, 10'000'000), 660'000'000);
  EXPECT_NEAR(port.target(0.0, kPeriod, false), 0.1, 1e-12);
  // Plenty: the whole way.
  port.take(command(PortKind::kEnergy, 0.2, 10.0, 20'000'000), 670'000'000);
  EXPECT_NEAR(port.target(0.0, kPeriod, false), 0.2, 1e-12);
  // The Checker turned against the force (a step away from the target): energy in.
  port.target(0.0, kPeriod, false);
  port.moved(-0.01);
  EXPECT_GT(port.feedback_value(), 0.0);
}

TEST(RemotePort, TdpaAtAWallSpendsNothingOnTheEstimatesChatterAndCanAlwaysGoBack) {
  // Issue #30: at a wall the force K (gamma^l - gamma^r) is large, and gamma^r (eq. 15) still
  // moves with the grip's steps and the contacts rocking. Counted as flow, each wobble was
  // energy in and out; the outs drained the budget until the target could not move back.
  const protocol::SchemePortParams p;
  RemotePort port(p);
  const double budget = p.port_k_nm_per_rad * 0.2 * 0.2;  // one whole step of 0.2 rad
  port.take(command(PortKind::kEnergy, 0.2, budget, 0), 650'000'000);
  for (int i = 0; i < 400; ++i) {
    port.target(i % 2 == 0 ? 0.0 : 0.011, kPeriod, false);  // refused: the Checker applies nothing
    port.moved(0.0);
  }
  // The operator comes back to -0.2: the way back still has the whole budget.
  port.take(command(PortKind::kEnergy, -0.2, budget, 10'000'000), 660'000'000);
  EXPECT_NEAR(port.target(0.0, kPeriod, false), -0.2, 1e-12);
}

TEST(RemotePort, AWavePositionCorrectionBringsADriftedTargetBackToGammaL) {
  protocol::SchemePortParams p;
  p.wave_drift_gain_per_s = 2.0;
  RemotePort port(p);
  // The waves were lost on the way (f < 1, losses): no rate comes in, gamma^l is 0.1 rad.
  port.take(command(PortKind::kWave, 0.1, 0.0, 0), 650'000'000);
  double target = port.target(0.1, kPeriod, false);  // starts at gamma^l, where gamma^r is
  ASSERT_NEAR(target, 0.1, 1e-12);
  // The operator moved to 0.3 while no rate arrived: only the correction moves the target,
  // and the Checker follows it; 5 s at lambda 2/s is 10 time constants.
  port.take(command(PortKind::kWave, 0.3, 0.0, 10'000'000), 660'000'000);
  for (int i = 0; i < 100; ++i) target = port.target(target, kPeriod, false);
  EXPECT_NEAR(target, 0.3, 1e-3);
  // Without the correction the same target would have stayed where the rates left it.
  p.wave_drift_gain_per_s = 0.0;
  RemotePort bare(p);
  bare.take(command(PortKind::kWave, 0.1, 0.0, 0), 650'000'000);
  double bare_target = bare.target(0.1, kPeriod, false);
  bare.take(command(PortKind::kWave, 0.3, 0.0, 10'000'000), 660'000'000);
  for (int i = 0; i < 100; ++i) bare_target = bare.target(bare_target, kPeriod, false);
  EXPECT_NEAR(bare_target, 0.1, 1e-3);
  // Stale commands: their gamma^l is old, so no correction toward it.
  port.take(command(PortKind::kWave, 0.5, 0.0, 20'000'000), 670'000'000);
  EXPECT_NEAR(port.target(target, kPeriod, true), target, 1e-12);
}

TEST(RemotePort, ARestartedTdpaSenderStartsTheBudgetAgain) {
  const protocol::SchemePortParams p;
  RemotePort port(p);
  port.take(command(PortKind::kEnergy, 0.2, 10.0, 0), 650'000'000);
  EXPECT_NEAR(port.target(0.0, kPeriod, false), 0.2, 1e-12);
  port.moved(0.2);  // the Checker got there: energy out counted
  // The local station restarted: its energy count starts from (nearly) 0 again. Without the
  // reset, the remote's earlier output would exceed it and hold every step short for good.
  const double e = p.port_k_nm_per_rad * 0.1 * 0.1;
  port.take(command(PortKind::kEnergy, 0.3, e, 0), 700'000'000);
  EXPECT_NEAR(port.target(0.2, kPeriod, false), 0.3, 1e-12);
}

TEST(RemotePort, WhatAWaveIntegratedAgainstAWallDoesNotOutliveTheEpisode) {
  // Issue #30: while the Checker refuses (gamma^r frozen), the slave keeps integrating the
  // operator's rates into x_d. Once the operator is back (gamma^l = 0, no rate) and the Checker
  // follows again, the correction must bring the target back to gamma^l; the bare transform
  // keeps what it integrated.
  auto after_episode = [](double lambda) {
    protocol::SchemePortParams p;
    p.wave_drift_gain_per_s = lambda;
    RemotePort port(p);
    port.take(command(PortKind::kWave, 0.0, 0.0, 0), 650'000'000);
    double target = port.target(0.0, kPeriod, false);
    // 2 s at the wall: the operator pushes (u > 0, gamma^l 0.2 rad), gamma^r stays at 0.
    port.take(command(PortKind::kWave, 0.2, 0.4, 10'000'000), 660'000'000);
    for (int i = 0; i < 40; ++i) {
      target = port.target(0.0, kPeriod, false);
      port.moved(0.0);
    }
    EXPECT_GT(target, 0.01);  // the wall wound the target up
    // The operator is back at 0 and still; the Checker reaches each target again. 3 s.
    port.take(command(PortKind::kWave, 0.0, 0.0, 20'000'000), 670'000'000);
    for (int i = 0; i < 60; ++i) target = port.target(target, kPeriod, false);
    return target;
  };
  constexpr double kOneCheckerStep = 0.25 * std::numbers::pi / 180.0;  // Delta_gamma [rad]
  EXPECT_NEAR(after_episode(2.0), 0.0, kOneCheckerStep);
  EXPECT_GT(std::abs(after_episode(0.0)), 0.01);
}
