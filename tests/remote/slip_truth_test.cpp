// The simulator's slip truth and the summary's slip figures, on made-up speed traces.
#include <gtest/gtest.h>

#include "telemanip/common/clock.hpp"
#include "telemanip/remote/slip_statistics.hpp"
#include "telemanip/remote/slip_truth.hpp"

using namespace telemanip;
using namespace telemanip::remote;

namespace {
constexpr std::int64_t kMs = 1'000'000;
// Steps the monitor at 1 kHz from t0 for n ms at the given speed on pad 0.
void run(SlipTruthMonitor& m, std::int64_t& t_ns, int n_ms, double speed_mm_s, double angle_rad = 0.0) {
  for (int i = 0; i < n_ms; ++i) {
    t_ns += kMs;
    m.step(t_ns, 0.001, {speed_mm_s, 0.0}, angle_rad);
  }
}
}  // namespace

TEST(SlipTruthMonitor, AnEventIsFiftyMillisecondsAboveTwoMillimetresPerSecond) {
  SlipTruthMonitor m;
  std::int64_t t = 0;
  run(m, t, 100, 0.5);
  run(m, t, 49, 3.0);  // 49 ms: too short
  run(m, t, 100, 0.0);
  EXPECT_EQ(m.event_count(), 0u);
  const std::int64_t onset = t + kMs;
  run(m, t, 30, 3.0, 0.0);
  run(m, t, 30, 3.0, 0.02);
  EXPECT_EQ(m.event_count(), 1u);
  EXPECT_EQ(m.event(0).onset_ns, onset);
  EXPECT_LT(m.event(0).end_ns, 0);  // still slipping
  run(m, t, 10, 0.0, 0.02);
  EXPECT_EQ(m.event(0).end_ns, onset + 60 * kMs);
  EXPECT_NEAR(m.event(0).distance_mm, 3.0 * 0.060, 1e-9);
  EXPECT_NEAR(m.slipping_time_s(), 0.049 + 0.060, 1e-9);
  EXPECT_NEAR(m.event(0).angle_lost_rad, 0.02, 1e-12);
}

TEST(SlipStatistics, AnEventIsDetectedByAnAlarmUpToOneHundredMillisecondsAfterItsOnset) {
  SlipTruthMonitor truth;
  SlipStatistics stats;
  std::int64_t t = 0;
  run(truth, t, 100, 0.0);
  stats.sample(t, &truth, 1.0);  // holding starts
  // Event 1: alarm 80 ms after the onset (detected); event 2: alarm 150 ms after (missed).
  for (int e = 0; e < 2; ++e) {
    const std::int64_t onset = t + kMs;
    run(truth, t, 60, 5.0);
    stats.sample(t, &truth, e == 0 ? 1.0 : -1.0);
    if (e == 0) stats.alarm(onset + 80 * kMs);
    run(truth, t, 100, 0.0);
    if (e == 1) stats.alarm(onset + 150 * kMs);
    stats.sample(t, &truth, 1.0);
    run(truth, t, 400, 0.0);
    stats.sample(t, &truth, 1.0);
  }
  JsonObject o;
  stats.add_to(o, 0.3, true);
  const std::string s = o.str();
  EXPECT_NE(s.find("\"true_events\": 2"), std::string::npos) << s;
  EXPECT_NE(s.find("\"true_events_detected\": 1"), std::string::npos) << s;
  EXPECT_NE(s.find("\"true_events_positive_push\": 1"), std::string::npos) << s;
  EXPECT_NE(s.find("\"true_events_negative_push\": 1"), std::string::npos) << s;
  EXPECT_NE(s.find("\"alarms\": 2"), std::string::npos) << s;
}

TEST(SlipStatistics, SlippingBeforeTheGraspIsNotCounted) {
  SlipTruthMonitor truth;
  SlipStatistics stats;
  std::int64_t t = 0;
  run(truth, t, 200, 5.0);  // the fixture releases: an event before holding
  run(truth, t, 100, 0.0);
  stats.sample(t, &truth, 1.0);
  run(truth, t, 500, 0.0);
  stats.sample(t, &truth, 1.0);
  JsonObject o;
  stats.add_to(o, 0.4, true);
  EXPECT_NE(o.str().find("\"true_events\": 0"), std::string::npos) << o.str();
}
