#pragma once
// Fixed-memory histogram of durations for percentiles on a hot path: record() is O(1),
// never allocates and never locks. 1 us bins up to 20 ms; longer values land in the last
// bin but the exact maximum is kept.
#include <array>
#include <cstdint>

namespace telemanip {

class LatencyHistogram {
 public:
  static constexpr std::int64_t kBinNs = 1'000;
  static constexpr std::size_t kBins = 20'000;

  void record(std::int64_t value_ns);
  std::uint64_t count() const { return count_; }
  std::int64_t max_ns() const { return max_ns_; }
  double mean_ns() const { return count_ ? sum_ns_ / static_cast<double>(count_) : 0.0; }
  // Value [ns] below which fraction q of the samples lie (upper edge of the bin).
  std::int64_t percentile_ns(double q) const;
  void reset();

 private:
  std::array<std::uint32_t, kBins> bins_{};
  std::uint64_t count_ = 0;
  std::int64_t max_ns_ = 0;
  double sum_ns_ = 0.0;
};

}  // namespace telemanip
