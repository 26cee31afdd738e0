#include "telemanip/protocol/channel_model.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "telemanip/common/config_error.hpp"

using namespace telemanip;
using namespace telemanip::protocol;

namespace {
constexpr int kPackets = 100'000;
constexpr double kSendPeriod = 0.001;  // 1 kHz commands
}  // namespace

TEST(ChannelSpec, ParsesEveryModelAndCommonKeys) {
  auto s = parse_channel_spec("bounded:min=0.1,max=0.65,slew=0.5,seed=3,loss=0.05");
  EXPECT_EQ(s.model, ChannelSpec::Model::kBounded);
  EXPECT_DOUBLE_EQ(s.min_s, 0.1);
  EXPECT_DOUBLE_EQ(s.max_s, 0.65);
  EXPECT_DOUBLE_EQ(s.loss, 0.05);
  EXPECT_EQ(s.seed, 3u);
  s = parse_channel_spec("constant:delay=0.3,dup=0.1");
  EXPECT_EQ(s.model, ChannelSpec::Model::kConstant);
  EXPECT_DOUBLE_EQ(s.delay_s, 0.3);
  EXPECT_DOUBLE_EQ(s.dup, 0.1);
  EXPECT_EQ(parse_channel_spec("none").model, ChannelSpec::Model::kNone);
  s = parse_channel_spec("paper");
  EXPECT_EQ(s.model, ChannelSpec::Model::kBounded);
  EXPECT_DOUBLE_EQ(s.max_s, 0.65);
  EXPECT_EQ(parse_channel_spec("jitter:min=0,max=0.01").model, ChannelSpec::Model::kJitter);
}

TEST(ChannelSpec, BadSpecsAreConfigErrors) {
  for (const char* bad :
       {"warp", "constant", "constant:delay=abc", "bounded:min=0.5,max=0.1", "bounded:min=0,max=1,slew=1.5",
        "jitter:min=0", "none:loss=1.2", "constant:delay=0.1,colour=red", "constant:delay", "trace",
        "trace:file=/nonexistent.csv", "none:burst=0.5"}) {
    EXPECT_THROW(parse_channel_spec(bad), ConfigError) << bad;
  }
}

TEST(ChannelModel, BoundedStaysInRangeRespectsSlewAndKeepsOrder) {
  ChannelModel m(parse_channel_spec("bounded:min=0.1,max=0.65,slew=0.5,seed=9"));
  double prev_arrival = -1.0, prev_delay = -1.0, lo = 1e9, hi = -1e9;
  for (int i = 0; i < kPackets; ++i) {
    const double t = i * kSendPeriod;
    const auto d = m.decide(t);
    ASSERT_EQ(d.copies, 1);
    const double delay = d.delay_s[0];
    ASSERT_GE(delay, 0.1);
    ASSERT_LE(delay, 0.65);
    if (prev_delay >= 0) {
      ASSERT_LE(std::abs(delay - prev_delay), 0.5 * kSendPeriod + 1e-12);
    }
    const double arrival = t + delay;
    ASSERT_GT(arrival, prev_arrival);  // order kept
    prev_arrival = arrival;
    prev_delay = delay;
    lo = std::min(lo, delay);
    hi = std::max(hi, delay);
  }
  // It really varies over most of its range in 100 s.
  EXPECT_LT(lo, 0.25);
  EXPECT_GT(hi, 0.5);
}

TEST(ChannelModel, SameSeedSameDelaysOtherSeedOthers) {
  ChannelModel a(parse_channel_spec("bounded:min=0,max=0.5,slew=0.3,seed=4"));
  ChannelModel b(parse_channel_spec("bounded:min=0,max=0.5,slew=0.3,seed=4"));
  ChannelModel c(parse_channel_spec("bounded:min=0,max=0.5,slew=0.3,seed=5"));
  bool differs = false;
  for (int i = 0; i < 1000; ++i) {
    const double t = i * 0.01;
    const double da = a.delay_at(t);
    EXPECT_EQ(da, b.delay_at(t));
    differs |= da != c.delay_at(t);
  }
  EXPECT_TRUE(differs);
}

TEST(ChannelModel, LossAndDuplicationRatesWithinOnePercent) {
  ChannelModel m(parse_channel_spec("constant:delay=0.01,loss=0.2,dup=0.1,seed=2"));
  int lost = 0, dup = 0;
  for (int i = 0; i < kPackets; ++i) {
    const auto d = m.decide(i * kSendPeriod);
    lost += d.copies == 0;
    dup += d.copies == 2;
  }
  EXPECT_NEAR(lost / double(kPackets), 0.2, 0.01);
  // Duplication applies to the packets that were not lost.
  EXPECT_NEAR(dup / double(kPackets - lost), 0.1, 0.01);
}

TEST(ChannelModel, BurstLossKeepsRateAndMakesBursts) {
  ChannelModel m(parse_channel_spec("none:loss=0.1,burst=5,seed=7"));
  int lost = 0, bursts = 0;
  bool prev_lost = false;
  for (int i = 0; i < kPackets; ++i) {
    const bool l = m.decide(i * kSendPeriod).copies == 0;
    lost += l;
    bursts += l && !prev_lost;
    prev_lost = l;
  }
  EXPECT_NEAR(lost / double(kPackets), 0.1, 0.01);
  EXPECT_NEAR(lost / double(bursts), 5.0, 0.5);  // mean burst length
}

TEST(ChannelModel, PeriodicOutagesDropEverythingInTheirWindow) {
  ChannelModel m(parse_channel_spec("constant:delay=0.1,outage_every=8,outage_for=2"));
  int lost_in = 0, lost_out = 0, in = 0;
  for (int i = 0; i < kPackets; ++i) {
    const double t = i * kSendPeriod;
    const bool in_outage = std::fmod(t, 8.0) >= 6.0;
    const bool lost = m.decide(t).copies == 0;
    in += in_outage;
    lost_in += in_outage && lost;
    lost_out += !in_outage && lost;
  }
  EXPECT_EQ(lost_in, in);
  EXPECT_EQ(lost_out, 0);
  EXPECT_THROW(parse_channel_spec("none:outage_every=2,outage_for=3"), ConfigError);
  EXPECT_THROW(parse_channel_spec("none:outage_for=1"), ConfigError);
}

TEST(ChannelModel, JitterIsUniformInRangeAndReorders) {
  ChannelModel m(parse_channel_spec("jitter:min=0.01,max=0.03,seed=1"));
  int reordered = 0;
  double prev_arrival = -1, sum = 0;
  for (int i = 0; i < kPackets; ++i) {
    const double t = i * kSendPeriod;
    const double d = m.decide(t).delay_s[0];
    ASSERT_GE(d, 0.01);
    ASSERT_LE(d, 0.03);
    sum += d;
    reordered += t + d < prev_arrival;
    prev_arrival = std::max(prev_arrival, t + d);
  }
  EXPECT_NEAR(sum / kPackets, 0.02, 0.0005);
  EXPECT_GT(reordered, kPackets / 2);
}

TEST(ChannelModel, TraceReproducesValuesLoopsAndHolds) {
  const auto path = (std::filesystem::temp_directory_path() / "telemanip_trace_test.csv").string();
  std::ofstream(path) << "t_s,delay_s\n0,0.1\n1,0.3\n2,0.2\n";
  ChannelModel loop(parse_channel_spec("trace:file=" + path));
  EXPECT_NEAR(loop.delay_at(0.0), 0.1, 1e-12);
  EXPECT_NEAR(loop.delay_at(0.5), 0.2, 1e-12);
  EXPECT_NEAR(loop.delay_at(1.0), 0.3, 1e-12);
  EXPECT_NEAR(loop.delay_at(1.5), 0.25, 1e-12);
  EXPECT_NEAR(loop.delay_at(2.5), 0.2, 1e-12);  // looped: 2.5 -> 0.5
  ChannelModel hold(parse_channel_spec("trace:file=" + path + ",end=hold"));
  EXPECT_NEAR(hold.delay_at(7.0), 0.2, 1e-12);
  for (int i = 0; i < kPackets; ++i) {
    const double t = i * kSendPeriod * 0.02;  // 0..2 s
    const double d = hold.decide(t).delay_s[0];
    ASSERT_GE(d, 0.1 - 1e-12);
    ASSERT_LE(d, 0.3 + 1e-12);
  }
  std::ofstream(path) << "t_s,delay_s\n0,0.1\nzero,0.3\n";
  try {
    parse_channel_spec("trace:file=" + path);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
  }
}
