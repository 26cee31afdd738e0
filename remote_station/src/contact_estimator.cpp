#include "telemanip/remote/contact_estimator.hpp"

namespace telemanip::remote {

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
