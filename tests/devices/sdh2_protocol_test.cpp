// The SDH2's ASCII lines: what the driver sends and how it reads what comes back, including
// the replies a real hand gives when something is wrong.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "telemanip/devices/sdh2/sdh2_protocol.hpp"

using namespace telemanip::devices::sdh2;

TEST(Sdh2Protocol, FormatsAllSevenAxes) {
  char buf[128];
  const std::size_t n = format_set_all("tpap", {90, -10.5, 20, 0, 0, 1.25, -90}, buf);
  EXPECT_EQ(std::string(buf, n), "tpap=90.000,-10.500,20.000,0.000,0.000,1.250,-90.000\r\n");
  EXPECT_EQ(format_set_all("p", {}, std::span<char>(buf, 10)), 0u);  // too small: nothing
  EXPECT_EQ(std::string(buf, format_query("pos", buf)), "pos\r\n");
}

TEST(Sdh2Protocol, ParsesValuesErrorsAndDebugLines) {
  auto r = parse_reply("POS=90.000,-10.500,20.000,0.000,0.000,1.250,-90.000", "pos");
  ASSERT_EQ(r.kind, ReplyKind::kValues);
  EXPECT_EQ(r.count, 7);
  EXPECT_DOUBLE_EQ(r.values[1], -10.5);
  r = parse_reply("P(3)=      12.000", "p(3)");  // SDHLib pads with spaces
  ASSERT_EQ(r.kind, ReplyKind::kValues);
  EXPECT_DOUBLE_EQ(r.values[0], 12.0);
  r = parse_reply("E24", "p");
  ASSERT_EQ(r.kind, ReplyKind::kError);
  EXPECT_EQ(r.error, kErrRange);
  EXPECT_EQ(parse_reply("@Boot: SDH2 ready", "pos").kind, ReplyKind::kDebug);
  EXPECT_EQ(parse_reply("VEL=1,2,3,4,5,6,7", "pos").kind, ReplyKind::kMismatch);
  EXPECT_EQ(parse_reply("POS=1,2,x,4", "pos").kind, ReplyKind::kMalformed);
  EXPECT_EQ(parse_reply("POS=1,2,,4", "pos").kind, ReplyKind::kMalformed);
  EXPECT_EQ(parse_reply("POS 1 2 3", "pos").kind, ReplyKind::kMalformed);
  EXPECT_EQ(parse_reply("POS=1,2,3,4,5,6,7,8,9,10", "pos").kind, ReplyKind::kMalformed);
  r = parse_reply("TEMP=30,31,32,33,34,35,36,40.5,41.5", "temp");  // 7 motors, FPGA, PCB
  ASSERT_EQ(r.kind, ReplyKind::kValues);
  EXPECT_EQ(r.count, 9);
  EXPECT_EQ(parse_reply("VER=0.0.3.3", "ver").kind, ReplyKind::kMalformed);  // not numbers
}

TEST(Sdh2Protocol, LinesSurviveSplitReadsAndOverlongLinesAreFlagged) {
  const std::string stream = "POS=1,2\r\n\r\nE13\n" + std::string(400, 'x') + "\nM=4.5\r\n";
  for (std::size_t cut = 0; cut < stream.size(); cut += 7) {
    LineAssembler a;
    std::vector<std::pair<std::string, bool>> lines;
    auto on = [&](std::string_view l, bool overlong) { lines.emplace_back(std::string(l), overlong); };
    a.feed(std::span<const char>(stream.data(), cut), on);
    a.feed(std::span<const char>(stream.data() + cut, stream.size() - cut), on);
    ASSERT_EQ(lines.size(), 4u);
    EXPECT_EQ(lines[0].first, "POS=1,2");
    EXPECT_EQ(lines[1].first, "E13");
    EXPECT_TRUE(lines[2].second);
    EXPECT_EQ(lines[3].first, "M=4.5");
    EXPECT_FALSE(lines[3].second);
  }
}
