// The DSACON32m's 32-bit ms stamps onto the host clock: across the wrap, through the line's
// jitter (the fastest frame sets the offset), and a controller that rebooted.
#include <gtest/gtest.h>

#include "telemanip/devices/dsa/device_clock.hpp"
#include "telemanip/devices/dsa/dsa_reader.hpp"

using namespace telemanip::devices;
using namespace telemanip::devices::dsa;

TEST(DeviceClock, StampsStepAcrossTheWrap) {
  DeviceClock c(0.0);
  const std::uint32_t start = 0xFFFFFF00u;  // wraps 256 ms in
  const std::int64_t host0 = 5'000'000'000;
  std::int64_t prev = c.map(start, host0 + 10'000'000);
  for (int k = 1; k < 60; ++k) {
    const auto dev = static_cast<std::uint32_t>(start + 33u * static_cast<std::uint32_t>(k));
    const std::int64_t mapped = c.map(dev, host0 + 33'000'000LL * k + 10'000'000);
    EXPECT_EQ(mapped - prev, 33'000'000) << "frame " << k;
    prev = mapped;
  }
  EXPECT_EQ(c.restarts(), 0u);
}

TEST(DeviceClock, TheFastestFrameSetsTheOffset) {
  DeviceClock c(0.0);
  const std::int64_t host0 = 1'000'000'000;
  // Transit 12-30 ms; one frame makes it in 8 ms.
  const int transit_ms[] = {20, 30, 12, 25, 8, 28, 15};
  std::int64_t last = 0;
  for (int k = 0; k < 7; ++k) {
    last = c.map(static_cast<std::uint32_t>(1000 + 33 * k), host0 + (33LL * k + transit_ms[k]) * 1'000'000);
  }
  // The last frame (taken at host0 + 198 ms) maps to when it was taken plus the fastest transit.
  EXPECT_EQ(last, host0 + (33LL * 6 + 8) * 1'000'000);
}

TEST(DeviceClock, ARebootedControllerStartsOver) {
  DeviceClock c;
  c.map(500'000, 1'000'000'000);
  c.map(500'033, 1'033'000'000);
  const std::int64_t t = c.map(12, 1'066'000'000);  // its clock restarted at power-up
  EXPECT_EQ(c.restarts(), 1u);
  EXPECT_EQ(t, 1'066'000'000);
}

TEST(DsaCalibration, TheOffsetIsRemovedAndCountsBecomeCalibratedUnits) {
  const double n_per_count = 3.0 / 4095.0 / 0.8;  // a sensor that reads 80 % of the nominal scale
  EXPECT_EQ(calibrate_texel(30, 30.0, n_per_count), 0);
  EXPECT_EQ(calibrate_texel(20, 30.0, n_per_count), 0);  // below its own offset: no negative force
  EXPECT_EQ(calibrate_texel(830, 30.0, n_per_count), 1000);
  EXPECT_EQ(calibrate_texel(4095, 0.0, n_per_count), 4095);  // saturates, never wraps
}
