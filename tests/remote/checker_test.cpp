#include "telemanip/remote/checker.hpp"
#include "telemanip/common/units.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "pinch_fixture.hpp"
#include "telemanip/remote/gamma_estimator.hpp"
#include "telemanip/remote/sdh2_geometry.hpp"

using telemanip::kDegToRad;

using namespace telemanip::remote;
using Eigen::Vector2d;

using telemanip::test::contacts_after;
using telemanip::test::input_for;
using telemanip::test::symmetric_pinch;

TEST(Checker, Eq4And5DistanceAndMidpoint) {
  const auto p = symmetric_pinch(0.020);
  Checker c(CheckerParams{});
  const auto out = c.step(input_for(p, 0, 0));
  EXPECT_NEAR(out.diag.d_k_mm, 40.0, 1e-6);
  EXPECT_NEAR(0.5 * (out.diag.p1.x() + out.diag.p2.x()), 0.0, 1e-9);
  EXPECT_NEAR(out.diag.phi_rad, 0.0, 1e-9);
}

TEST(Checker, Eq10SignAndDegreeScale) {
  const auto p = symmetric_pinch();
  Checker c(CheckerParams{});
  EXPECT_NEAR(c.step(input_for(p, 1.0, 0.0)).diag.s_r, std::tanh(1.0), 1e-9);  // 1 deg short: +0.76
  EXPECT_NEAR(c.step(input_for(p, -2.0, 0.0)).diag.s_r, -std::tanh(2.0), 1e-9);
  EXPECT_NEAR(c.step(input_for(p, 0.0, 0.0)).diag.s_r, 0.0, 1e-12);
}

TEST(Checker, Eq6To9And14RotateTheGraspLineByDeltaGamma) {
  const auto p = symmetric_pinch();
  Checker c(CheckerParams{});
  const auto out = c.step(input_for(p, 30.0, 0.0));  // s_r ~ 1: a full counter-clockwise step
  ASSERT_FALSE(out.b);
  const auto after = contacts_after(p, out);
  const Vector2d line = after[1] - after[0];
  EXPECT_NEAR(std::atan2(line.y(), line.x()), out.diag.s_r * 0.25 * kDegToRad, 1e-6);
  // Counter-clockwise: the right contact moves away from the palm, the left one toward it.
  EXPECT_GT(after[1].y(), out.diag.p2.y());
  EXPECT_LT(after[0].y(), out.diag.p1.y());
  // The midpoint C_k is kept.
  EXPECT_NEAR((0.5 * (after[0] + after[1]) - 0.5 * (out.diag.p1 + out.diag.p2)).norm(), 0.0, 1e-7);
}

TEST(Checker, Eq11To13TooLittleForceClosesTheGrasp) {
  EXPECT_NEAR(Checker::delta_d_mm(-1.0, 0.1), -2 * 0.1 * (1.0 + 1.0), 1e-12);
  EXPECT_NEAR(Checker::delta_d_mm(2.0, 0.1), 0.1 * 2.0, 1e-12);
  EXPECT_EQ(Checker::delta_d_mm(0.0, 0.1), 0.0);
  const auto weak = symmetric_pinch(0.020, 3.0);  // f_k = 3 N < f_d = 5 N
  Checker c(CheckerParams{});
  const auto out = c.step(input_for(weak, 0, 0));
  const auto after = contacts_after(weak, out);
  EXPECT_NEAR(out.diag.d_next_mm, 40.0 - 2 * 0.1 * (2.0 + 4.0), 1e-6);
  EXPECT_NEAR((after[1] - after[0]).norm() * 1e3, out.diag.d_next_mm, 1e-4);  // fingers close
  const auto strong = symmetric_pinch(0.020, 7.0);
  Checker c2(CheckerParams{});
  EXPECT_NEAR(c2.step(input_for(strong, 0, 0)).diag.d_next_mm, 40.0 + 0.2, 1e-6);  // fingers open
}

TEST(Checker, IncrementalIkKeepsTheServoOffset) {
  const auto p = symmetric_pinch();
  CheckerInput in = input_for(p, 0, 0);
  for (auto& f : in.q_d) f.proximal_rad += 2 * kDegToRad;  // servo squeezing 2 deg past the measured joints
  Checker c(CheckerParams{});
  const auto out = c.step(in);
  EXPECT_NEAR(out.q_d[0].proximal_rad - in.q_d[0].proximal_rad, 0.0, 1e-6);  // no force error, no rotation
}

TEST(Checker, IkOutsideLimitsGivesB) {
  auto p = symmetric_pinch();
  CheckerParams params;
  params.joint_margin_rad = 85 * kDegToRad;  // everything is "outside the limits with margin"
  Checker c(params);
  const auto out = c.step(input_for(p, 10, 0));
  EXPECT_TRUE(out.b);
  EXPECT_EQ(out.diag.ik_left, IkStatus::kOutsideLimits);
  EXPECT_EQ(out.applied_rotation_rad, 0.0);
}

TEST(Checker, GraspLineOutsideFrictionConeGivesBAndStepBackIsAccepted) {
  // Contacts 30 deg apart from the pad normals: beta = 30 deg > alpha = atan(0.4) = 21.8 deg.
  auto p = symmetric_pinch();
  CheckerParams params;
  Checker c(params);
  // First a step that raises beta, to teach the trend: then push on.
  auto in = input_for(p, 10, 0);
  auto o1 = c.step(in);
  ASSERT_FALSE(o1.b);
  // The object has turned: grasp line tilted so beta is above alpha for both fingers.
  const Vector2d tilt_l = distal_to_world(FingerSide::kLeft, in.q[0], pad_point_in_distal(in.contact[0].at.s_m));
  (void)tilt_l;
  in.contact[0].at.s_m -= 0.009;  // left contact rolled toward the palm
  in.contact[1].at.s_m += 0.009;  // right contact rolled toward the tip
  auto o2 = c.step(in);
  EXPECT_GT(o2.diag.beta1_rad, o1.diag.beta1_rad);
  in.contact[0].at.s_m -= 0.009;
  in.contact[1].at.s_m += 0.009;
  auto o3 = c.step(in);
  ASSERT_GT(o3.diag.beta1_rad, c.alpha_rad());
  EXPECT_TRUE(o2.diag.cone_violation || o3.diag.cone_violation) << "pushing out of the cone must be refused";
  EXPECT_TRUE(o3.b);
  EXPECT_EQ(o3.cause, BCause::kFrictionCone);
  EXPECT_EQ(o3.applied_rotation_rad, 0.0);
  // Commanding back toward a valid angle is accepted although beta is still above alpha.
  in.gamma_l_rad = -10 * kDegToRad;
  auto o4 = c.step(in);
  EXPECT_FALSE(o4.b);
  EXPECT_LT(o4.applied_rotation_rad, 0.0);
}

TEST(Checker, NoRotationStepWhileTheHandIsBehindItsSetpoint) {
  // A stuck motor: the setpoint leads the joints, and the measured grasp has not turned. Each
  // step planned from here would add to a lead the freed finger runs through at once.
  const auto p = symmetric_pinch(0.020, 4.0);  // 1 N short of f_d: the force step still runs
  CheckerInput in = input_for(p, 10, 0);
  in.hand_behind = true;
  Checker c(CheckerParams{});
  const auto waiting = c.step(in);
  EXPECT_EQ(waiting.applied_rotation_rad, 0.0);
  EXPECT_GT(waiting.diag.s_r, 0.5) << "the demand stays visible";
  EXPECT_FALSE(waiting.b) << "waiting for the hand is not a wall";
  EXPECT_TRUE(waiting.moved) << "the force is still regulated";
  EXPECT_LT(waiting.diag.d_next_mm, waiting.diag.d_k_mm);
  const auto contacts = contacts_after(p, waiting);
  const Vector2d line = contacts[1] - contacts[0];
  EXPECT_NEAR(std::atan2(line.y(), line.x()), 0.0, 1e-6) << "the force step does not turn the grasp";
  // Caught up: the same input turns again.
  in.hand_behind = false;
  EXPECT_GT(c.step(in).applied_rotation_rad, 0.0);
}

TEST(Checker, NoContactHoldsAndRaisesB) {
  auto p = symmetric_pinch();
  p.contact[1].valid = false;
  Checker c(CheckerParams{});
  auto in = input_for(p, 5, 0);
  const auto out = c.step(in);
  EXPECT_TRUE(out.b);
  EXPECT_FALSE(out.moved);
  EXPECT_EQ(out.q_d[0].proximal_rad, in.q_d[0].proximal_rad);
}

TEST(GammaEstimator, CounterClockwiseCheckerStepRaisesEq15) {
  // The sign test PAPER-NOTES asks for: with finger 1 = the right finger, a CCW Checker step
  // executed by an ideal servo raises the eq. 15 estimate (the other labelling would lower it:
  // positive feedback).
  const auto p = symmetric_pinch();
  GammaEstimator est;
  est.reset(p.q);
  Checker c(CheckerParams{});
  const auto out = c.step(input_for(p, 20, 0));
  ASSERT_GT(out.applied_rotation_rad, 0.0);
  est.observe(out.q_d, out.diag.d_k_mm);
  est.add_step(out.applied_rotation_rad);
  EXPECT_GT(est.eq15_rad(), 0.0);
  EXPECT_NEAR(est.steps_rad(), out.applied_rotation_rad, 1e-12);
  // A symmetric squeeze (both fingers close equally) leaves the estimate at zero.
  HandJoints squeezed = p.q;
  for (auto& f : squeezed) f.proximal_rad += 1 * kDegToRad;
  EXPECT_NEAR(GammaEstimator::eq15(p.q, squeezed, 40, 0.06), 0.0, 1e-12);
  // eq. 15 by hand: right finger extends 1 deg -> (60 / 40) * 1 deg.
  HandJoints turned = p.q;
  turned[1].proximal_rad -= 1 * kDegToRad;
  EXPECT_NEAR(GammaEstimator::eq15(p.q, turned, 40, 0.06), 1.5 * kDegToRad, 1e-12);
}
