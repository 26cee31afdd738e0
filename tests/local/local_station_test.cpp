// LocalStation over a MemoryPipe with a scripted device: every fault branch of one tick.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "../doubles/scripted_haptic_device.hpp"
#include "telemanip/common/clock.hpp"
#include "telemanip/local/local_station.hpp"
#include "telemanip/protocol/memory_transport.hpp"

using namespace telemanip;
using test::ScriptedHapticDevice;
using Read = ScriptedHapticDevice::Read;

namespace {
struct Rig {
  protocol::Authenticator auth{std::nullopt};
  protocol::MemoryPipe pipe;
  protocol::LocalLink link{auth, 1, protocol::ChannelModel(protocol::parse_channel_spec("none")), pipe.a(), false};
  protocol::RemoteLink remote{auth, 2, protocol::ChannelModel(protocol::parse_channel_spec("none")), pipe.b(), true};
  ScriptedHapticDevice device;
  local::LocalStation station{local::LocalStationConfig{}, device, link, nullptr};
  std::int64_t now_ns = 0;

  // One tick; the remote answers every command with gamma_r (and optionally B).
  void tick(double gamma_r = 0.0) {
    station.step(now_ns, 0.001);
    remote.service(now_ns);
    if (remote.receiver().take_fresh()) {
      protocol::FeedbackMsg fb;
      fb.gamma_r_rad = gamma_r;
      fb.grasp_state = protocol::GraspState::kHolding;
      remote.send(fb, now_ns);
    }
    now_ns += kNsPerMs;
  }
  std::uint64_t commands_received() const { return remote.receiver().counters().accepted; }
};
}  // namespace

TEST(LocalStation, AFailedReadLatchesZeroTorqueAndTellsTheRemote) {
  Rig r;
  r.device.reads = {Read{local::DeviceStatus::kOk, 0.1}, Read{local::DeviceStatus::kOk, 0.1}};
  for (int i = 0; i < 10; ++i) r.tick();
  const auto sent_before = r.commands_received();
  ASSERT_GT(sent_before, 0u);
  const double gamma_l_before = r.remote.receiver().newest().gamma_l_rad;
  EXPECT_EQ(r.remote.receiver().newest().flags, 0);
  r.device.reads = {Read{local::DeviceStatus::kFault, 0.0}, Read{local::DeviceStatus::kOk, 0.3}};
  const std::size_t writes_before = r.device.writes.size();
  r.tick();
  ASSERT_GT(r.device.writes.size(), writes_before);
  EXPECT_EQ(r.device.writes.back(), 0.0);
  EXPECT_EQ(r.station.device_errors(), 1u);
  EXPECT_TRUE(r.station.status().device_fault);
  // The remote hears of it in the same tick: the held gamma^l with the device-fault flag.
  EXPECT_EQ(r.commands_received(), sent_before + 1);
  EXPECT_EQ(r.remote.receiver().newest().flags, protocol::kCommandFlagDeviceFault);
  EXPECT_EQ(r.remote.receiver().newest().gamma_l_rad, gamma_l_before);
  // The device is back, and the operator has not asked: the fault stays, the torque stays 0.
  for (int i = 0; i < 2000; ++i) r.tick();
  EXPECT_TRUE(r.station.status().device_fault);
  EXPECT_EQ(r.device.writes.back(), 0.0);
  EXPECT_EQ(r.remote.receiver().newest().flags, protocol::kCommandFlagDeviceFault);
  EXPECT_EQ(r.station.rearms(), 0u);
}

TEST(LocalStation, ARearmIsRefusedWhileTheDeviceIsNotHealthy) {
  Rig r;
  for (int i = 0; i < 5; ++i) r.tick();
  r.device.reads = {Read{local::DeviceStatus::kFault, 0.0}};
  r.tick();
  r.device.rearm_status = local::DeviceStatus::kFault;
  r.station.request_rearm();
  r.tick();
  EXPECT_TRUE(r.station.status().device_fault);
  EXPECT_EQ(r.station.status().rearms_refused, 1u);
  r.device.rearm_status = local::DeviceStatus::kOk;
  r.tick();  // a refused request is not kept for later: the operator asks again
  EXPECT_TRUE(r.station.status().device_fault);
}

TEST(LocalStation, AfterARearmTheTorqueRampsUpNeverAStep) {
  Rig r;
  r.device.reads = {Read{local::DeviceStatus::kOk, 0.5}};
  for (int i = 0; i < 3000; ++i) r.tick(0.0);  // gamma^l = 0.2 rad, gamma^r = 0: a steady pull
  const double full = r.device.writes.back();
  ASSERT_LT(full, -0.05);
  r.device.reads = {Read{local::DeviceStatus::kFault, 0.0}, Read{local::DeviceStatus::kOk, 0.5}};
  r.tick(0.0);
  for (int i = 0; i < 100; ++i) r.tick(0.0);
  EXPECT_EQ(r.device.writes.back(), 0.0);
  r.station.request_rearm();
  const std::size_t from = r.device.writes.size();
  for (int i = 0; i < 1200; ++i) r.tick(0.0);  // the default ramp is 1 s
  EXPECT_FALSE(r.station.status().device_fault);
  EXPECT_EQ(r.remote.receiver().newest().flags, 0);
  double largest_step = 0.0;
  for (std::size_t i = from + 1; i < r.device.writes.size(); ++i) {
    largest_step = std::max(largest_step, std::abs(r.device.writes[i] - r.device.writes[i - 1]));
  }
  EXPECT_LE(largest_step, 0.05 * 1.8);                                          // <= 5 % of the device's limit per tick
  EXPECT_NEAR(r.device.writes[from + 500], 0.5 * full, 0.05 * std::abs(full));  // halfway at 0.5 s
  EXPECT_NEAR(r.device.writes.back(), full, 1e-3);
}

TEST(LocalStation, ACouplingOffLongerThanTheLinkTimeoutStartsAgainFromHere) {
  for (const double off_s : {0.2, 2.0}) {
    Rig r;
    for (int i = 0; i < 5; ++i) r.tick();
    r.device.reads = {Read{local::DeviceStatus::kFault, 0.0}, Read{local::DeviceStatus::kOk, 0.0}};
    for (int i = 0; i < static_cast<int>(off_s * 1000); ++i) r.tick();
    r.station.request_rearm();
    r.tick();
    EXPECT_EQ(r.station.rearms(), 1u);
    EXPECT_EQ(r.station.coupling_restarts(), off_s > 1.0 ? 1u : 0u) << off_s;
  }
}

TEST(LocalStation, ANonFiniteAngleIsTreatedAsAFailedRead) {
  Rig r;
  for (int i = 0; i < 5; ++i) r.tick();
  r.device.reads = {Read{local::DeviceStatus::kOk, NAN}};
  r.tick();
  EXPECT_EQ(r.device.writes.back(), 0.0);
  EXPECT_EQ(r.station.device_errors(), 1u);
  EXPECT_TRUE(r.station.status().device_fault);
  EXPECT_EQ(r.remote.receiver().newest().flags, protocol::kCommandFlagDeviceFault);
}

TEST(LocalStation, AFailedWriteLatchesTheFaultAndTheRemoteIsTold) {
  Rig r;
  r.device.write_status = local::DeviceStatus::kFault;
  r.tick();
  EXPECT_EQ(r.station.device_errors(), 1u);
  EXPECT_TRUE(r.station.status().device_fault);
  EXPECT_EQ(r.commands_received(), 1u);
  EXPECT_EQ(r.remote.receiver().newest().flags, protocol::kCommandFlagDeviceFault);
}

TEST(LocalStation, LinkLostAfterTheTimeoutAndBackWithTheNextFeedback) {
  Rig r;
  for (int i = 0; i < 5; ++i) r.tick();
  EXPECT_EQ(r.station.status().link, local::LinkState::kOk);
  // The remote goes silent: 1 s of ticks with nothing coming back.
  for (int i = 0; i < 1100; ++i) {
    r.station.step(r.now_ns, 0.001);
    r.now_ns += kNsPerMs;
  }
  EXPECT_EQ(r.station.status().link, local::LinkState::kLost);
  r.remote.service(r.now_ns);  // the commands queued meanwhile
  r.tick();
  r.tick();
  EXPECT_EQ(r.station.status().link, local::LinkState::kOk);
}
