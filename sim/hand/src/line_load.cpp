#include "line_load.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstddef>

namespace telemanip::sim {

namespace {

// Keeps, between kept columns lo and hi, the column departing most from their chord, while
// it departs by more than tolerance_m (Douglas-Peucker on the depth along the line).
void keep_bends(std::span<const double> depth_m, int lo, int hi, double tolerance_m, std::uint32_t& kept) {
  if (hi - lo < 2) return;
  int worst = -1;
  double worst_m = tolerance_m;
  for (int k = lo + 1; k < hi; ++k) {
    const double t = static_cast<double>(k - lo) / (hi - lo);
    const double chord = depth_m[static_cast<std::size_t>(lo)] +
                         t * (depth_m[static_cast<std::size_t>(hi)] - depth_m[static_cast<std::size_t>(lo)]);
    const double off = std::abs(depth_m[static_cast<std::size_t>(k)] - chord);
    if (off > worst_m) {
      worst_m = off;
      worst = k;
    }
  }
  if (worst < 0) return;
  kept |= 1u << worst;
  keep_bends(depth_m, lo, worst, tolerance_m, kept);
  keep_bends(depth_m, worst, hi, tolerance_m, kept);
}

// The sum of (t_k - 1/2)^2 over n columns at t_k = k / (n - 1): the second moment of a line's
// columns about its middle, in units of the line's length squared.
double spread_about_middle(std::size_t n) {
  double sum = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / static_cast<double>(n - 1);
    sum += (t - 0.5) * (t - 0.5);
  }
  return sum;
}

}  // namespace

std::uint32_t line_contact_columns(std::span<const double> depth_m, std::uint32_t touching) {
  const int n = static_cast<int>(depth_m.size());
  std::uint32_t kept = 0;
  for (int k = 0; k < n;) {
    if (!(touching >> k & 1u)) {
      ++k;
      continue;
    }
    int end = k;  // the run k..end
    double deepest_m = depth_m[static_cast<std::size_t>(k)];
    while (end + 1 < n && (touching >> (end + 1) & 1u)) {
      ++end;
      deepest_m = std::max(deepest_m, depth_m[static_cast<std::size_t>(end)]);
    }
    kept |= 1u << k | 1u << end;
    keep_bends(depth_m, k, end, kLineDepthTolerance * deepest_m, kept);
    k = end + 1;
  }
  return kept;
}

double line_end_fraction(int n) {
  if (n < 3) return 0.0;
  return 0.5 - std::sqrt(spread_about_middle(static_cast<std::size_t>(n)) / n);
}

void spread_segment_load(double f_first_n, double f_last_n, std::span<double> share_n) {
  const std::size_t n = share_n.size();
  assert(n >= 2);
  const double total = std::max(0.0, f_first_n) + std::max(0.0, f_last_n);
  std::fill(share_n.begin(), share_n.end(), 0.0);
  if (!(total > 0.0)) return;
  // Columns at t_k = k / (n - 1); the ends' centre of pressure is t* = f_last / total.
  const double t_star = std::max(0.0, f_last_n) / total;
  const double last = static_cast<double>(n - 1);
  auto t = [last](std::size_t k) { return static_cast<double>(k) / last; };
  const double spread2 = spread_about_middle(n);
  // A linear density f_k = total/n + slope (t_k - 1/2) has its centre at 1/2 + slope spread2 / total,
  // and stays >= 0 while its centre is within reach of 1/2.
  const double reach = 2.0 * spread2 / static_cast<double>(n);
  const double offset = t_star - 0.5;
  auto linear = [&](double centre_offset, double weight) {
    const double slope = total * centre_offset / spread2;
    for (std::size_t k = 0; k < n; ++k)
      share_n[k] += weight * std::max(0.0, total / static_cast<double>(n) + slope * (t(k) - 0.5));
  };
  if (offset >= -reach && offset <= reach) {
    linear(offset, 1.0);
    return;
  }
  // Beyond reach: the steepest density (centre 1/2 -+ reach) mixed with the heavy end's point,
  // in the share that puts the centre at t*.
  const bool heavy_first = offset < 0.0;
  const double edge = heavy_first ? 0.5 - reach : 0.5 + reach;  // the steepest density's centre
  const double end = heavy_first ? 0.0 : 1.0;
  const double weight = (t_star - end) / (edge - end);
  linear(heavy_first ? -reach : reach, weight);
  share_n[heavy_first ? 0 : n - 1] += (1.0 - weight) * total;
}

}  // namespace telemanip::sim
