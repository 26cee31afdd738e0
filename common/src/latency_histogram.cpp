#include "telemanip/common/latency_histogram.hpp"

#include <algorithm>
#include <cmath>

namespace telemanip {

void LatencyHistogram::record(std::int64_t value_ns) {
  const std::int64_t v = std::max<std::int64_t>(value_ns, 0);
  const auto bin = std::min<std::size_t>(static_cast<std::size_t>(v / bin_ns_), kBins - 1);
  ++bins_[bin];
  ++count_;
  max_ns_ = std::max(max_ns_, v);
  sum_ns_ += static_cast<double>(v);
}

std::int64_t LatencyHistogram::percentile_ns(double q) const {
  if (count_ == 0) return 0;
  const auto rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_)));
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < kBins; ++i) {
    seen += bins_[i];
    if (seen >= std::max<std::uint64_t>(rank, 1)) {
      if (i == kBins - 1) return max_ns_;  // the overflow bin has no upper edge
      return std::min<std::int64_t>(static_cast<std::int64_t>(i + 1) * bin_ns_, max_ns_);
    }
  }
  return max_ns_;
}

void LatencyHistogram::reset() {
  *this = LatencyHistogram{bin_ns_};
}

}  // namespace telemanip
