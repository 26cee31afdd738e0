// The Checker on unknown friction: what a slip teaches it, and that it never jams (a property
// over random contact geometries and histories).
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "pinch_fixture.hpp"
#include "telemanip/remote/checker.hpp"
#include "telemanip/remote/sdh2_geometry.hpp"

using namespace telemanip::remote;
using telemanip::kDegToRad;
using telemanip::test::input_for;
using telemanip::test::Pinch;
using telemanip::test::symmetric_pinch;

namespace {
// The symmetric pinch with both contacts moved along the pads by ds: the pad normals tilt by
// about ds / R against the grasp line, so both betas are about ds / 60 mm [rad].
Pinch tilted_pinch(double ds_m) {
  Pinch p = symmetric_pinch();
  for (auto& c : p.contact) c.at.s_m += ds_m;
  return p;
}
}  // namespace

TEST(CheckerSlip, ASlipIsBWithCauseSlipAndTheConeShrinksToTheBetaThatSlipped) {
  const Pinch p = tilted_pinch(0.018);
  Checker c(CheckerParams{});
  const double alpha0 = c.alpha_rad();
  CheckerOutput out;
  for (int i = 0; i < 3; ++i) out = c.step(input_for(p, 5.0, 0.0));
  const double beta = std::max(out.diag.beta1_rad, out.diag.beta2_rad);
  ASSERT_GT(beta, 0.2);
  ASSERT_LT(beta, alpha0);
  EXPECT_FALSE(out.b);
  auto in = input_for(p, 5.0, 0.0);
  in.slip = true;
  in.slip_direction = 1.0;
  out = c.step(in);
  EXPECT_TRUE(out.b);
  EXPECT_EQ(out.cause, BCause::kSlip);
  EXPECT_EQ(out.refused_direction, 1.0);
  EXPECT_EQ(out.applied_rotation_rad, 0.0);
  EXPECT_TRUE(out.moved) << "the force-only step is still made";
  EXPECT_TRUE(c.learned());
  EXPECT_NEAR(c.mu_hat(), std::tan(beta), 0.01);
  EXPECT_NEAR(c.alpha_rad(), beta - CheckerParams{}.learned_cone_margin_rad, 0.01);
  EXPECT_NEAR(out.diag.mu_hat, c.mu_hat(), 1e-12);
  // The same push stays refused; the way back is taken at once.
  EXPECT_TRUE(c.step(input_for(p, 5.0, 0.0)).b);
  const auto back = c.step(input_for(p, -1.0, 0.0));
  EXPECT_FALSE(back.b);
  EXPECT_LT(back.applied_rotation_rad, 0.0);
  // A new grasp forgets the friction learned.
  c.new_grasp();
  EXPECT_FALSE(c.learned());
  EXPECT_NEAR(c.alpha_rad(), alpha0, 1e-12);
}

TEST(CheckerSlip, ALearnedConeNeverGrowsAndNeverFallsBelowItsFloor) {
  Checker c(CheckerParams{});
  auto slip_at = [&](double ds_m, double direction) {
    const Pinch p = tilted_pinch(ds_m);
    for (int i = 0; i < 4; ++i) c.step(input_for(p, -direction, 0.0));  // reverse first: a new episode
    auto in = input_for(p, 5.0 * direction, 0.0);
    in.slip = true;
    in.slip_direction = direction;
    c.step(in);
  };
  slip_at(0.012, 1.0);
  const double first = c.alpha_rad();
  slip_at(0.018, -1.0);  // a slip at a larger beta teaches nothing new
  EXPECT_NEAR(c.alpha_rad(), first, 1e-12);
  slip_at(0.0, 1.0);  // a slip with the contacts square: the floor
  EXPECT_NEAR(c.alpha_rad(), CheckerParams{}.min_alpha_rad, 1e-12);
}

// Never jam: whatever happened before (random contacts on the pads, their flicker, forces,
// slips, commands), once B = 1 refuses a direction d for the cone or a slip, a command the
// other way (the way back over the ground just covered) is taken at the very next iteration:
// the Checker moves that way, unless the fingers' reach forbids it.
TEST(CheckerSlip, PropertyACommandThatTurnsBackAlwaysEndsTheRefusal) {
  std::mt19937_64 rng(24);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  int checked = 0;
  for (int history = 0; history < 200; ++history) {
    CheckerParams params;
    params.mu = 0.2 + 0.4 * uni(rng);
    Checker c(params);
    const double base_ds = 0.025 * (uni(rng) - 0.5);
    CheckerOutput last;
    for (int k = 0; k < 150; ++k) {
      // Each draw its own statement: the order of evaluation of a call's arguments, or of the
      // operands of +, is unspecified, and GCC and clang draw them in opposite orders (clang's
      // order found the jam this property now also guards against: a refusal that outlived
      // its blocked direction).
      const double half_width_m = 0.016 + 0.008 * uni(rng);
      const double force_n = 3.0 + 4.0 * uni(rng);
      Pinch p = symmetric_pinch(half_width_m, force_n);
      // Contacts jitter on the pads, and now and then one flickers 3 mm (as the sim's do).
      for (auto& ct : p.contact) {
        const double jitter_m = 0.004 * (uni(rng) - 0.5);
        const double flicker_m = uni(rng) < 0.1 ? 0.003 : 0.0;
        ct.at.s_m += base_ds + jitter_m - flicker_m;
      }
      const double gamma_r_deg = 10.0 * (uni(rng) - 0.5);
      const bool refused = last.b && (last.cause == BCause::kFrictionCone || last.cause == BCause::kSlip);
      const bool turn_back = refused && uni(rng) < 0.5;
      const double d = last.refused_direction;
      const double gamma_l_deg =
          turn_back ? gamma_r_deg - d * (0.3 + 3.0 * uni(rng)) : gamma_r_deg + 6.0 * (uni(rng) - 0.5);
      auto in = input_for(p, gamma_l_deg, gamma_r_deg);
      if (uni(rng) < 0.05) {
        in.slip = true;
        in.slip_direction = uni(rng) < 0.5 ? -1.0 : 1.0;
      }
      const CheckerOutput out = c.step(in);
      if (turn_back && !in.slip) {
        ++checked;
        if (out.cause != BCause::kReach) {
          EXPECT_FALSE(out.b) << "history " << history << " step " << k << " cause " << to_string(out.cause);
          EXPECT_LT(out.applied_rotation_rad * d, 0.0) << "history " << history << " step " << k;
        }
      }
      last = out;
    }
  }
  EXPECT_GT(checked, 500);
}
