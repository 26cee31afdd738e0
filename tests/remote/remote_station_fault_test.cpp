// RemoteStation over a MemoryPipe with a hand whose calls a test can make fail: a failed
// tactile or joint read skips the Checker iteration (no new setpoint) and is counted, a failed
// servo cycle or target write is counted, and feedback keeps flowing through all of it.
#include <gtest/gtest.h>

#include "../doubles/fault_injecting_hand.hpp"
#include "telemanip/common/clock.hpp"
#include "telemanip/protocol/link.hpp"
#include "telemanip/protocol/memory_transport.hpp"
#include "telemanip/remote/remote_station.hpp"
#include "telemanip/sim/mujoco_hand.hpp"

using namespace telemanip;

namespace {
struct Rig {
  sim::MujocoHand real{sim::load_object("box40"), sim::MujocoHandParams{}};
  test::FaultInjectingHand hand{real};
  protocol::Authenticator auth{std::nullopt};
  protocol::MemoryPipe pipe;
  protocol::LocalLink local{auth, 1, protocol::ChannelModel(protocol::parse_channel_spec("none")), pipe.a(), false};
  protocol::RemoteLink link{auth, 2, protocol::ChannelModel(protocol::parse_channel_spec("none")), pipe.b(), true};
  std::unique_ptr<remote::RemoteStation> station;
  std::int64_t now_ns = 0;

  Rig() {
    remote::RemoteStationConfig cfg;
    cfg.pregrasp = real.pregrasp_pose();
    hand.configure(0.001);
    hand.activate();
    station = std::make_unique<remote::RemoteStation>(cfg, hand, &real, &real, link, nullptr);
  }
  void run_for(double seconds) {
    for (const std::int64_t end = now_ns + s_to_ns(seconds); now_ns < end; now_ns += kNsPerMs) {
      local.send(protocol::CommandMsg{}, now_ns);
      local.service(now_ns);
      real.step(now_ns);  // the world goes on whatever the driver reports
      station->step(now_ns);
    }
  }
  std::uint64_t feedback_sent() const { return link.counters().sent; }
};
}  // namespace

TEST(RemoteStationFaults, AFailedTactileReadSkipsTheCheckerAndIsCounted) {
  Rig r;
  r.run_for(0.5);
  const auto writes_before = r.hand.target_writes;
  const auto fb_before = r.feedback_sent();
  r.hand.fail_tactile = true;
  r.run_for(0.5);  // 10 Checker periods of 50 ms
  EXPECT_EQ(r.hand.target_writes, writes_before) << "a setpoint was computed from no tactile frame";
  EXPECT_GE(r.station->hand_errors(), 10u);
  EXPECT_NEAR(static_cast<double>(r.feedback_sent() - fb_before), 50.0, 2.0);  // feedback every 10 ms still
  r.hand.fail_tactile = false;
  r.run_for(0.2);
  EXPECT_GT(r.hand.target_writes, writes_before);  // the Checker runs again
}

TEST(RemoteStationFaults, AFailedJointReadAlsoSkipsTheChecker) {
  Rig r;
  r.run_for(0.3);
  const auto writes_before = r.hand.target_writes;
  r.hand.fail_joints = true;
  r.run_for(0.3);
  EXPECT_EQ(r.hand.target_writes, writes_before);
  EXPECT_GE(r.station->hand_errors(), 5u);
}

TEST(RemoteStationFaults, FailedServoCyclesAndTargetWritesAreCounted) {
  Rig r;
  r.hand.fail_cycle = true;
  r.run_for(0.1);
  EXPECT_GE(r.station->hand_errors(), 100u);  // one per 1 ms servo tick
  const auto errors = r.station->hand_errors();
  r.hand.fail_cycle = false;
  r.hand.fail_targets = true;
  r.run_for(0.3);
  EXPECT_GT(r.hand.target_writes_refused, 0);
  EXPECT_EQ(r.station->hand_errors() - errors, static_cast<std::uint64_t>(r.hand.target_writes_refused));
}

TEST(RemoteStationFaults, APadThatLosesTheObjectLeavesHoldingWithinTwoHundredMilliseconds) {
  Rig r;
  for (int i = 0; i < 100 && r.station->status().grasp != protocol::GraspState::kHolding; ++i) r.run_for(0.1);
  ASSERT_EQ(r.station->status().grasp, protocol::GraspState::kHolding);
  r.run_for(0.5);
  r.hand.blank_right_pad = true;
  const std::int64_t lost_at = r.now_ns;
  while (r.station->status().grasp == protocol::GraspState::kHolding && r.now_ns - lost_at < s_to_ns(1.0)) {
    r.run_for(0.001);
  }
  EXPECT_EQ(r.station->status().grasp, protocol::GraspState::kLost);
  EXPECT_LE(r.now_ns - lost_at, s_to_ns(0.2)) << "holding while a pad touches nothing";
  EXPECT_TRUE(r.station->status().b);
  EXPECT_EQ(r.station->status().b_cause, remote::BCause::kNoContact);
  r.run_for(0.05);
  EXPECT_TRUE(r.station->status().flags & protocol::kFlagCauseNoContact) << "the operator is told why";
  r.hand.blank_right_pad = false;
  r.run_for(0.3);
  EXPECT_EQ(r.station->status().grasp, protocol::GraspState::kHolding) << "back once both pads touch again";
}

// Issue #25: one Checker decision per tactile frame, none on a stale one, and a latched hand
// fault that the operator sees and that moves nothing until the driver re-arms.
TEST(RemoteStationFaults, TheCheckerNeverDecidesTwiceOnOneFrame) {
  Rig r;
  r.run_for(1.0);
  const auto writes = r.hand.target_writes;
  const auto reused = r.station->frames_reused();
  r.hand.freeze_tactile = true;  // a driver whose frames stopped, while it still answers
  r.run_for(0.5);
  EXPECT_EQ(r.hand.target_writes, writes) << "a second decision on the same frame";
  EXPECT_GE(r.station->frames_reused() - reused, 9u);
  r.hand.freeze_tactile = false;
  r.run_for(0.2);
  EXPECT_GT(r.hand.target_writes, writes);
}

TEST(RemoteStationFaults, AFrameOlderThanTheBoundIsNotDecidedOn) {
  Rig r;
  r.run_for(1.0);
  const auto writes = r.hand.target_writes;
  r.hand.tactile_age_ns = 150 * kNsPerMs;  // frames arrive 150 ms late (bound 100 ms)
  r.run_for(0.5);
  EXPECT_EQ(r.hand.target_writes, writes);
  EXPECT_GE(r.station->status().stale_frames, 9u);
  r.hand.tactile_age_ns = 20 * kNsPerMs;
  r.run_for(0.2);
  EXPECT_GT(r.hand.target_writes, writes);
}

TEST(RemoteStationFaults, ALatchedHandFaultIsBothWaysBAndTheOperatorSeesIt) {
  Rig r;
  r.run_for(3.0);  // grasp acquired
  ASSERT_EQ(r.station->status().grasp, protocol::GraspState::kHolding);
  const auto writes = r.hand.target_writes;
  const auto errors = r.station->hand_errors();
  r.hand.latched_fault = true;
  r.run_for(0.011);  // one channel period
  r.local.service(r.now_ns);
  const auto& fb = r.local.receiver().newest();
  EXPECT_TRUE(fb.flags & protocol::kFlagHandFault) << "the feedback does not carry the fault";
  EXPECT_EQ(fb.b, 1);
  EXPECT_FALSE(fb.flags & (protocol::kFlagRefusedPositive | protocol::kFlagRefusedNegative)) << "a one-sided wall";
  EXPECT_STREQ(protocol::b_cause_name(fb.flags), "hand_fault");
  r.run_for(1.0);
  EXPECT_EQ(r.hand.target_writes, writes) << "the station moved the hand while it was faulted";
  EXPECT_EQ(r.station->hand_errors(), errors) << "a latched fault counted as per-cycle errors";
  EXPECT_EQ(r.station->status().hand_faults, 1u);
  r.hand.latched_fault = false;  // the driver re-armed
  r.run_for(0.011);
  EXPECT_EQ(r.hand.target_writes, writes + 1) << "the last setpoint is posted again on the re-arm";
  r.local.service(r.now_ns);
  EXPECT_FALSE(r.local.receiver().newest().flags & protocol::kFlagHandFault);
  r.run_for(0.5);
  EXPECT_GT(r.hand.target_writes, writes + 1) << "the Checker did not resume";
}
