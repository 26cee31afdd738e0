// LocalStation over a MemoryPipe with a scripted device: every fault branch of one tick.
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

TEST(LocalStation, AFailedReadWritesZeroTorqueAndSendsNothing) {
  Rig r;
  r.device.reads = {Read{local::DeviceStatus::kOk, 0.1}, Read{local::DeviceStatus::kOk, 0.1}};
  for (int i = 0; i < 10; ++i) r.tick();
  const auto sent_before = r.commands_received();
  ASSERT_GT(sent_before, 0u);
  r.device.reads = {Read{local::DeviceStatus::kFault, 0.0}, Read{local::DeviceStatus::kOk, 0.1}};
  const std::size_t writes_before = r.device.writes.size();
  r.tick();
  ASSERT_EQ(r.device.writes.size(), writes_before + 1);
  EXPECT_EQ(r.device.writes.back(), 0.0);
  EXPECT_EQ(r.commands_received(), sent_before);  // nothing left for this tick
  EXPECT_EQ(r.station.device_errors(), 1u);
  EXPECT_TRUE(r.station.status().device_fault);
  r.tick();  // the device is back
  EXPECT_FALSE(r.station.status().device_fault);
  EXPECT_EQ(r.commands_received(), sent_before + 1);
}

TEST(LocalStation, ANonFiniteAngleIsTreatedAsAFailedRead) {
  Rig r;
  r.device.reads = {Read{local::DeviceStatus::kOk, NAN}};
  r.tick();
  EXPECT_EQ(r.device.writes.back(), 0.0);
  EXPECT_EQ(r.commands_received(), 0u);
  EXPECT_EQ(r.station.device_errors(), 1u);
}

TEST(LocalStation, AFailedWriteIsCountedAndTheCommandStillLeaves) {
  Rig r;
  r.device.write_status = local::DeviceStatus::kFault;
  r.tick();
  EXPECT_EQ(r.station.device_errors(), 1u);
  EXPECT_TRUE(r.station.status().device_fault);
  EXPECT_EQ(r.commands_received(), 1u);  // the operator's motion is still news to the remote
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
