#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "telemanip/common/units.hpp"
#include "telemanip/remote/contact_estimator.hpp"
#include "telemanip/remote/finger_kinematics.hpp"
#include "telemanip/remote/sdh2_geometry.hpp"
#include "telemanip/sim/tactile_synthesizer.hpp"

using telemanip::kDegToRad;

using namespace telemanip::remote;
using namespace telemanip::sim;
using Eigen::Vector2d;

namespace {}

TEST(FingerKinematics, StraightFingerTipPosition) {
  // q = 0: the pad surface point of row 1 is 10 mm inward of the link axis.
  const Vector2d p = distal_to_world(FingerSide::kLeft, {0, 0}, pad_point_in_distal(0.0));
  EXPECT_NEAR(p.x(), -0.033 + 0.010, 1e-12);
  EXPECT_NEAR(p.y(), 0.017 + 0.0865 + 0.020, 1e-12);
  const Vector2d r = distal_to_world(FingerSide::kRight, {0, 0}, pad_point_in_distal(0.0));
  EXPECT_NEAR(r.x(), -p.x(), 1e-12);  // mirror image
  EXPECT_NEAR(r.y(), p.y(), 1e-12);
}

TEST(FingerKinematics, PositiveFlexionBendsTowardTheOtherFinger) {
  const Vector2d ab = pad_point_in_distal(0.03);
  EXPECT_GT(distal_to_world(FingerSide::kLeft, {10 * kDegToRad, 0}, ab).x(),
            distal_to_world(FingerSide::kLeft, {0, 0}, ab).x());
  EXPECT_LT(distal_to_world(FingerSide::kRight, {10 * kDegToRad, 0}, ab).x(),
            distal_to_world(FingerSide::kRight, {0, 0}, ab).x());
}

TEST(FingerKinematics, IkInvertsFkOnBothSidesAndPicksTheNearBranch) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> q(-60 * kDegToRad, 60 * kDegToRad), s(0.0, sdh2::kPadLength_m);
  for (int i = 0; i < 500; ++i) {
    for (auto side : {FingerSide::kLeft, FingerSide::kRight}) {
      const JointPair q0{q(rng), q(rng)};
      const Vector2d ab = pad_point_in_distal(s(rng));
      const Vector2d target = distal_to_world(side, q0, ab);
      const auto ik = finger_ik(side, target, ab, q0, 0.0);
      ASSERT_EQ(ik.status, IkStatus::kOk);
      EXPECT_NEAR(ik.q.proximal_rad, q0.proximal_rad, 1e-9);
      EXPECT_NEAR(ik.q.distal_rad, q0.distal_rad, 1e-9);
    }
  }
}

TEST(FingerKinematics, IkDistinguishesNoSolutionFromOutsideLimits) {
  const Vector2d ab = pad_point_in_distal(0.02);
  const auto far = finger_ik(FingerSide::kLeft, {0.5, 0.5}, ab, {0, 0}, 0.0);
  EXPECT_EQ(far.status, IkStatus::kNoSolution);
  // Reachable geometrically only with the distal joint at 85 deg: outside a 10 deg margin.
  const JointPair bent{0.0, 85 * kDegToRad};
  const Vector2d target = distal_to_world(FingerSide::kLeft, bent, ab);
  EXPECT_EQ(finger_ik(FingerSide::kLeft, target, ab, bent, 0.0).status, IkStatus::kOk);
  EXPECT_EQ(finger_ik(FingerSide::kLeft, target, ab, bent, 10 * kDegToRad).status, IkStatus::kOutsideLimits);
}

TEST(FingerKinematics, WorldDistalRoundTrip) {
  const JointPair q{12 * kDegToRad, -7 * kDegToRad};
  const Vector2d ab(0.004, 0.05);
  for (auto side : {FingerSide::kLeft, FingerSide::kRight}) {
    const Vector2d back = world_to_distal(side, q, distal_to_world(side, q, ab));
    EXPECT_NEAR((back - ab).norm(), 0.0, 1e-12);
  }
  for (double s : {0.005, 0.017, 0.03, 0.044}) EXPECT_NEAR(pad_arc_length_of(pad_point_in_distal(s)), s, 1e-12);
}

TEST(TactilePad, LayoutIsThePapersSixtyEightTexels) {
  const auto& t = texel_layout();
  int per_row[13] = {};
  for (const auto& x : t) ++per_row[x.row];
  for (int r = 0; r < 8; ++r) EXPECT_EQ(per_row[r], 6) << r;
  for (int r = 8; r < 13; ++r) EXPECT_EQ(per_row[r], 4) << r;
  EXPECT_NEAR(t[0].centre.s_m, 0.0017, 1e-12);
  EXPECT_NEAR(t[1].centre.w_m - t[0].centre.w_m, 0.0034, 1e-12);
  EXPECT_EQ(texel_at(-0.001, 0), -1);
  EXPECT_EQ(texel_at(0.030, 0.008), -1);  // row 9 is only 4 wide (+-6.8 mm)
  EXPECT_GE(texel_at(0.010, 0.008), 0);
}

TEST(TactilePad, ForceSumEqualsAppliedForceBelowSaturation) {
  TactileSynthesizer synth;
  for (double f : {0.5, 2.0, 5.0, 8.0}) {
    TactileFrame frame;
    const PadContact c{{0.020, 0.0005}, f};
    synth.synthesize({&c, 1}, frame);
    const auto e = estimate_contact(frame);
    ASSERT_TRUE(e.valid);
    // Quantisation: <= 0.5 LSB per texel, and texels at or under the threshold are ignored.
    EXPECT_NEAR(e.force_n, f, 0.02 + 0.01 * f) << f;
  }
}

TEST(TactilePad, SaturatesAtThreeNewtonsPerTexel) {
  TactileSynthesizer synth(PatchModel{0.0005, 0.0});  // a tiny patch: all force in one texel
  TactileFrame frame;
  const PadContact c{{0.0017, 0.0017}, 10.0};
  synth.synthesize({&c, 1}, frame);
  const auto e = estimate_contact(frame);
  EXPECT_NEAR(e.force_n, 3.0, 1e-9);
  EXPECT_EQ(*std::max_element(frame.raw.begin(), frame.raw.end()), kTexelMaxRaw);
}

TEST(TactilePad, BarycentreTracksAKnownContactWithinAFractionOfThePitch) {
  TactileSynthesizer synth(PatchModel{0.0035, 2.0}, 9);  // with noise
  double worst = 0.0;
  for (double s = 0.006; s <= 0.040; s += 0.0013) {
    for (double w = -0.003; w <= 0.003; w += 0.0011) {
      TactileFrame frame;
      const PadContact c{{s, w}, 5.0};
      synth.synthesize({&c, 1}, frame);
      const auto e = estimate_contact(frame);
      ASSERT_TRUE(e.valid);
      worst = std::max({worst, std::abs(e.at.s_m - s), std::abs(e.at.w_m - w)});
    }
  }
  EXPECT_LT(worst, 0.25 * sdh2::kTexelPitch_m);
}

TEST(TactilePad, NoContactIsNotValid) {
  TactileSynthesizer synth;
  TactileFrame frame;
  synth.synthesize({}, frame);
  EXPECT_FALSE(estimate_contact(frame).valid);
}
