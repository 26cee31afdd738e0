#include "telemanip/protocol/delay_shim.hpp"
#include <array>

#include <gtest/gtest.h>

#include "telemanip/common/clock.hpp"
#include "telemanip/common/config_error.hpp"

using namespace telemanip;
using namespace telemanip::protocol;

namespace {
std::array<std::uint8_t, 8> stamp(std::uint64_t i) {
  std::array<std::uint8_t, 8> b{};
  for (int k = 0; k < 8; ++k) b[k] = static_cast<std::uint8_t>(i >> (8 * k));
  return b;
}
std::uint64_t unstamp(std::span<const std::uint8_t> b) {
  std::uint64_t v = 0;
  for (int k = 0; k < 8; ++k) v |= std::uint64_t(b[k]) << (8 * k);
  return v;
}
}  // namespace

TEST(DelayShim, ConstantDelayReleasesOnTimeInOrder) {
  DelayShim shim(ChannelModel(parse_channel_spec("constant:delay=0.05")));
  std::vector<std::pair<std::uint64_t, std::int64_t>> out;  // id, release time
  for (std::int64_t t = 0; t < 2 * kNsPerSecond; t += kNsPerMs) {
    shim.release_due(
        t, [&](std::span<const std::uint8_t> b, std::int64_t, std::int64_t) { out.emplace_back(unstamp(b), t); });
    if (t < kNsPerSecond) shim.enqueue(stamp(static_cast<std::uint64_t>(t / kNsPerMs)), t);
  }
  ASSERT_EQ(out.size(), 1000u);
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out[i].first, i);
    const std::int64_t due = static_cast<std::int64_t>(i) * kNsPerMs + 50 * kNsPerMs;
    EXPECT_GE(out[i].second, due);
    EXPECT_LT(out[i].second - due, kNsPerMs);  // within one tick of the due time
  }
}

TEST(DelayShim, BoundedKeepsOrderOver100kPackets) {
  DelayShim shim(ChannelModel(parse_channel_spec("bounded:min=0.1,max=0.65,slew=0.5,seed=1")));
  std::uint64_t expected = 0, released = 0;
  for (std::int64_t i = 0; i < 101'000; ++i) {
    const std::int64_t t = i * kNsPerMs;
    shim.release_due(t, [&](std::span<const std::uint8_t> b, std::int64_t sent_ns, std::int64_t due_ns) {
      const std::int64_t delay_ns = due_ns - sent_ns;
      EXPECT_EQ(unstamp(b), expected);
      EXPECT_GE(delay_ns, 100 * kNsPerMs - 1);
      EXPECT_LE(delay_ns, 650 * kNsPerMs + 1);
      ++expected;
      ++released;
    });
    if (i < 100'000) shim.enqueue(stamp(static_cast<std::uint64_t>(i)), t);
  }
  EXPECT_EQ(released, 100'000u);
  EXPECT_EQ(shim.counters().overflow, 0u);
}

TEST(DelayShim, JitterReordersAndDupAndLossAreCounted) {
  DelayShim shim(ChannelModel(parse_channel_spec("jitter:min=0,max=0.02,loss=0.1,dup=0.1,seed=3")));
  std::uint64_t released = 0, out_of_order = 0, last = 0;
  for (std::int64_t i = 0; i < 20'100; ++i) {
    const std::int64_t t = i * kNsPerMs;
    shim.release_due(t, [&](std::span<const std::uint8_t> b, std::int64_t, std::int64_t) {
      const auto id = unstamp(b);
      out_of_order += id < last;
      last = std::max(last, id);
      ++released;
    });
    if (i < 20'000) shim.enqueue(stamp(static_cast<std::uint64_t>(i)), t);
  }
  const auto& c = shim.counters();
  EXPECT_EQ(c.enqueued, 20'000u);
  EXPECT_EQ(released, c.enqueued - c.lost + c.duplicated);
  EXPECT_GT(out_of_order, 1000u);
  EXPECT_EQ(shim.in_flight(), 0u);
}

TEST(DelayShim, OverflowIsCountedNotBlocking) {
  DelayShim shim(ChannelModel(parse_channel_spec("constant:delay=10")), 4);
  for (int i = 0; i < 10; ++i) shim.enqueue(stamp(static_cast<std::uint64_t>(i)), 0);
  EXPECT_EQ(shim.in_flight(), 4u);
  EXPECT_EQ(shim.counters().overflow, 6u);
}

TEST(DelayShim, NoneWithOutagesIsNotPassedThroughSilently) {
  DelayShim shim(ChannelModel(parse_channel_spec("none:outage_every=2,outage_for=1")));
  EXPECT_FALSE(shim.passthrough());
  DelayShim plain(ChannelModel(parse_channel_spec("none")));
  EXPECT_TRUE(plain.passthrough());
}

TEST(DelayShim, HugeDurationsInASpecAreRefused) {
  EXPECT_THROW(parse_channel_spec("constant:delay=1e12"), ConfigError);
  EXPECT_THROW(parse_channel_spec("bounded:min=0,max=1e300,slew=0.5"), ConfigError);
  EXPECT_THROW(parse_channel_spec("none:outage_every=1e20,outage_for=1"), ConfigError);
  EXPECT_NO_THROW(parse_channel_spec("constant:delay=86400"));
}

TEST(DelayShim, CapacityCoversTheHighestRateThroughThePapersDelay) {
  // 20 kHz (the highest --rate-hz) for longer than the 0.65 s bound: nothing may overflow.
  ChannelModel model(parse_channel_spec("constant:delay=0.65,dup=0.5"));
  const std::size_t slots = shim_capacity_for(20000.0, model);
  EXPECT_GE(slots, static_cast<std::size_t>(20000 * 0.65 * 1.5));
  DelayShim shim(std::move(model), slots);
  std::array<std::uint8_t, 76> d{};
  for (std::int64_t t = 0; t < 2 * kNsPerSecond; t += 50'000) {
    shim.enqueue(d, t);
    shim.release_due(t, [](std::span<const std::uint8_t>, std::int64_t, std::int64_t) {});
  }
  EXPECT_EQ(shim.counters().overflow, 0u);
  EXPECT_THROW(shim_capacity_for(20000.0, ChannelModel(parse_channel_spec("constant:delay=60"))), ConfigError);
}
