// Closed loop in virtual time, in process, no network: the real RemoteStation (MuJoCo hand,
// tactile synthesis, contact estimate, Checker, eq. 15) following scripted gamma^l commands.
#include <cmath>

#include "telemanip/common/units.hpp"

#include <gtest/gtest.h>

#include "remote_harness.hpp"

using telemanip::kDegToRad;

using namespace telemanip;

namespace {

struct LegResult {
  // Mean over the leg's last second: eq. 15 closes the loop with a small limit cycle (its
  // over-reading multiplies the loop gain), so "reached" is judged on the settled average.
  double gamma_r_end_deg;
  double true_end_deg;
  double b_first_t_s = NAN;
  double true_change_while_b_deg = 0.0;
  bool b_end;
};

LegResult leg(test::RemoteHarness& h, double duration_s, double gamma_l_deg) {
  const std::size_t first = h.samples.size();
  h.run_until(h.now_s() + duration_s, [&](double) { return gamma_l_deg * kDegToRad; });
  LegResult r{0.0, 0.0, NAN, 0.0, h.status().b};
  double true_at_b = NAN;
  int settled = 0;
  for (std::size_t i = first; i < h.samples.size(); ++i) {
    const auto& s = h.samples[i].status;
    if (h.samples[i].t_s > h.now_s() - 1.0) {
      r.gamma_r_end_deg += s.gamma_r_rad / kDegToRad;
      r.true_end_deg += s.gamma_true_rad / kDegToRad;
      ++settled;
    }
    if (s.b && std::isnan(true_at_b)) {
      true_at_b = s.gamma_true_rad / kDegToRad;
      r.b_first_t_s = h.samples[i].t_s;
    }
    if (!std::isnan(true_at_b)) {
      r.true_change_while_b_deg =
          std::max(r.true_change_while_b_deg, std::abs(s.gamma_true_rad / kDegToRad - true_at_b));
    }
  }
  r.gamma_r_end_deg /= settled;
  r.true_end_deg /= settled;
  return r;
}
}  // namespace

class ShippedObject : public ::testing::TestWithParam<const char*> {};

TEST_P(ShippedObject, FollowsHoldsAtTheWallAndComesBack) {
  test::RemoteHarness h(GetParam());
  ASSERT_TRUE(h.acquire(10.0)) << "grasp not acquired";
  const std::size_t holding_from = h.samples.size();

  // +-5 deg of estimate lies inside every shipped object's reach (README reach table).
  const auto up = leg(h, 8.0, +5.0);
  EXPECT_NEAR(up.gamma_r_end_deg, 5.0, 0.5);
  // The object really turned, the same way, by the share of the estimate that eq. 15's
  // over-reading (3.4-5.9x for the shipped objects, README reach table) leaves: judged on the
  // simulator's true angle, between 10 % and 100 % of the commanded estimate.
  EXPECT_GT(up.true_end_deg, 0.1 * 5.0);
  EXPECT_LT(up.true_end_deg, 5.0);
  const auto down = leg(h, 8.0, -5.0);
  EXPECT_NEAR(down.gamma_r_end_deg, -5.0, 0.5);
  EXPECT_LT(down.true_end_deg, -0.1 * 5.0);
  EXPECT_GT(down.true_end_deg, -5.0);
  // Going +5 and -5 turns the object by about the same amount each way.
  EXPECT_NEAR(up.true_end_deg, -down.true_end_deg, 0.5 * up.true_end_deg);

  const auto wall = leg(h, 8.0, +60.0);
  ASSERT_FALSE(std::isnan(wall.b_first_t_s)) << "B never rose on a command beyond reach";
  EXPECT_TRUE(wall.b_end);
  EXPECT_LT(wall.true_change_while_b_deg, 1.0) << "the object moved while B = 1";

  const auto back = leg(h, 8.0, 0.0);
  EXPECT_FALSE(back.b_end) << "a movement back toward a valid angle must be accepted";
  EXPECT_NEAR(back.gamma_r_end_deg, 0.0, 0.5);
  EXPECT_NEAR(back.true_end_deg, 0.0, 0.5);

  int in_band = 0, n = 0;
  bool dropped = false;
  for (std::size_t i = holding_from; i < h.samples.size(); ++i) {
    const auto& s = h.samples[i].status;
    ++n;
    in_band += std::abs(s.f_k_n - 5.0) <= 1.5;
    dropped |= s.dropped;
  }
  EXPECT_GE(static_cast<double>(in_band) / n, 0.95) << "f_k outside f_d +- 1.5 N too often";
  EXPECT_FALSE(dropped);
}

INSTANTIATE_TEST_SUITE_P(Objects, ShippedObject,
                         ::testing::Values("box40", "box_heavy", "box_slippery", "cylinder_r20", "ellipsoid_25x18",
                                           "prism_hex", "sphere_r15", "cylinder_plastic"));
// box_polished and prism_smooth (mu 0.3) are not here: driven into a slip at the full step rate
// with no delay, the slip correction falls 2-3 deg short and the last leg ends that far from 0
// (README "Known limits"); under the paper delay they meet the bars (test_contact_truth.py).
