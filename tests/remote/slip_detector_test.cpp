// The tactile slip detector on synthetic frame sequences (30 fps stamps, normals in rad).
#include "telemanip/remote/slip_detector.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "telemanip/common/units.hpp"

using telemanip::kDegToRad;
using namespace telemanip::remote;

namespace {
constexpr std::int64_t kFrameNs = 33'333'333;  // 30 fps

// Feeds frames where the object's faces turn by follow x the steps estimate, the hand rotating
// at rate_deg per frame, for n frames; returns the first slip verdict (or the last verdict).
struct Feeder {
  SlipDetector det;
  std::int64_t t_ns = 0;
  double steps_deg = 0.0, psi_deg = 0.0;
  SlipVerdict frame(double d_steps_deg, double d_psi_deg, double beta_rad = 0.3, double psi_jitter_deg = 0.0) {
    steps_deg += d_steps_deg;
    psi_deg += d_psi_deg;
    t_ns += kFrameNs;
    const double p = (psi_deg + psi_jitter_deg) * kDegToRad;
    return det.observe(t_ns, {p, p}, beta_rad, steps_deg * kDegToRad);
  }
  // A grasp that followed the hand 4 deg out and back at 0.8 deg of normal per deg (k ~ 0.8).
  void learn_following() {
    for (int i = 0; i < 40; ++i) frame(0.1, 0.08, 0.05);
    for (int i = 0; i < 40; ++i) frame(-0.1, -0.08, 0.05);
    for (int i = 0; i < 40; ++i) frame(0.1, 0.08, 0.05);
  }
};
}  // namespace

TEST(SlipDetector, LearnsHowTheNormalsFollowTheObject) {
  Feeder f;
  f.learn_following();
  EXPECT_NEAR(f.det.follow_ratio(), 0.8, 0.05);
}

TEST(SlipDetector, AnObjectThatFollowsRaisesNoAlarm) {
  Feeder f;
  f.learn_following();
  for (int i = 0; i < 300; ++i) EXPECT_FALSE(f.frame(0.15, 0.12).slip) << i;
}

TEST(SlipDetector, AnObjectThatStopsWhileTheHandTurnsIsASlip) {
  Feeder f;
  f.learn_following();
  int frames = 0;
  SlipVerdict v;
  while (!v.slip && frames < 100) {
    v = f.frame(0.15, 0.0);  // the hand turns 0.15 deg per frame, the faces stay
    ++frames;
  }
  ASSERT_TRUE(v.slip);
  EXPECT_LT(v.direction, 0.0);  // the object fell behind a positive push
  EXPECT_LT(v.lost_rad, -1.0 * kDegToRad);
  // Creep rule at 1.5 deg of residual: 0.12 deg per frame of residual (0.8 x 0.15), the median lags one frame.
  EXPECT_LE(frames, 16);
}

TEST(SlipDetector, AnObjectThatSnapsBackIsASlipWithinTwoHundredMilliseconds) {
  Feeder f;
  f.learn_following();
  for (int i = 0; i < 10; ++i) f.frame(0.15, 0.12);
  int frames = 0;
  SlipVerdict v;
  while (!v.slip && frames < 30) {
    v = f.frame(0.15, -0.5);  // turning back at 15 deg/s against the push
    ++frames;
  }
  ASSERT_TRUE(v.slip);
  EXPECT_LE(frames * kFrameNs, 200'000'000);
}

TEST(SlipDetector, TexelFlickerOfTwoDegreesIsNoSlip) {
  // The sensed normal jumping between two places on the pad (measured: up to 1.8 deg), both ways.
  Feeder f;
  f.learn_following();
  for (int i = 0; i < 300; ++i) {
    const double jitter = (i % 7 == 3 || i % 11 == 5) ? 1.8 : 0.0;
    EXPECT_FALSE(f.frame(0.15, 0.12, 0.3, jitter).slip) << i;
  }
}

TEST(SlipDetector, AStillHandNeverRaisesAnAlarm) {
  Feeder f;
  f.learn_following();
  for (int i = 0; i < 20; ++i) f.frame(0.15, 0.12);
  for (int i = 0; i < 300; ++i) EXPECT_FALSE(f.frame(0.0, (i % 2 ? 1.0 : -1.0) * 0.9).slip) << i;
}

TEST(SlipDetector, RoundObjectsAndContactsFarFromTheConeAreNotWatched) {
  Feeder round;  // normals turning against the object (the cylinder measured: k ~ -0.6)
  for (int i = 0; i < 80; ++i) round.frame(0.1, -0.06, 0.05);
  EXPECT_LT(round.det.follow_ratio(), 0.0);
  for (int i = 0; i < 100; ++i) {
    const auto v = round.frame(0.15, 0.0, 0.3);
    EXPECT_FALSE(v.watching);
    EXPECT_FALSE(v.slip);
  }
  Feeder flat;
  flat.learn_following();
  for (int i = 0; i < 100; ++i) EXPECT_FALSE(flat.frame(0.15, 0.0, 0.05).slip);  // beta 0.05 rad: inside any cone
}

TEST(SlipDetector, AfterASlipTheReferenceMovesAndTheCorrectionIsTaken) {
  Feeder f;
  f.learn_following();
  SlipVerdict v;
  while (!v.slip) v = f.frame(0.15, 0.0);
  f.steps_deg += v.lost_rad / kDegToRad;  // the station re-bases the steps estimate
  f.det.steps_moved(v.lost_rad);
  for (int i = 0; i < 100; ++i) EXPECT_FALSE(f.frame(0.15, 0.12).slip) << i;
}

// Found on a 44 mm box at mu 0.5 (tools/slip_grid.py): the object slid 2 deg back while the
// hand rotated, the Checker refused the next step, and the object settled behind the hand
// with the hand still. k fitted to the levels of all in-cone frames read that offset between
// two in-cone stretches as a slope (k 0.96 -> below 0.3) and the detector stood down for the
// rest of the grasp. Fitted to frame-to-frame increments, an offset is no slope.
TEST(SlipDetector, AnOffsetBetweenInConeStretchesDoesNotTeachThatTheNormalsStopFollowing) {
  Feeder f;
  f.learn_following();
  const double before = f.det.follow_ratio();
  for (int round = 0; round < 6; ++round) {
    // Out past the cone's edge, where the object falls 2 deg behind unseen (a slip below the
    // thresholds), then back inside with the same ratio as before, and out again.
    for (int i = 0; i < 20; ++i) f.frame(0.1, 0.08, 0.3);
    f.frame(0.0, -2.0, 0.3);
    for (int i = 0; i < 40; ++i) f.frame(-0.1, -0.08, 0.05);
    for (int i = 0; i < 20; ++i) f.frame(0.1, 0.08, 0.05);
  }
  EXPECT_NEAR(f.det.follow_ratio(), before, 0.05);
  EXPECT_TRUE(f.frame(0.1, 0.08, 0.3).watching);
}

// The same box: the residual crossed the creep threshold 50 ms after the Checker had refused
// the next step at the cone's edge. A hand that rotated within creep_window_s still counts.
TEST(SlipDetector, ASlipThatShowsInFullJustAfterTheHandStoppedIsStillASlip) {
  Feeder f;
  f.learn_following();
  for (int i = 0; i < 10; ++i) f.frame(0.15, 0.12);
  for (int i = 0; i < 5; ++i) ASSERT_FALSE(f.frame(0.15, -0.05).slip);  // falling behind, under both rules
  SlipVerdict v;
  int frames = 0;
  while (!v.slip && frames < 15) {
    v = f.frame(0.0, -0.06);  // the hand stopped; the object keeps sliding back for a while
    ++frames;
  }
  ASSERT_TRUE(v.slip);
  EXPECT_LT(v.direction, 0.0);
  EXPECT_GT(frames * kFrameNs, 200'000'000) << "this case must test beyond the fast rule's window";
  EXPECT_LE(frames * kFrameNs, 500'000'000);
}

// box_heavy (mu 1.0, pd-damping, seed 7): at the cone's edge one contact rocked onto its pad's
// edge and that pad's normal fell 3.5 deg behind while the other stayed on the true angle.
// Nothing slid. A slip turns the object between both pads, so one normal alone is no slip.
TEST(SlipDetector, OneNormalFallingBehindAloneIsNoSlip) {
  SlipDetector det;
  std::int64_t t = 0;
  double steps = 0.0, psi = 0.0;
  for (int i = 0; i < 120; ++i) {  // learn k ~ 0.8 out and back
    const double s = i < 40 || i >= 80 ? 1.0 : -1.0;
    steps += 0.1 * s;
    psi += 0.08 * s;
    det.observe(t += kFrameNs, {psi * kDegToRad, psi * kDegToRad}, 0.05, steps * kDegToRad);
  }
  double lagging = psi;
  for (int i = 0; i < 60; ++i) {
    steps += 0.15;
    psi += 0.12;
    lagging += i < 20 ? -0.2 : 0.12;  // one pad's normal falls 4 deg behind, then follows again
    const auto v = det.observe(t += kFrameNs, {psi * kDegToRad, lagging * kDegToRad}, 0.3, steps * kDegToRad);
    EXPECT_FALSE(v.slip) << i;
  }
  // Both falling behind by the same is the slip it is.
  SlipVerdict v;
  for (int i = 0; i < 30 && !v.slip; ++i) {
    steps += 0.15;
    psi -= 0.2;
    lagging -= 0.2;
    v = det.observe(t += kFrameNs, {psi * kDegToRad, lagging * kDegToRad}, 0.3, steps * kDegToRad);
  }
  EXPECT_TRUE(v.slip);
}

// A 44 mm box at mu 0.4 (tools/slip_grid.py): after the alarm the Checker refused the next step
// and the object went on sliding 0.4 deg the same way with the hand still. No second alarm,
// but the slide is reported (settled) so that gamma^r follows it; a still hand's flicker is not.
TEST(SlipDetector, AfterASlipTheFurtherSlideWithTheHandStillIsFollowedWithoutAnAlarm) {
  Feeder f;
  f.learn_following();
  SlipVerdict v;
  while (!v.slip) v = f.frame(0.15, 0.0);
  f.steps_deg += v.lost_rad / kDegToRad;
  f.det.steps_moved(v.lost_rad);
  double followed_deg = 0.0;
  for (int i = 0; i < 15; ++i) {  // 0.5 s: the object slides 0.6 deg more, the hand still
    const auto s = f.frame(0.0, -0.04);
    EXPECT_FALSE(s.slip) << i;
    if (s.settled) {
      EXPECT_LT(s.lost_rad, 0.0);
      followed_deg += s.lost_rad / kDegToRad;
      f.steps_deg += s.lost_rad / kDegToRad;
      f.det.steps_moved(s.lost_rad);
    }
  }
  // 0.6 deg of normal is 0.75 deg of steps at k = 0.8; the last move under the threshold may wait.
  EXPECT_NEAR(followed_deg, -0.75, 0.3);
  // Flicker both ways with the hand still, long after: nothing is followed.
  for (int i = 0; i < 60; ++i) f.frame(0.0, 0.0);
  for (int i = 0; i < 60; ++i) EXPECT_FALSE(f.frame(0.0, (i % 2 ? 1.0 : -1.0) * 0.5).settled) << i;
}
