// The line contact's reduction to its ends, and its load given back to the columns
// (sim/hand/src/line_load.hpp).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numeric>
#include <random>
#include <span>
#include <vector>

#include "line_load.hpp"

namespace telemanip::sim {
namespace {

double centre_of(std::span<const double> f) {
  double m = 0.0, total = 0.0;
  for (std::size_t k = 0; k < f.size(); ++k) {
    m += f[k] * static_cast<double>(k) / static_cast<double>(f.size() - 1);
    total += f[k];
  }
  return m / total;
}

TEST(LineLoad, KeepsTotalAndCentreAndStaysNonNegativeForAnyEndForces) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> force(0.0, 6.0);
  for (std::size_t n = 2; n <= 6; ++n) {
    for (int trial = 0; trial < 2000; ++trial) {
      // Every fifth trial puts (almost) all the load on one end: the mixed branch.
      const double fa = trial % 5 == 0 ? 1e-3 * force(rng) : force(rng), fb = force(rng);
      std::vector<double> share(n);
      spread_segment_load(fa, fb, share);
      const double total = std::accumulate(share.begin(), share.end(), 0.0);
      EXPECT_NEAR(total, fa + fb, 1e-12 * (fa + fb)) << n;
      EXPECT_NEAR(centre_of(share), fb / (fa + fb), 1e-12) << n << " " << fa << " " << fb;
      for (double s : share) EXPECT_GE(s, 0.0);
    }
  }
}

TEST(LineLoad, EqualEndsSpreadEvenlyAndTwoColumnsStayAsTheyAre) {
  std::array<double, 6> share{};
  spread_segment_load(1.5, 1.5, share);
  for (double s : share) EXPECT_NEAR(s, 0.5, 1e-12);
  std::array<double, 2> two{};
  spread_segment_load(0.7, 2.1, two);
  EXPECT_NEAR(two[0], 0.7, 1e-12);
  EXPECT_NEAR(two[1], 2.1, 1e-12);
}

TEST(LineLoad, OneLoadedEndPutsEverythingThere) {
  std::array<double, 6> share{};
  spread_segment_load(3.0, 0.0, share);
  EXPECT_NEAR(share[0], 3.0, 1e-12);
  for (std::size_t k = 1; k < share.size(); ++k) EXPECT_NEAR(share[k], 0.0, 1e-12);
  spread_segment_load(0.0, 0.0, share);
  for (double s : share) EXPECT_EQ(s, 0.0);
}

// Two contacts at t and 1 - t with n / 2 columns each: the sum, first and second moment of n
// evenly spaced columns.
TEST(LineLoad, TheEndsSitWhereTheyHaveTheLinesMoments) {
  for (int n = 3; n <= 6; ++n) {
    const double t = line_end_fraction(n);
    double m2 = 0.0;
    for (int k = 0; k < n; ++k) m2 += std::pow(static_cast<double>(k) / (n - 1) - 0.5, 2);
    const double two = 2.0 * (0.5 * n) * std::pow(0.5 - t, 2);
    EXPECT_NEAR(two, m2, 1e-12) << n;
    EXPECT_GT(t, 0.0);
    EXPECT_LT(t, 0.5);
  }
  EXPECT_NEAR(line_end_fraction(6), 0.5 - std::sqrt(0.7 / 6.0), 1e-12);
}

std::uint32_t bits(std::initializer_list<int> ks) {
  std::uint32_t m = 0;
  for (int k : ks) m |= 1u << k;
  return m;
}

TEST(LineLoad, AFlatLineKeepsItsEndsOnly) {
  // A face tilted across the pad: depth linear in the column.
  const std::array<double, 6> tilted{40e-6, 44e-6, 48e-6, 52e-6, 56e-6, 60e-6};
  EXPECT_EQ(line_contact_columns(tilted, 0b111111u), bits({0, 5}));
  // The narrow rows: the outer columns end before the line's row.
  EXPECT_EQ(line_contact_columns(tilted, 0b011110u), bits({1, 4}));
  EXPECT_EQ(line_contact_columns(tilted, 0b000110u), bits({1, 2}));
  EXPECT_EQ(line_contact_columns(tilted, 0b000100u), bits({2}));
  EXPECT_EQ(line_contact_columns(tilted, 0u), 0u);
}

TEST(LineLoad, ACurvedLineKeepsWhereItsDepthBends) {
  // A cylinder of r = 100 mm across the pad, pressed 70 um at column 2.
  std::array<double, 6> d{};
  for (int k = 0; k < 6; ++k) {
    const double w = (k - 2) * 3.4e-3;
    d[static_cast<std::size_t>(k)] = 70e-6 - w * w / (2 * 0.1);
  }
  const std::uint32_t touching = bits({1, 2, 3});  // 58 um shallower one column away
  EXPECT_EQ(line_contact_columns(d, touching), bits({1, 2, 3}));
  // Two separate runs keep each run's ends.
  const std::array<double, 6> flat{50e-6, 50e-6, 50e-6, 50e-6, 50e-6, 50e-6};
  EXPECT_EQ(line_contact_columns(flat, bits({0, 1, 2, 4, 5})), bits({0, 2, 4, 5}));
  // A bend below the tolerance (a tenth of the deepest) is not kept.
  const std::array<double, 6> slight{50e-6, 52e-6, 54e-6, 54e-6, 52e-6, 50e-6};
  EXPECT_EQ(line_contact_columns(slight, 0b111111u), bits({0, 5}));
}

}  // namespace
}  // namespace telemanip::sim
