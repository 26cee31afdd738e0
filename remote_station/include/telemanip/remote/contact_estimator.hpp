#pragma once
// What a tactile frame says about the contact (control side): the pressure-weighted
// barycentre of the texels above the SDH's threshold, and their summed force.
#include <cstdint>

#include "telemanip/remote/tactile_layout.hpp"

namespace telemanip::remote {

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
