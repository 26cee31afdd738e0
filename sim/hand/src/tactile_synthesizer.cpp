#include "telemanip/sim/tactile_synthesizer.hpp"

#include <algorithm>
#include <cmath>

#include "telemanip/common/units.hpp"

namespace telemanip::sim {

using remote::kTexelFullScale_N;
using remote::kTexelMaxRaw;
using remote::kTexels;
using remote::texel_nearest;

TactileSynthesizer::TactileSynthesizer(PatchModel model, std::uint64_t seed) : model_(model), rng_(seed) {
  // Polar sampling of the unit patch: 16 rings x 32 angles, weights = pressure x ring area.
  constexpr int kRings = 16, kAngles = 32;
  double total = 0.0;
  for (int i = 0; i < kRings; ++i) {
    const double r0 = static_cast<double>(i) / kRings, r1 = static_cast<double>(i + 1) / kRings;
    const double r = 0.5 * (r0 + r1);
    const double area = kPi * (r1 * r1 - r0 * r0) / kAngles;
    const double pressure = std::sqrt(std::max(0.0, 1.0 - r * r));
    for (int j = 0; j < kAngles; ++j) {
      const double a = 2.0 * kPi * (j + 0.5 * (i % 2)) / kAngles;
      samples_[static_cast<std::size_t>(i * kAngles + j)] = {r * std::cos(a), r * std::sin(a), pressure * area};
      total += pressure * area;
    }
  }
  for (auto& s : samples_) s.weight /= total;
}

void TactileSynthesizer::synthesize(std::span<const PadContact> contacts, TactileFrame& frame) {
  force_.fill(0.0);
  // The patch grows with the pad's whole load, not with each contact's share of it: a line
  // contact split into one contact per pad column is one elongated patch, as wide in s as a
  // point contact of the same total force.
  double total_n = 0.0;
  for (const auto& c : contacts) total_n += c.normal_force_n > 0.0 ? c.normal_force_n : 0.0;
  const double radius = model_.radius_at_5n_m * std::cbrt(total_n / 5.0);
  for (const auto& c : contacts) {
    if (!(c.normal_force_n > 0.0)) continue;
    for (const auto& s : samples_) {
      // The pad ends where its texels end (the collision pieces do too), so the part of a
      // patch that overhangs an edge is pressed into the texels along that edge.
      const int t = texel_nearest(c.at.s_m + radius * s.u, c.at.w_m + radius * s.v);
      force_[static_cast<std::size_t>(t)] += c.normal_force_n * s.weight;
    }
  }
  for (int i = 0; i < kTexels; ++i) {
    double raw = force_[static_cast<std::size_t>(i)] / kTexelFullScale_N * kTexelMaxRaw;
    if (model_.noise_raw > 0.0) raw += model_.noise_raw * noise_(rng_);
    frame.raw[static_cast<std::size_t>(i)] =
        static_cast<std::uint16_t>(std::clamp(std::lround(raw), 0L, static_cast<long>(kTexelMaxRaw)));
  }
}

}  // namespace telemanip::sim
