// Closed loop in virtual time: simulated device + operator + PdController against an ideal
// remote (gamma^r = gamma^l delayed through the shim's models, sample-and-hold).
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "telemanip/common/clock.hpp"
#include "telemanip/common/config_error.hpp"
#include "telemanip/common/units.hpp"
#include "telemanip/local/local_options.hpp"
#include "telemanip/local/pd_controller.hpp"
#include "telemanip/protocol/delay_shim.hpp"
#include "telemanip/sim/simulated_haptic_device.hpp"

using telemanip::kDegToRad;

using namespace telemanip;
using namespace telemanip::local;
using namespace telemanip::sim;
using namespace telemanip::protocol;

namespace {

struct LoopResult {
  double final_error_rad;
  double max_abs_gamma_rad;
};

LoopResult run_against_ideal_remote(const std::string& spec_l2r, const std::string& spec_r2l, double seconds) {
  const double dt = 0.001;
  // The operator moves to 10 deg at 1-2 s, then lets the joint rest there.
  auto profile = OperatorProfile::from_points("step", {{0, 0}, {1, 0}, {2, 10 * kDegToRad}});
  SimulatedHapticDevice device(profile, 0.4);
  EXPECT_EQ(device.configure(dt), DeviceStatus::kOk);
  EXPECT_EQ(device.activate(), DeviceStatus::kOk);
  PdController controller(ControllerParams{});
  DelayShim l2r(ChannelModel(parse_channel_spec(spec_l2r), 1));
  DelayShim r2l(ChannelModel(parse_channel_spec(spec_r2l), 2));
  double gamma_at_remote = 0.0, gamma_r_held = 0.0, gamma_l = 0.0, max_abs = 0.0;
  std::uint64_t seq_at_remote = 0, seq_held = 0, seq = 0;
  const auto n = static_cast<std::int64_t>(seconds / dt);
  for (std::int64_t i = 0; i < n; ++i) {
    const std::int64_t now = i * kNsPerMs;
    // Sample-and-hold by sequence at both ends, as the real receivers do.
    auto unpack = [](std::span<const std::uint8_t> b, double& v, std::uint64_t& s) {
      std::memcpy(&s, b.data(), 8);
      std::memcpy(&v, b.data() + 8, 8);
    };
    l2r.release_due(now, [&](std::span<const std::uint8_t> b, std::int64_t, std::int64_t) {
      double v;
      std::uint64_t s;
      unpack(b, v, s);
      if (s > seq_at_remote) {
        seq_at_remote = s;
        gamma_at_remote = v;
      }
    });
    r2l.release_due(now, [&](std::span<const std::uint8_t> b, std::int64_t, std::int64_t) {
      double v;
      std::uint64_t s;
      unpack(b, v, s);
      if (s > seq_held) {
        seq_held = s;
        gamma_r_held = v;
      }
    });
    double q = 0.0;
    device.read(q);
    ControllerInput in;
    in.q_l_rad = q;
    in.gamma_r_rad = gamma_r_held;
    const auto out = controller.step(in, dt);
    device.write(out.tau_device_nm);
    device.step();
    gamma_l = out.gamma_l_rad;
    max_abs = std::max(max_abs, std::abs(gamma_l));
    std::uint8_t buf[16];
    ++seq;
    std::memcpy(buf, &seq, 8);
    std::memcpy(buf + 8, &gamma_l, 8);
    l2r.enqueue(buf, now);
    std::memcpy(buf + 8, &gamma_at_remote, 8);  // the ideal remote echoes what it holds
    r2l.enqueue(buf, now);
  }
  return {gamma_l - gamma_r_held, max_abs};
}
}  // namespace

class IdealRemote : public ::testing::TestWithParam<std::pair<const char*, const char*>> {};

TEST_P(IdealRemote, TrackingErrorVanishesWithPaperGains) {
  const auto [l2r, r2l] = GetParam();
  const auto r = run_against_ideal_remote(l2r, r2l, 40.0);
  EXPECT_LT(std::abs(r.final_error_rad), 0.05 * kDegToRad) << l2r << " / " << r2l;
  EXPECT_LT(r.max_abs_gamma_rad, 20 * kDegToRad);  // no runaway on the way
}

INSTANTIATE_TEST_SUITE_P(
    DelayModels, IdealRemote,
    ::testing::Values(std::make_pair("none", "none"), std::make_pair("constant:delay=0.65", "constant:delay=0.65"),
                      std::make_pair("paper", "paper"),
                      std::make_pair("bounded:min=0,max=0.65,slew=0.9,seed=5", "bounded:min=0.3,max=0.65,slew=0.2"),
                      std::make_pair("jitter:min=0,max=0.65,seed=3", "jitter:min=0.1,max=0.65,seed=4")));

TEST(LocalOptions, RefusesGainsThatViolateCondition3) {
  LocalControlOptions o;
  o.station.controller.d = 1.0;  // needs > 1.3 with p = 2 and 0.65 + 0.65 s
  EXPECT_THROW(validate_local_control_options(o), ConfigError);
  o.allow_unsafe_gains = true;
  EXPECT_NO_THROW(validate_local_control_options(o));
  LocalControlOptions paper;
  EXPECT_NO_THROW(validate_local_control_options(paper));
}

TEST(DelayBounds, EachShapedChannelIsCheckedAgainstItsBound) {
  EXPECT_NO_THROW(check_delay_bounds({{"delay-l2r", 0.65, "tbar-l", 0.65}, {"delay-r2l", 0.3, "tbar-r", 0.65}}, false));
  // The second channel is beyond its bound: named in the message.
  try {
    check_delay_bounds({{"delay-l2r", 0.65, "tbar-l", 0.65}, {"delay-r2l", 0.8, "tbar-r", 0.65}}, false);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("--delay-r2l reaches 0.8 s"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(check_delay_bounds({{"delay", 0.8, "tbar-l", 0.65}}, true));            // --allow-unsafe-gains
  EXPECT_THROW(check_delay_bounds({{"delay", 0.0, "tbar-r", -0.1}}, true), ConfigError);  // never a negative bound
}

TEST(SimulatedDevice, OperatorLagsAndTorqueGrowsAgainstAWall) {
  // A constant opposing torque (a wall) holds the joint short of the operator's target, and the
  // operator's torque grows with the lag, up to its limit.
  auto profile = OperatorProfile::from_points("push", {{0, 0}, {1, 20 * kDegToRad}});
  SimulatedHapticDevice device(profile, 0.4);
  device.configure(0.001);
  device.activate();
  double q = 0;
  for (int i = 0; i < 3000; ++i) {
    device.read(q);
    device.write(-0.3 - 4.0 * q);  // a spring wall pushing back
    device.step();
  }
  const double q_target = 20 * kDegToRad / 0.4;
  EXPECT_LT(q, 0.5 * q_target);
  EXPECT_NEAR(device.operator_torque_nm(), 0.3 + 4.0 * q, 0.02);  // at rest: torques balance
  EXPECT_EQ(device.write(NAN), DeviceStatus::kInvalidInput);
}

TEST(SimulatedDevice, OnlyItsOwnStepMovesIt) {
  // Control code reads and writes; the world moves when its owner steps it, once per period,
  // however many writes came before (an extra write(0) on an error path moves nothing).
  auto profile = OperatorProfile::from_points("push", {{0, 0}, {1, 20 * kDegToRad}});
  SimulatedHapticDevice device(profile, 0.4);
  device.configure(0.001);
  device.activate();
  for (int i = 0; i < 500; ++i) device.step();  // the operator has started to push
  double q0 = 0, q = 0;
  device.read(q0);
  const double t0 = device.time_s();
  for (int i = 0; i < 10; ++i) {
    device.write(0.0);
    device.write(1.0);
    device.read(q);
  }
  EXPECT_EQ(q, q0);
  EXPECT_EQ(device.time_s(), t0);
  device.step();
  device.read(q);
  EXPECT_GT(q, q0);  // the operator and the 1 Nm written last push it the same way
  EXPECT_NEAR(device.time_s(), t0 + 0.001, 1e-12);
}
