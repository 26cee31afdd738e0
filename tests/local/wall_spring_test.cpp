// The wall spring: one anchor per B episode at the frozen gamma^r, one-sided, released on a
// retreat; and its passivity at the loop rate against the device's damping, in closed loop
// with the simulated PHANTOM joint.
#include "telemanip/local/wall_spring.hpp"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "telemanip/sim/operator_profile.hpp"
#include "telemanip/sim/simulated_haptic_device.hpp"

using namespace telemanip::local;
using namespace telemanip::sim;

TEST(WallSpring, AnchorsOnceAtTheGammaRWhereTheRemoteFroze) {
  WallSpring w(10.0);
  EXPECT_NEAR(w.torque(0.30, true, 0.20, +1.0), -10.0 * 0.10, 1e-12);
  EXPECT_DOUBLE_EQ(w.anchor_rad(), 0.20);
  // gamma^r drifts while B stays 1 (force-only steps): the anchor does not move.
  EXPECT_NEAR(w.torque(0.35, true, 0.23, +1.0), -10.0 * 0.15, 1e-12);
  EXPECT_DOUBLE_EQ(w.anchor_rad(), 0.20);
  // The negative direction pushes the other way.
  WallSpring n(10.0);
  EXPECT_NEAR(n.torque(-0.30, true, -0.20, -1.0), +10.0 * 0.10, 1e-12);
}

TEST(WallSpring, NeverResistsARetreat) {
  WallSpring w(10.0);
  EXPECT_LT(w.torque(0.30, true, 0.20, +1.0), 0.0);
  // The operator comes back past the anchor: no force, and none again in this episode even if
  // B is still 1 (its fall is on its way) and the operator pushes forward once more.
  EXPECT_EQ(w.torque(0.19, true, 0.20, +1.0), 0.0);
  EXPECT_FALSE(w.engaged());
  EXPECT_EQ(w.torque(0.30, true, 0.20, +1.0), 0.0);
  // A new episode after B falls.
  EXPECT_EQ(w.torque(0.10, false, 0.10, 0.0), 0.0);
  EXPECT_LT(w.torque(0.30, true, 0.20, +1.0), 0.0);
}

TEST(WallSpring, ABRiseThatArrivesDuringARetreatGivesNoForce) {
  // The operator pushed +, the remote froze at 0.20, and by the time B arrives (delay) the
  // operator has retreated to 0.15: the refused direction is +, so the retreat is free.
  WallSpring w(10.0);
  EXPECT_EQ(w.torque(0.15, true, 0.20, +1.0), 0.0);
  EXPECT_EQ(w.torque(0.10, true, 0.20, +1.0), 0.0);
}

TEST(WallSpring, WithoutADirectionFromTheRemoteItTakesTheSideOfTheOperator) {
  WallSpring w(10.0);
  EXPECT_NEAR(w.torque(-0.30, true, -0.20, 0.0), 10.0 * 0.10, 1e-12);
}

TEST(WallSpring, AFaultedHandHoldsTheOperatorFromBothSides) {
  WallSpring w(10.0);
  EXPECT_NEAR(w.torque(0.25, true, 0.20, 0.0, true), -10.0 * 0.05, 1e-12);
  EXPECT_NEAR(w.torque(0.15, true, 0.20, 0.0, true), +10.0 * 0.05, 1e-12);  // back past the anchor: still held
  EXPECT_NEAR(w.torque(0.10, true, 0.20, 0.0, true), +10.0 * 0.10, 1e-12);
  EXPECT_DOUBLE_EQ(w.torque(0.10, false, 0.20, 0.0, false), 0.0);  // re-armed: B falls, no force
}

TEST(WallSpring, ZeroStiffnessIsThePapersBareCoupling) {
  WallSpring w(0.0);
  EXPECT_EQ(w.torque(0.5, true, 0.1, 1.0), 0.0);
}

TEST(WallPassivity, BoundIsTwoDampingOverScaledPeriod) {
  const auto p = check_wall_passivity(12.5, 0.4, 2e-3, 1e-3);
  EXPECT_NEAR(p.max_stiffness, 2.0 * 2e-3 / (0.16 * 1e-3), 1e-9);  // 25 Nm/rad of gamma
  EXPECT_TRUE(p.ok);
  EXPECT_FALSE(check_wall_passivity(30.0, 0.4, 2e-3, 1e-3).ok);
  EXPECT_FALSE(check_wall_passivity(12.5, 0.4, 2e-3, 1e-2).ok);  // the same wall at 100 Hz is not
  EXPECT_TRUE(check_wall_passivity(1e6, 0.4, 0.0, 1e-3).ok);     // unknown damping: not checked
}

namespace {
// The device joint let go inside the wall (no operator, no Coulomb friction: only the viscous
// damping the bound counts on). The joint is integrated in 10 us steps (a continuous plant);
// the wall torque is sampled every sample_s and held (zero-order hold), as the station does.
// Returns the kinetic energy the joint leaves the wall with over the spring energy it had.
double energy_out_over_in(double stiffness, double sample_s) {
  RotorParams rotor;
  rotor.coulomb_nm = 0.0;
  constexpr double kPlantDt = 1e-5, kFk = 0.4, kStartGamma = 0.02;  // 0.02 rad of gamma into the wall
  SimulatedHapticDevice device(OperatorProfile::from_name_or_file("hold"), kFk, rotor, OperatorParams{0.0, 0.0, 0.0});
  device.configure(kPlantDt);
  device.activate();
  // Bring the joint to rest at the start penetration with a stiff PD, then let go.
  const double q0 = kStartGamma / kFk;
  double q = 0.0;
  for (int i = 0; i < 200'000; ++i) {
    device.read(q);
    device.write(std::clamp(-20.0 * (q - q0) - 1.0 * device.velocity_rad_s(), -1.8, 1.8));
    device.step();
  }
  const double e_in = 0.5 * kFk * kFk * stiffness * (q - 0.0) * (q - 0.0);
  WallSpring wall(stiffness);
  const int hold = static_cast<int>(std::lround(sample_s / kPlantDt));
  double tau_device = 0.0;
  for (int i = 0; i < 2'000'000; ++i) {
    device.read(q);
    if (i % hold == 0) tau_device = kFk * wall.torque(kFk * q, true, 0.0, +1.0);
    device.write(tau_device);
    device.step();
    if (q < 0.0 && i % hold == 0) break;  // the station sees it out of the wall
  }
  return 0.5 * rotor.inertia_kgm2 * device.velocity_rad_s() * device.velocity_rad_s() / e_in;
}
}  // namespace

TEST(WallPassivity, BelowTheBoundTheWallGivesBackLessEnergyThanItStored) {
  // The default at 1 kHz: dissipative.
  EXPECT_LT(energy_out_over_in(12.5, 1e-3), 1.0);
  // The same stiffness sampled at 10 ms is far beyond the bound (2.5): it generates energy.
  EXPECT_GT(energy_out_over_in(12.5, 1e-2), 1.0);
  // The bound itself (25 at 1 kHz) separates the two.
  const double bound = check_wall_passivity(0.0, 0.4, RotorParams{}.viscous_nms_per_rad, 1e-3).max_stiffness;
  EXPECT_LT(energy_out_over_in(0.8 * bound, 1e-3), 1.0);
  EXPECT_GT(energy_out_over_in(1.5 * bound, 1e-3), 1.0);
}
