#include "telemanip/remote/tactile_layout.hpp"

#include <algorithm>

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

}  // namespace telemanip::remote
