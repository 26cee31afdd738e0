#include "telemanip/remote/tactile_pad.hpp"
#include "telemanip/common/units.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "telemanip/remote/sdh2_geometry.hpp"

namespace telemanip::remote {

using namespace sdh2;

namespace {
int row_width(int row) {
  return row < kPadWideRows ? kPadColumns : kPadColumns - 2;
}

std::array<Texel, kTexels> make_layout() {
  std::array<Texel, kTexels> t{};
  int i = 0;
  for (int r = 0; r < kPadRows; ++r) {
    const int w = row_width(r);
    for (int c = 0; c < w; ++c) {
      t[i].row = r;
      t[i].column = c;
      t[i].centre.s_m = (r + 0.5) * kTexelPitch_m;
      t[i].centre.w_m = (c - 0.5 * (w - 1)) * kTexelPitch_m;
      ++i;
    }
  }
  return t;
}

std::array<int, kPadRows> row_starts() {
  std::array<int, kPadRows> s{};
  int i = 0;
  for (int r = 0; r < kPadRows; ++r) {
    s[r] = i;
    i += row_width(r);
  }
  return s;
}
}  // namespace

const std::array<Texel, kTexels>& texel_layout() {
  static const auto layout = make_layout();
  return layout;
}

int texel_at(double s_m, double w_m) {
  static const auto starts = row_starts();
  if (s_m < 0.0 || s_m >= kPadLength_m) return -1;
  const int r = std::min(static_cast<int>(s_m / kTexelPitch_m), kPadRows - 1);
  const int w = row_width(r);
  const double c_f = w_m / kTexelPitch_m + 0.5 * w;
  if (c_f < 0.0 || c_f >= w) return -1;
  return starts[r] + static_cast<int>(c_f);
}

int texel_nearest(double s_m, double w_m) {
  constexpr double kInside = 1e-9;  // keeps a clamped point off the far boundary
  s_m = std::clamp(s_m, 0.0, kPadLength_m - kInside);
  const int r = std::min(static_cast<int>(s_m / kTexelPitch_m), kPadRows - 1);
  const double half = 0.5 * row_width(r) * kTexelPitch_m - kInside;
  return texel_at(s_m, std::clamp(w_m, -half, half));
}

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

ContactEstimate estimate_contact(const TactileFrame& frame, const EstimatorParams& p) {
  ContactEstimate e;
  double sum = 0.0, s_acc = 0.0, w_acc = 0.0;
  const auto& layout = texel_layout();
  for (int i = 0; i < kTexels; ++i) {
    const auto raw = frame.raw[static_cast<std::size_t>(i)];
    if (raw <= p.threshold_raw) continue;
    const double f = raw * (kTexelFullScale_N / kTexelMaxRaw);
    sum += f;
    s_acc += f * layout[static_cast<std::size_t>(i)].centre.s_m;
    w_acc += f * layout[static_cast<std::size_t>(i)].centre.w_m;
    ++e.active_texels;
  }
  e.force_n = sum;
  if (sum >= p.min_force_n) {
    e.valid = true;
    e.at.s_m = s_acc / sum;
    e.at.w_m = w_acc / sum;
  }
  return e;
}

}  // namespace telemanip::remote
