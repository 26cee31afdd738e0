#pragma once
// The simulator's tactile pad: images synthesised from contacts (pad position, normal force)
// with a Hertz-like contact-patch pressure model, p(r) ~ sqrt(1 - r^2/a^2), patch radius a
// growing with the cube root of the pad's total force; the patch is sampled and each sample's
// share of the force is added to the texel under it (the nearest texel where the patch
// overhangs the pad's edge), so the texel forces sum to the contact forces exactly below
// saturation. MuJoCo touch sensors are not used (PAPER-NOTES).
#include <array>
#include <cstdint>
#include <random>
#include <span>

#include "telemanip/remote/tactile_layout.hpp"

namespace telemanip::sim {

using remote::PadPoint;
using remote::TactileFrame;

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
  std::array<double, remote::kTexels> force_{};
};

}  // namespace telemanip::sim
