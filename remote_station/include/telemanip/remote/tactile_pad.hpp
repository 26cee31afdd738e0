#pragma once
// The SDH2 distal tactile pad: 68 texels in 13 rows (rows 1-5 planar, 6 wide; rows 6-8
// curved, 6 wide; rows 9-13 curved, 4 wide), 3.4 mm pitch, 12-bit values with 4095 = 3 N.
//
// Images are synthesised from contacts (pad position, normal force) with a Hertz-like
// contact-patch pressure model, p(r) ~ sqrt(1 - r^2/a^2), patch radius a growing with the
// cube root of the pad's total force; the patch is sampled and each sample's share of the
// force is added to the texel under it (the nearest texel where the patch overhangs the
// pad's edge), so the texel forces sum to the contact forces exactly below saturation.
// MuJoCo touch sensors are not used (PAPER-NOTES).
#include <array>
#include <cstdint>
#include <random>
#include <span>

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

struct PadContact {
  PadPoint at;
  double normal_force_n = 0.0;
};

struct PatchModel {
  double radius_at_5n_m = 0.0035;  // contact patch radius at 5 N [m], scaling with F^(1/3)
  double noise_raw = 0.0;          // Gaussian noise, standard deviation [raw units]
};

class TactileSynthesizer {
 public:
  explicit TactileSynthesizer(PatchModel model = {}, std::uint64_t seed = 1);
  // Writes the image of the given contacts (any number: one per pad piece in touch) into frame.raw.
  void synthesize(std::span<const PadContact> contacts, TactileFrame& frame);

 private:
  PatchModel model_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_{0.0, 1.0};
  // Unit-patch samples: offset (unit radius) and normalised weight.
  struct Sample {
    double u, v, weight;
  };
  std::array<Sample, 16 * 32> samples_{};
  std::array<double, kTexels> force_{};
};

struct ContactEstimate {
  bool valid = false;    // enough force above threshold
  PadPoint at;           // pressure-weighted barycentre of the texels above threshold
  double force_n = 0.0;  // sum of the texel forces [N]
  int active_texels = 0;
};

struct EstimatorParams {
  std::uint16_t threshold_raw = 10;  // texels at or below are ignored [SDH]
  double min_force_n = 0.1;          // below this the pad is "not in contact"
};

ContactEstimate estimate_contact(const TactileFrame& frame, const EstimatorParams& p = {});

}  // namespace telemanip::remote
