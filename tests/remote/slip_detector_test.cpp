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
