#pragma once
// Fixed-memory histogram of durations for percentiles on a hot path: record() is O(1),
// never allocates and never locks. 20,000 bins of bin_ns each (default 1 us: up to 20 ms);
// longer values land in the last bin but the exact maximum is kept.
#include <array>
#include <cstdint>

namespace telemanip {

class LatencyHistogram {
 public:
  static constexpr std::size_t kBins = 20'000;
  explicit LatencyHistogram(std::int64_t bin_ns = 1'000) : bin_ns_(bin_ns) {}

  void record(std::int64_t value_ns);
  std::uint64_t count() const { return count_; }
  std::int64_t max_ns() const { return max_ns_; }
  double mean_ns() const { return count_ ? sum_ns_ / static_cast<double>(count_) : 0.0; }
  // Value [ns] below which fraction q of the samples lie (upper edge of the bin).
  std::int64_t percentile_ns(double q) const;
  double percentile_us(double q) const { return static_cast<double>(percentile_ns(q)) * 1e-3; }
  double percentile_s(double q) const { return static_cast<double>(percentile_ns(q)) * 1e-9; }
  double max_us() const { return static_cast<double>(max_ns_) * 1e-3; }
  double max_s() const { return static_cast<double>(max_ns_) * 1e-9; }
  void reset();

 private:
  std::int64_t bin_ns_;
  std::array<std::uint32_t, kBins> bins_{};
  std::uint64_t count_ = 0;
  std::int64_t max_ns_ = 0;
  double sum_ns_ = 0.0;
};

}  // namespace telemanip
