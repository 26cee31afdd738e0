// The Checker at its walls: one latched B episode per push, the s_r deadband, no jam at a
// joint limit, and no step that passes the cone test on the sign of the estimate alone.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "pinch_fixture.hpp"
#include "telemanip/common/units.hpp"
#include "telemanip/remote/checker.hpp"
#include "telemanip/remote/sdh2_geometry.hpp"

using telemanip::kDegToRad;

using namespace telemanip::remote;
using telemanip::test::input_for;
using telemanip::test::symmetric_pinch;

namespace {

double min_limit_distance(const HandJoints& q) {
  double d = 1e9;
  for (const auto& f : q) {
    for (double v : {f.proximal_rad, f.distal_rad}) {
      d = std::min({d, v - sdh2::kJointMin_rad, sdh2::kJointMax_rad - v});
    }
  }
  return d;
}

// Rolls both contacts apart along the pads until the grasp line leaves the friction cone,
// while the operator pushes counter-clockwise: the Checker refuses and latches B.
CheckerInput push_out_of_the_cone(Checker& c) {
  auto in = input_for(symmetric_pinch(), 10, 0);
  EXPECT_FALSE(c.step(in).b);  // a valid step teaches the beta trend
  for (int i = 0; i < 2; ++i) {
    in.contact[0].at.s_m -= 0.009;
    in.contact[1].at.s_m += 0.009;
    c.step(in);
  }
  return in;
}
}  // namespace

TEST(CheckerWall, ErrorsInsideTheSrDeadbandMakeNoStepAndNoB) {
  CheckerParams params;
  Checker c(params);
  const auto p = symmetric_pinch();
  const double inside_deg = 0.5 * params.sr_deadband_rad / kDegToRad;
  const auto out = c.step(input_for(p, inside_deg, 0.0));
  EXPECT_EQ(out.diag.s_r, 0.0);
  EXPECT_EQ(out.applied_rotation_rad, 0.0);
  EXPECT_FALSE(out.b);
  EXPECT_TRUE(out.moved);  // the force-only step still runs
  const double outside_deg = 2.0 * params.sr_deadband_rad / kDegToRad;
  EXPECT_GT(c.step(input_for(p, outside_deg, 0.0)).applied_rotation_rad, 0.0);
}

TEST(CheckerWall, ARefusedPushLatchesBUntilTheCommandReversesPastTheDeadband) {
  CheckerParams params;
  params.rotation_reserve_rad = 80 * kDegToRad;  // every rotation is beyond reach, force-only steps are not
  Checker c(params);
  auto weak = symmetric_pinch(0.020, 3.0);
  auto in = input_for(weak, 10, 0);
  const auto o1 = c.step(in);
  EXPECT_TRUE(o1.b);
  EXPECT_EQ(o1.cause, BCause::kReach);
  EXPECT_EQ(o1.applied_rotation_rad, 0.0);
  EXPECT_TRUE(o1.moved) << "the grip must keep being regulated while B = 1";
  EXPECT_LT(o1.diag.d_next_mm, o1.diag.d_k_mm) << "too little force closes the grasp, wall or not";
  // The command comes back, but not past the release deadband: still the same episode.
  in.gamma_l_rad = -0.5 * params.release_deadband_rad;
  const auto o2 = c.step(in);
  EXPECT_TRUE(o2.b);
  EXPECT_TRUE(o2.diag.latched);
  EXPECT_EQ(o2.applied_rotation_rad, 0.0);
  EXPECT_EQ(o2.cause, BCause::kReach);
  // Well past the deadband: the latch ends and the new direction is planned (and, with this
  // reserve, a full step is refused again: a new episode in the other direction).
  in.gamma_l_rad = -2.0 * kDegToRad;
  const auto o3 = c.step(in);
  EXPECT_FALSE(o3.diag.latched);
  EXPECT_LT(o3.diag.s_r, 0.0);
  EXPECT_TRUE(o3.b);
}

TEST(CheckerWall, AtAJointLimitTheWayBackAndTheForceOnlyStepRemain) {
  // Walk one rotation step with an ideal servo, then declare the reached state deeper in the
  // joint margin than allowed (as after a hard push, servo overshoot or a slip).
  const auto start = symmetric_pinch();
  Checker free_checker{CheckerParams{}};
  const auto first = free_checker.step(input_for(start, 10, 0));
  ASSERT_GT(first.applied_rotation_rad, 0.0);
  const double reached = min_limit_distance(first.q_d);
  ASSERT_LT(reached, min_limit_distance(start.q)) << "the step must approach a limit for this test";

  CheckerParams params;
  params.joint_margin_rad = reached + 0.5 * kDegToRad;
  params.rotation_reserve_rad = 0.0;
  Checker c(params);
  auto in = input_for(start, 10, 0);
  in.q = first.q_d;
  in.q_d = first.q_d;
  const auto further = c.step(in);
  EXPECT_TRUE(further.b) << "a step deeper into the margin is beyond reach";
  EXPECT_EQ(further.cause, BCause::kReach);
  EXPECT_TRUE(further.moved) << "the force-only step must remain possible";
  in.gamma_l_rad = -10 * kDegToRad;  // the operator comes back
  const auto back = c.step(in);
  EXPECT_FALSE(back.b) << "the way back must remain possible";
  EXPECT_LT(back.applied_rotation_rad, 0.0);
}

TEST(CheckerWall, NoStepPassesTheConeTestOnTheSignOfTheEstimate) {
  Checker c{CheckerParams{}};
  auto in = push_out_of_the_cone(c);
  ASSERT_GT(c.step(in).diag.beta1_rad, c.alpha_rad());
  // The operator comes back: the step retraces the refused direction and passes.
  in.gamma_l_rad = -10 * kDegToRad;
  const auto back = c.step(in);
  ASSERT_FALSE(back.b);
  ASSERT_LT(back.applied_rotation_rad, 0.0);
  // After a slip the estimate reads -5 deg while the object still sits at the wall; a
  // command to 0 asks for the refused direction again. "Toward gamma^r = 0" is no reason to
  // skip the cone test: it must be refused.
  in.gamma_r_rad = -5 * kDegToRad;
  in.gamma_l_rad = 0.0;
  const auto toward_zero = c.step(in);
  EXPECT_TRUE(toward_zero.diag.cone_violation);
  EXPECT_TRUE(toward_zero.b);
  EXPECT_EQ(toward_zero.applied_rotation_rad, 0.0);
}

// A jam found by the slip grid (36 mm box, mu 0.25, `reach`): after a refused push the operator
// came back and stopped 0.13 deg on the near side of gamma^r, short of the release deadband,
// and B stayed 1 for 5 s with nothing asked that the hand could not do. Standing at or
// behind gamma^r ends the episode after the dwell; still pushing, however slightly, does not.
TEST(CheckerWall, ACommandThatStopsJustBehindTheEstimateEndsTheEpisodeAfterTheDwell) {
  CheckerParams params;
  params.rotation_reserve_rad = 80 * kDegToRad;  // every rotation is beyond reach
  Checker c(params);
  auto in = input_for(symmetric_pinch(0.020, 3.0), 10, 0);
  ASSERT_TRUE(c.step(in).b);
  in.gamma_l_rad = 0.01 * kDegToRad;  // pushing a hair: the same episode, for ever
  for (int i = 0; i < 3 * params.release_dwell_iterations; ++i) ASSERT_TRUE(c.step(in).b) << i;
  // The jam bar: B = 1 at most 1 s (20 iterations at the default 20 Hz) once the command is back.
  ASSERT_LE(params.release_dwell_iterations, 20);
  in.gamma_l_rad = -0.8 * params.release_deadband_rad;  // back, inside the deadband
  for (int i = 1; i < params.release_dwell_iterations; ++i) {
    const auto out = c.step(in);
    ASSERT_TRUE(out.b) << "released before the dwell, at " << i;
    ASSERT_TRUE(out.diag.latched);
  }
  const auto released = c.step(in);
  EXPECT_FALSE(released.diag.latched);
  EXPECT_FALSE(released.b) << "the command asks for nothing the hand cannot do";
  EXPECT_LE(released.applied_rotation_rad, 0.0) << "the way back, or no rotation; never the refused one";
  EXPECT_TRUE(released.moved);
}
