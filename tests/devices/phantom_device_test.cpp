// The OpenHaptics adapter on the HD API double, its clock in the test's hand (manual_clock):
// calibration and the torque limit at start, the servo frame, every HD error latched fail-stop,
// and the local station on top: the remote told, no re-arm without the operator, then a ramp.
#include <HD/hd.h>

#include <algorithm>
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "hd_double/hd_double.hpp"
#include "telemanip/common/clock.hpp"
#include "telemanip/common/config_error.hpp"
#include "telemanip/devices/phantom/phantom_device.hpp"
#include "telemanip/local/local_station.hpp"
#include "telemanip/protocol/memory_transport.hpp"

using namespace telemanip;
using devices::PhantomDevice;
using devices::PhantomOptions;
using local::DeviceStatus;

namespace {

PhantomOptions options(double torque_limit_nm = 1.75) {
  PhantomOptions o;
  o.config.torque_limit_nm = torque_limit_nm;
  return o;
}

hd_double::Config manual(unsigned calibration = HD_CALIBRATION_OK) {
  hd_double::Config c;
  c.operator_profile = "hold";
  c.manual_clock = true;
  c.calibration_at_start = calibration;
  return c;
}

std::string config_error(const PhantomOptions& o) {
  try {
    PhantomDevice d(o);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

// A tick that reads the joint and writes a fixed torque, as a station would.
struct FixedTorque {
  PhantomDevice* device = nullptr;
  double torque_nm = 0.5;
  double last_q = NAN;
  DeviceStatus last_read = DeviceStatus::kNotActive;
  static void tick(void* self, std::int64_t) {
    auto* t = static_cast<FixedTorque*>(self);
    t->last_read = t->device->read(t->last_q);
    t->device->write(t->torque_nm);
  }
};

}  // namespace

TEST(PhantomDevice, TheTorqueLimitIsCheckedAgainstTheContinuousTorque) {
  hd_double::configure(manual());
  { PhantomDevice ok(options(1.75)); }  // 8.5 N x 0.21 m = 1.785 Nm
  hd_double::configure(manual());
  EXPECT_NE(config_error(options(2.0)).find("nominal continuous torque 1.785 Nm"), std::string::npos);
}

TEST(PhantomDevice, AnAutoCalibratingDeviceIsCalibratedAtStart) {
  hd_double::configure(manual(HD_CALIBRATION_NEEDS_UPDATE));
  PhantomDevice d(options());
  EXPECT_TRUE(hd_double::truth().calibrated);
}

TEST(PhantomDevice, EncodersAreResetOnlyOnTheOperatorsWord) {
  hd_double::configure(manual(HD_CALIBRATION_NEEDS_MANUAL_INPUT));
  const std::string e = config_error(options());
  EXPECT_NE(e.find("reset pose"), std::string::npos) << e;
  EXPECT_NE(e.find("forces stay off"), std::string::npos) << e;
  EXPECT_FALSE(hd_double::truth().forces_enabled);
  hd_double::configure(manual(HD_CALIBRATION_NEEDS_MANUAL_INPUT));
  PhantomOptions o = options();
  o.reset_encoders = true;
  PhantomDevice d(o);
  EXPECT_TRUE(hd_double::truth().calibrated);
}

TEST(PhantomDevice, TheServoFrameCarriesTheStationsTorqueAndHoldsTheOtherJoints) {
  hd_double::configure(manual());
  PhantomDevice d(options());
  ASSERT_EQ(d.configure(0.001), DeviceStatus::kOk);
  ASSERT_EQ(d.activate(), DeviceStatus::kOk);
  FixedTorque t{&d, 0.5};
  ASSERT_TRUE(d.start_servo(&FixedTorque::tick, &t));
  hd_double::run_frames(2000);
  const auto truth = hd_double::truth();
  EXPECT_EQ(t.last_read, DeviceStatus::kOk);
  EXPECT_EQ(truth.commanded_joint_torque_mnm[0], 500.0);  // HD joint torques are mNm
  EXPECT_LT(std::abs(truth.q_rad[1]), 0.06);              // held at pose 0 against gravity
  EXPECT_LT(std::abs(truth.q_rad[2]), 0.06);
  EXPECT_EQ(truth.frames_outside_begin_end, 0u);  // device state touched only inside a frame
  EXPECT_EQ(d.servo_frames(), 2000u);
  EXPECT_TRUE(d.servo_scheduled());
  t.torque_nm = 5.0;
  hd_double::run_frames(1);
  EXPECT_EQ(hd_double::truth().commanded_joint_torque_mnm[0], 1750.0);  // the file's limit
}

class EveryHdError : public ::testing::TestWithParam<std::pair<hd_double::Injection, const char*>> {};

TEST_P(EveryHdError, LatchesZeroTorqueWithinTheFrameAndEndsTheCallback) {
  hd_double::configure(manual());
  PhantomDevice d(options());
  d.configure(0.001);
  d.activate();
  FixedTorque t{&d, 0.5};
  d.start_servo(&FixedTorque::tick, &t);
  hd_double::run_frames(100);
  ASSERT_EQ(hd_double::truth().base_torque_nm, 0.5);
  hd_double::inject(GetParam().first);
  hd_double::run_frames(1);  // the frame that sees it (and the 1 ms of physics after it)
  const auto truth = hd_double::truth();
  EXPECT_EQ(truth.base_torque_nm, 0.0);
  EXPECT_FALSE(truth.forces_enabled);
  EXPECT_FALSE(d.servo_scheduled());  // HD_CALLBACK_DONE
  ASSERT_NE(d.fault_reason(), nullptr);
  EXPECT_NE(std::string(d.fault_reason()).find(GetParam().second), std::string::npos) << d.fault_reason();
  double q = 0.0;
  EXPECT_EQ(d.read(q), DeviceStatus::kFault);
  EXPECT_EQ(d.write(0.3), DeviceStatus::kFault);
  hd_double::run_frames(100);  // nothing runs it again by itself
  EXPECT_EQ(hd_double::truth().base_torque_nm, 0.0);
  // The operator's re-arm: healthy now (the error was one-off), forces on, the clock back.
  EXPECT_EQ(d.rearm(), DeviceStatus::kOk);
  EXPECT_TRUE(d.wants_servo());
  EXPECT_TRUE(hd_double::truth().forces_enabled);
  ASSERT_TRUE(d.start_servo(&FixedTorque::tick, &t));
  hd_double::run_frames(2);
  EXPECT_EQ(hd_double::truth().base_torque_nm, 0.5);
}

INSTANTIATE_TEST_SUITE_P(Faults, EveryHdError,
                         ::testing::Values(std::pair{hd_double::Injection::kDeviceFault, "HD_DEVICE_FAULT"},
                                           std::pair{hd_double::Injection::kCommError, "HD_COMM_ERROR"},
                                           std::pair{hd_double::Injection::kWarmMotors, "HD_WARM_MOTORS"},
                                           std::pair{hd_double::Injection::kOverrun, "HD_TIMER_ERROR"}),
                         [](const auto& p) { return std::string(hd_double::to_string(p.param.first)); });

TEST(PhantomDevice, ARearmIsRefusedWhileCalibrationIsLost) {
  hd_double::Config c = manual();
  hd_double::configure(c);
  PhantomDevice d(options());
  d.configure(0.001);
  d.activate();
  FixedTorque t{&d, 0.5};
  d.start_servo(&FixedTorque::tick, &t);
  hd_double::run_frames(10);
  d.servo_lost("the servo callback stopped being called (the driver hung)");
  EXPECT_FALSE(hd_double::truth().forces_enabled);
  hd_double::inject(hd_double::Injection::kCalibrationLost);
  // The encoder-reset style cannot calibrate itself: the re-arm is refused, forces stay off.
  EXPECT_EQ(d.rearm(), DeviceStatus::kFault);
  EXPECT_NE(std::string(d.fault_reason()).find("calibrating"), std::string::npos);
  EXPECT_FALSE(hd_double::truth().forces_enabled);
}

// The local station on the adapter, over a memory link to a bare remote link.
namespace {
struct StationRig {
  protocol::Authenticator auth{std::nullopt};
  protocol::MemoryPipe pipe;
  protocol::LocalLink link{auth, 1, protocol::ChannelModel(protocol::parse_channel_spec("none")), pipe.a(), false};
  protocol::RemoteLink remote{auth, 2, protocol::ChannelModel(protocol::parse_channel_spec("none")), pipe.b(), true};
  PhantomDevice device;
  local::LocalStation station;
  std::int64_t now_ns = 0;
  double gamma_r_rad = 0.1;  // what the remote answers
  std::uint8_t b = 0;
  std::uint16_t flags = 0;
  std::vector<double> torques;  // the base torque acting, per tick [Nm]

  StationRig() : device(options()), station(local::LocalStationConfig{}, device, link, nullptr) {
    device.configure(0.001);
    device.activate();
  }
  static void tick(void* self, std::int64_t) { static_cast<StationRig*>(self)->step(); }
  void step() {
    station.step(now_ns, 0.001);
    remote.service(now_ns);
    if (remote.receiver().take_fresh()) {
      protocol::FeedbackMsg fb;
      fb.gamma_r_rad = gamma_r_rad;  // the object at 0.1 rad, the handle at 0: the coupling pulls
      fb.b = b;
      fb.flags = flags;
      fb.grasp_state = protocol::GraspState::kHolding;
      remote.send(fb, now_ns);
    }
    now_ns += kNsPerMs;
  }
  // n device frames, or n main-thread ticks while the device's callback is gone.
  void run(int n) {
    for (int i = 0; i < n; ++i) {
      if (device.servo_scheduled()) {
        hd_double::run_frames(1);
      } else {
        step();
        hd_double::run_frames(1);  // the device's physics goes on
        if (device.wants_servo()) device.start_servo(&StationRig::tick, this);
      }
      torques.push_back(hd_double::truth().base_torque_nm);
    }
  }
};
}  // namespace

TEST(PhantomStation, AnHdErrorHoldsTheRemoteAndOnlyTheOperatorRearmsWithARamp) {
  hd_double::Config c = manual();
  c.operator_profile = "hold";
  hd_double::configure(c);
  StationRig r;
  ASSERT_TRUE(r.device.start_servo(&StationRig::tick, &r));
  r.run(500);
  const double pulling = r.torques.back();
  ASSERT_GT(std::abs(pulling), 0.01) << "the coupling pulls the handle toward gamma_r";
  hd_double::inject(hd_double::Injection::kDeviceFault);
  r.run(1);
  EXPECT_EQ(r.torques.back(), 0.0);  // within the 1 ms frame
  r.run(5);
  EXPECT_TRUE(r.station.status().device_fault);
  EXPECT_NE(std::string(r.station.status().device_fault_reason).find("HD_DEVICE_FAULT"), std::string::npos);
  EXPECT_EQ(r.remote.receiver().newest().flags, protocol::kCommandFlagDeviceFault);
  r.run(3000);  // healthy again, but nobody asked
  EXPECT_TRUE(r.station.status().device_fault);
  EXPECT_EQ(*std::max_element(r.torques.end() - 3000, r.torques.end()), 0.0);
  EXPECT_EQ(*std::min_element(r.torques.end() - 3000, r.torques.end()), 0.0);
  r.station.request_rearm();
  const std::size_t from = r.torques.size();
  r.run(1500);
  EXPECT_FALSE(r.station.status().device_fault);
  EXPECT_TRUE(r.device.servo_scheduled());  // the device's clock again
  EXPECT_EQ(r.remote.receiver().newest().flags, 0);
  EXPECT_EQ(r.station.coupling_restarts(), 1u);  // off 3 s > the 1 s link timeout
  double largest = 0.0;
  for (std::size_t i = from + 1; i < r.torques.size(); ++i) {
    largest = std::max(largest, std::abs(r.torques[i] - r.torques[i - 1]));
  }
  EXPECT_LE(largest, 0.05 * 1.75);
  // The coupling started again from here (off 3 s): it pulls the same way, building up again.
  EXPECT_GT(r.torques.back() * pulling, 0.0);
  EXPECT_GT(std::abs(r.torques.back()), 0.5 * std::abs(pulling));
  EXPECT_LT(std::abs(r.torques[from + 100]), 0.2 * std::abs(pulling));  // 0.1 s in: still low
}

// The slew limit on the real adapter: B rises with the handle already 0.2 rad of gamma past
// where the remote froze, so the wall spring asks for its whole torque at once; the device's
// torque moves by at most 0.08 Nm a frame (80 Nm/s).
TEST(PhantomStation, AWallAskedAtOnceIsSlewLimitedAtTheDevice) {
  hd_double::configure(manual());
  StationRig r;
  ASSERT_TRUE(r.device.start_servo(&StationRig::tick, &r));
  r.run(300);
  r.gamma_r_rad = -0.2;
  r.b = 1;
  r.flags = protocol::kFlagRefusedPositive;
  r.run(300);
  double largest = 0.0, strongest = 0.0;
  for (std::size_t i = 300; i < r.torques.size(); ++i) {
    largest = std::max(largest, std::abs(r.torques[i] - r.torques[i - 1]));
    strongest = std::max(strongest, std::abs(r.torques[i]));
  }
  EXPECT_GT(strongest, 0.5) << "the wall did push";
  EXPECT_LE(largest, 0.08 + 1e-9);
}
