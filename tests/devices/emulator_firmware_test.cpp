// The emulator's firmware models: the replies and the traps of the real devices that the
// drivers must handle (mode switching resets the targets, commands during the DSA's boot are
// lost, frames never faster than the line).
#include <gtest/gtest.h>

#include <algorithm>

#include "../../sim/emulator/dsa_firmware.hpp"
#include "../../sim/emulator/sdh2_firmware.hpp"
#include "telemanip/devices/dsa/dsa_protocol.hpp"

using namespace telemanip;
using namespace telemanip::emulator;

TEST(Sdh2Firmware, RepliesLikeTheHand) {
  Sdh2Firmware fw({90, -14, 24, -60, 0, -14, 24});
  EXPECT_EQ(fw.handle("ver", false), "VER=0.0.3.3\r\n");
  EXPECT_EQ(fw.handle(" ", false), "");  // " \r\n" ends a half-sent command: silence
  EXPECT_EQ(fw.handle("bogus", false), "E13\r\n");
  EXPECT_EQ(fw.handle("p=1,2", false), "E11\r\n");
  EXPECT_EQ(fw.handle("p(1)=100", false), "E24\r\n");
  EXPECT_EQ(fw.handle("v=-5,0,0,0,0,0,0", false), "E24\r\n");  // no negative velocity in pose mode
  EXPECT_EQ(fw.handle("x", true), "E32\r\n");
  EXPECT_EQ(fw.handle("p(3)=      12.000", false), "P(3)=12.000\r\n");  // SDHLib pads with spaces
  EXPECT_EQ(fw.handle("tpap=90,-10,20,-60,0,-10,20", false),
            "TPAP=90.000,-14.000,24.000,-60.000,0.000,-14.000,24.000\r\n");  // the actual angles
}

TEST(Sdh2Firmware, SwitchingTheModeResetsTheTargets) {
  Sdh2Firmware fw({90, -14, 24, -60, 0, -14, 24});
  fw.handle("power=1,1,1,1,1,1,1", false);
  fw.handle("p=90,-10,20,-60,0,-10,20", false);
  fw.handle("con=1", false);
  fw.handle("con=0", false);
  EXPECT_EQ(fw.handle("p", false), "P=0.000,0.000,0.000,0.000,0.000,0.000,0.000\r\n");
}

TEST(Sdh2Firmware, AMoveRunsAtTheCommandedVelocityAndARefusingMotorStays) {
  Sdh2Firmware fw({90, 0, 0, 0, 0, 0, 0});
  fw.handle("power=1,1,1,1,1,1,1", false);
  fw.handle("v=20,50,50,50,50,50,50", false);
  fw.handle("p=90,10,10,0,0,0,0", false);
  fw.faults.refuse_mask = 1u << 2;
  EXPECT_EQ(fw.handle("m", false), "M=0.200\r\n");
  for (int i = 0; i < 100; ++i) fw.tick(0.001);
  EXPECT_NEAR(fw.setpoint_deg()[1], 5.0, 1e-9);
  EXPECT_DOUBLE_EQ(fw.setpoint_deg()[2], 0.0);
}

TEST(DsaFirmware, IsSilentWhileItBootsThenAnswersAndPushes) {
  DsaFirmwareParams p;
  p.boot_s = 1.0;
  DsaFirmware fw(p, 0);
  std::array<std::uint8_t, 16> cmd{};
  const std::uint8_t push[3] = {devices::dsa::kAcquireFlag | devices::dsa::kRleFlag, 1, 0};
  const std::size_t n = devices::dsa::encode_packet(devices::dsa::kAcquisition, push, cmd);
  std::vector<std::uint8_t> out;
  std::array<devices::TactileFrame, 2> pads{};
  fw.receive(std::span(cmd.data(), n), 500'000'000);  // during the boot: lost
  fw.tick(500'000'000, true, pads, out);
  EXPECT_EQ(fw.counters().commands, 0u);
  out.clear();
  fw.receive(std::span(cmd.data(), n), 1'100'000'000);
  fw.tick(1'100'000'000, true, pads, out);  // the terminal probes of the boot, then the reply
  const std::vector<std::uint8_t> probe = {0x1B, 0x5B, 0x35, 0x6E};
  EXPECT_TRUE(std::search(out.begin(), out.end(), probe.begin(), probe.end()) != out.end());
  const auto pre = std::search_n(out.begin(), out.end(), 3, std::uint8_t{0xAA});
  ASSERT_LE(pre + 4, out.end());
  EXPECT_EQ(pre[3], devices::dsa::kAcquisition);
  out.clear();
  fw.tick(1'101'000'000, false, pads, out);  // the line is busy: no frame
  EXPECT_TRUE(out.empty());
  fw.tick(1'102'000'000, true, pads, out);
  ASSERT_FALSE(out.empty());
  EXPECT_EQ(out[3], devices::dsa::kFrame);
  out.clear();
  fw.tick(1'120'000'000, true, pads, out);  // 18 ms later: not yet (30 fps)
  EXPECT_TRUE(out.empty());
  fw.tick(1'136'000'000, true, pads, out);
  EXPECT_FALSE(out.empty());
}
