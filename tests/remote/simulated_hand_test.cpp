// The simulated hand is passive towards control code: the driver's calls never move its world
// (only its owner's step() does), and it leaves its fixture because it observed the station's
// grasp state, not because the station reached into it.
#include <gtest/gtest.h>

#include "remote_harness.hpp"
#include "telemanip/sim/mujoco_hand.hpp"

using namespace telemanip;

TEST(SimulatedHand, TheDriverCallsNeverMoveTheWorld) {
  sim::MujocoHand hand(sim::load_object("box40"));
  ASSERT_EQ(hand.configure(0.001), remote::HandStatus::kOk);
  ASSERT_EQ(hand.activate(), remote::HandStatus::kOk);
  auto q_d = hand.pregrasp_pose();
  q_d[0].proximal_rad += 0.2;  // a target far from where the finger is
  remote::HandJoints q0{}, q{};
  remote::TactileFrame l, r;
  hand.read_joints(q0);
  for (int i = 0; i < 100; ++i) {
    hand.set_joint_targets(q_d);
    EXPECT_EQ(hand.cycle(i * kNsPerMs), remote::HandStatus::kOk);
    hand.read_tactile(l, r);
    hand.read_joints(q);
  }
  EXPECT_EQ(hand.sim_time_s(), 0.0);
  EXPECT_EQ(q[0].proximal_rad, q0[0].proximal_rad);
  EXPECT_EQ(l.sequence, 0u);  // no frame was taken either
  for (int i = 0; i < 100; ++i) hand.step(i * kNsPerMs);
  hand.read_joints(q);
  EXPECT_NEAR(hand.sim_time_s(), 0.1, 1e-9);
  EXPECT_GT(q[0].proximal_rad, q0[0].proximal_rad + 0.05);  // the servo moved it towards the target
  hand.read_tactile(l, r);
  EXPECT_GT(l.sequence, 0u);
}

TEST(SimulatedHand, ItLeavesTheFixtureWhenItSeesTheGraspHold) {
  test::RemoteHarness h("box40");
  EXPECT_FALSE(h.hand().fixture_released());
  h.run_until(0.2, [](double) { return NAN; });
  ASSERT_NE(h.status().grasp, protocol::GraspState::kHolding);
  EXPECT_FALSE(h.hand().fixture_released());
  ASSERT_TRUE(h.acquire());
  EXPECT_TRUE(h.hand().fixture_released());
  // The object's angle counts from the grasp: at most a fraction of a degree since then.
  EXPECT_LT(std::abs(h.hand().object_angle_rad()), 0.01);
}
