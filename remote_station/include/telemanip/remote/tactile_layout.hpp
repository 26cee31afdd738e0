#pragma once
// The SDH2 distal tactile pad's geometry: 68 texels in 13 rows (rows 1-5 planar, 6 wide; rows
// 6-8 curved, 6 wide; rows 9-13 curved, 4 wide), 3.4 mm pitch, 12-bit values with 4095 = 3 N.
// The frame type itself is the device layer's (devices/hand.hpp); the contact estimator
// (contact_estimator.hpp) and the simulator's synthesiser (sim/tactile_synthesizer.hpp) both
// read the layout from here.
#include <array>

#include "telemanip/devices/hand.hpp"
#include "telemanip/remote/finger_kinematics.hpp"

namespace telemanip::remote {

using devices::kTexelFullScale_N;
using devices::kTexelMaxRaw;
using devices::kTexels;
using devices::TactileFrame;

struct Texel {
  int row = 0;      // 0..12 (row 1 of the paper = 0)
  int column = 0;   // 0..5 or 0..3
  PadPoint centre;  // s, w of the texel centre [m]
};

// The 68 texels in row-major order.
const std::array<Texel, kTexels>& texel_layout();
// Index of the texel covering (s, w), or -1 where there is none.
int texel_at(double s_m, double w_m);
// Index of the texel nearest to (s, w): the point is first clamped into the sensing area.
int texel_nearest(double s_m, double w_m);

}  // namespace telemanip::remote
