#include "telemanip/local/fault_latch.hpp"

#include <algorithm>

namespace telemanip::local {

namespace {
// Linear from 0 at start_ns to 1 at start_ns + length_ns.
double progress(std::int64_t now_ns, std::int64_t start_ns, std::int64_t length_ns) {
  if (length_ns <= 0 || now_ns - start_ns >= length_ns) return 1.0;
  return std::clamp(static_cast<double>(now_ns - start_ns) / static_cast<double>(length_ns), 0.0, 1.0);
}
}  // namespace

void FaultLatch::trip(const char* reason, std::int64_t now_ns, std::int64_t fade_ns) {
  if (latched_) return;  // the first reason stands until a re-arm
  gain_at_trip_ = gain(now_ns);
  latched_ = true;
  reason_ = reason;
  tripped_ns_ = now_ns;
  trip_fade_ns_ = fade_ns;
}

double FaultLatch::gain(std::int64_t now_ns) const {
  if (latched_) return trip_fade_ns_ > 0 ? gain_at_trip_ * (1.0 - progress(now_ns, tripped_ns_, trip_fade_ns_)) : 0.0;
  if (rearmed_ns_ == INT64_MIN) return 1.0;
  return progress(now_ns, rearmed_ns_, ramp_ns_);
}

}  // namespace telemanip::local
