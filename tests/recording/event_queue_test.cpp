// The recording's queue (common/event_queue.hpp): records come out whole and in order across
// the ring's end, a full ring drops and counts (never waits) unless told to wait, and a
// producer and a consumer on two threads lose and reorder nothing.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "telemanip/common/event_queue.hpp"

namespace telemanip {
namespace {

struct Small {
  std::int64_t t_ns;
  std::uint32_t n;
};
struct Large {
  std::int64_t t_ns;
  std::uint8_t bytes[700];
};

TEST(EventQueue, RecordsComeOutWholeAndInOrderAcrossTheRingsEnd) {
  EventQueue q(1024);  // a few records: every third push wraps
  std::uint32_t next = 0;
  std::uint32_t expect = 0;
  for (int round = 0; round < 200; ++round) {
    Large l{};
    l.t_ns = round;
    for (std::size_t i = 0; i < sizeof l.bytes; ++i) l.bytes[i] = static_cast<std::uint8_t>(i + round);
    ASSERT_TRUE(q.push(2, l));
    ASSERT_TRUE(q.push(1, Small{round, next++}));
    q.drain([&](std::uint16_t kind, std::span<const std::uint8_t> b) {
      if (kind == 2) {
        ASSERT_EQ(b.size(), sizeof(Large));
        const auto got = EventQueue::as<Large>(b);
        for (std::size_t i = 0; i < sizeof got.bytes; ++i)
          ASSERT_EQ(got.bytes[i], static_cast<std::uint8_t>(i + got.t_ns));
      } else {
        ASSERT_EQ(kind, 1);
        EXPECT_EQ(EventQueue::as<Small>(b).n, expect++);
      }
    });
  }
  EXPECT_EQ(expect, 200u);
  EXPECT_EQ(q.dropped(), 0u);
  EXPECT_TRUE(q.empty());
}

TEST(EventQueue, AFullRingDropsAndCountsWithoutWaiting) {
  EventQueue q(1024);
  int accepted = 0;
  for (int i = 0; i < 10; ++i) accepted += q.push(2, Large{}) ? 1 : 0;
  EXPECT_EQ(accepted, 1);  // 712 B each: one fits in 1024
  EXPECT_EQ(q.dropped(), 9u);
  EXPECT_EQ(q.pushed(), 1u);
  EXPECT_EQ(q.drain([](std::uint16_t, std::span<const std::uint8_t>) {}), 1u);
  EXPECT_TRUE(q.push(2, Large{}));  // room again once drained
}

TEST(EventQueue, TwoThreadsLoseAndReorderNothingWhenTheProducerWaits) {
  EventQueue q(4096, EventQueue::FullPolicy::kWait);
  constexpr std::uint32_t kCount = 200000;
  std::atomic<bool> done{false};
  std::uint32_t expect = 0;
  bool in_order = true;
  std::thread consumer([&] {
    while (!done.load() || !q.empty()) {
      q.drain([&](std::uint16_t, std::span<const std::uint8_t> b) {
        in_order = in_order && EventQueue::as<Small>(b).n == expect;
        ++expect;
      });
    }
  });
  for (std::uint32_t i = 0; i < kCount; ++i) q.push(1, Small{0, i});
  done.store(true);
  consumer.join();
  EXPECT_TRUE(in_order);
  EXPECT_EQ(expect, kCount);
  EXPECT_EQ(q.dropped(), 0u);
  EXPECT_GT(q.waited(), 0u);  // the ring did fill: the wait was exercised
}

}  // namespace
}  // namespace telemanip
