// The simulated hand is passive towards control code: the driver's calls never move its world
// (only its owner's step() does), and it leaves its fixture because it observed the station's
// grasp state, not because the station reached into it.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "remote_harness.hpp"
#include "telemanip/remote/tactile_layout.hpp"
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

// The pads see a line contact the same whether the solver is given its ends only (the default)
// or a contact per column (pad_collider.hpp): the line's load is spread back over its columns.
// box40 held still: its face lies flat across the pad, a line over four or more columns.
TEST(SimulatedHand, ALineContactLooksTheSameToThePadsWhetherTheSolverHasItsEndsOrEveryColumn) {
  using Profile = std::array<double, 6>;  // each texel column's share of the pad's load
  std::array<std::array<Profile, 2>, 2> profile{};
  std::array<std::array<int, 2>, 2> solver_contacts{};
  for (int mode = 0; mode < 2; ++mode) {
    sim::MujocoHandParams params;
    params.pad_line_ends = mode == 0;
    params.patch.noise_raw = 0.0;
    test::RemoteHarness h("box40", {}, params);
    ASSERT_TRUE(h.acquire());
    h.run_until(h.now_s() + 1.0, [](double) { return NAN; });
    remote::TactileFrame frames[2];
    ASSERT_EQ(h.hand().read_tactile(frames[0], frames[1]), remote::HandStatus::kOk);
    const auto truth = h.hand().pads_at_last_frame();
    for (int pad = 0; pad < 2; ++pad) {
      auto& p = profile[static_cast<std::size_t>(mode)][static_cast<std::size_t>(pad)];
      double total = 0.0;
      for (int i = 0; i < remote::kTexels; ++i) {
        const auto& t = remote::texel_layout()[static_cast<std::size_t>(i)];
        const long column = std::clamp(std::lround(t.centre.w_m / 3.4e-3 + 2.5), 0L, 5L);
        p[static_cast<std::size_t>(column)] += frames[pad].raw[static_cast<std::size_t>(i)];
        total += frames[pad].raw[static_cast<std::size_t>(i)];
      }
      ASSERT_GT(total, 0.0);
      for (double& share : p) share /= total;
      solver_contacts[static_cast<std::size_t>(mode)][static_cast<std::size_t>(pad)] =
          truth[static_cast<std::size_t>(pad)].contacts;
    }
  }
  for (int pad = 0; pad < 2; ++pad) {
    const auto k = static_cast<std::size_t>(pad);
    EXPECT_LE(solver_contacts[0][k], 2) << "pad " << pad;
    EXPECT_GE(solver_contacts[1][k], 4) << "pad " << pad << ": not a line contact, the test means nothing";
    int loaded = 0;
    for (std::size_t c = 0; c < 6; ++c) {
      std::printf("pad %d column %zu: ends %.3f, every column %.3f\n", pad, c, profile[0][k][c], profile[1][k][c]);
      EXPECT_NEAR(profile[0][k][c], profile[1][k][c], 0.03) << "pad " << pad << " column " << c;
      loaded += profile[0][k][c] > 0.1;
    }
    EXPECT_GE(loaded, 4) << "pad " << pad << ": the line's middle columns feel nothing";
  }
}
