// The DSACON32m codec against the vectors in DEVICES.md, and its parser against what a serial
// line does to packets: garbage, split reads, corrupted CRCs, oversize headers.
#include <gtest/gtest.h>

#include <numeric>
#include <random>
#include <vector>

#include "telemanip/devices/dsa/dsa_protocol.hpp"
#include "telemanip/devices/dsa/pad_layout.hpp"

using namespace telemanip::devices;
using namespace telemanip::devices::dsa;

namespace {
std::vector<std::uint8_t> packet(std::uint8_t id, std::vector<std::uint8_t> payload) {
  std::vector<std::uint8_t> out(kMaxPacketBytes);
  out.resize(encode_packet(id, payload, out));
  return out;
}

struct Collected {
  std::vector<std::pair<std::uint8_t, std::vector<std::uint8_t>>> packets;
  void operator()(const Packet& p) {
    packets.emplace_back(p.id, std::vector<std::uint8_t>(p.payload.begin(), p.payload.end()));
  }
};
}  // namespace

TEST(DsaProtocol, CrcMatchesTheControllersVectors) {
  const std::string check = "123456789";
  EXPECT_EQ(crc16(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(check.data()), check.size())),
            0x6EB4);
  EXPECT_EQ(packet(kAcquisition, {0x00, 0x00, 0x00}),
            (std::vector<std::uint8_t>{0xaa, 0xaa, 0xaa, 0x03, 0x03, 0x00, 0x00, 0x00, 0x00, 0x8d, 0x00}));
  EXPECT_EQ(packet(kAcquisition, {kAcquireFlag | kRleFlag, 0x01, 0x00}),
            (std::vector<std::uint8_t>{0xaa, 0xaa, 0xaa, 0x03, 0x03, 0x00, 0x81, 0x01, 0x00, 0x7c, 0x5c}));
  EXPECT_EQ(packet(kMatrixInfo, {0x00}),
            (std::vector<std::uint8_t>{0xaa, 0xaa, 0xaa, 0x0b, 0x01, 0x00, 0x00, 0xcb, 0xfb}));
  EXPECT_EQ(packet(kAcquisition, {0x00, 0x00}),
            (std::vector<std::uint8_t>{0xaa, 0xaa, 0xaa, 0x03, 0x02, 0x00, 0x00, 0x00, 0x4b, 0xb9}));
  EXPECT_EQ(packet(kControllerInfo, {}), (std::vector<std::uint8_t>{0xaa, 0xaa, 0xaa, 0x01, 0x00, 0x00}));
}

TEST(DsaProtocol, ParserFindsPacketsInGarbageAndSplitReads) {
  std::vector<std::uint8_t> stream = {0x12, 0xaa, 0x55, 0xaa, 0xaa};  // garbage, a partial preamble
  const auto a = packet(kAcquisition, {0x00, 0x00});
  const auto b = packet(kFrame, {1, 2, 3, 4, 0, 9, 9});
  stream.insert(stream.end(), a.begin(), a.end());
  stream.insert(stream.end(), {0xde, 0xad});
  stream.insert(stream.end(), b.begin(), b.end());
  // Every split point: fed in two reads, the same two packets come out.
  for (std::size_t cut = 0; cut <= stream.size(); ++cut) {
    PacketParser parser;
    Collected got;
    parser.feed(std::span(stream).first(cut), got);
    parser.feed(std::span(stream).subspan(cut), got);
    ASSERT_EQ(got.packets.size(), 2u) << "cut at " << cut;
    EXPECT_EQ(got.packets[0].first, kAcquisition);
    EXPECT_EQ(got.packets[1].first, kFrame);
    EXPECT_EQ(got.packets[1].second.size(), 7u);
  }
}

TEST(DsaProtocol, ACorruptedPacketIsCountedAndTheNextOneStillParses) {
  auto bad = packet(kFrame, {1, 2, 3, 4, 0, 7, 7});
  bad[8] ^= 0x40;  // one bit of the payload
  const auto good = packet(kFrame, {5, 6, 7, 8, 0, 1, 1});
  std::vector<std::uint8_t> stream = bad;
  stream.insert(stream.end(), good.begin(), good.end());
  PacketParser parser;
  Collected got;
  parser.feed(stream, got);
  ASSERT_EQ(got.packets.size(), 1u);
  EXPECT_EQ(got.packets[0].second[0], 5);
  EXPECT_EQ(parser.counters().crc_errors, 1u);
}

TEST(DsaProtocol, AnOversizeHeaderIsSkippedWithoutWaitingForItsPayload) {
  std::vector<std::uint8_t> stream = {0xaa, 0xaa, 0xaa, 0x00, 0xff, 0xff};  // 65535 bytes announced
  const auto good = packet(kAcquisition, {0, 0});
  stream.insert(stream.end(), good.begin(), good.end());
  PacketParser parser;
  Collected got;
  parser.feed(stream, got);
  ASSERT_EQ(got.packets.size(), 1u);
  EXPECT_EQ(parser.counters().oversize, 1u);
}

TEST(DsaProtocol, FramesRoundTripRawAndRle) {
  std::vector<std::uint16_t> texels(kFrameTexels, 0);
  std::mt19937 rng(3);
  for (int i = 100; i < 140; ++i) texels[i] = static_cast<std::uint16_t>(rng() % 4096);
  for (const bool rle : {false, true}) {
    std::vector<std::uint8_t> payload(5 + 2 * kFrameTexels);
    payload.resize(encode_frame(0xFFFFFFF0u, texels, rle, payload));
    std::vector<std::uint16_t> back(kFrameTexels, 1);
    FrameHeader h;
    ASSERT_EQ(decode_frame(payload, h, back), FrameError::kNone);
    EXPECT_EQ(back, texels);
    EXPECT_EQ(h.timestamp_ms, 0xFFFFFFF0u);
    EXPECT_EQ((h.flags & kRleFlag) != 0, rle);
    if (rle) {
      EXPECT_LT(payload.size(), 200u);  // a mostly empty frame is small: RS232 needs that
    }
  }
}

TEST(DsaProtocol, AnRleFrameWithTheWrongCountIsRejected) {
  std::vector<std::uint16_t> texels(kFrameTexels, 0);
  std::vector<std::uint8_t> payload(5 + 2 * kFrameTexels);
  payload.resize(encode_frame(1, texels, true, payload));
  payload.resize(payload.size() - 2);  // one run fewer
  std::vector<std::uint16_t> back(kFrameTexels);
  FrameHeader h;
  EXPECT_EQ(decode_frame(payload, h, back), FrameError::kRleCount);
  payload.push_back(0x00);
  payload.push_back(0xF0);  // 15 more zeros than fit
  payload.push_back(0x00);
  payload.push_back(0xF0);
  EXPECT_EQ(decode_frame(payload, h, back), FrameError::kRleCount);
  EXPECT_EQ(decode_frame(std::span(payload).first(3), h, back), FrameError::kShort);
}

TEST(DsaPadLayout, TheDistalPadMapsToItsSixtyEightActiveCells) {
  const auto idx = distal_pad_indices(1, false);
  EXPECT_EQ(matrix_offset(1), 84);
  EXPECT_EQ(matrix_offset(5), 84 * 3 + 78 * 2);
  // Row 0 of the layout (at the distal joint) is y = 12, six wide; the last row y = 0, x 1..4.
  EXPECT_EQ(idx[0], 84 + 12 * 6 + 0);
  EXPECT_EQ(idx[5], 84 + 12 * 6 + 5);
  EXPECT_EQ(idx[67], 84 + 0 * 6 + 4);
  EXPECT_EQ(idx[64], 84 + 0 * 6 + 1);
  // No cell twice, none masked (x 0 and 5 at y < 5).
  std::vector<int> sorted(idx.begin(), idx.end());
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end());
  for (const int i : idx) {
    const int local = i - 84, y = local / 6, x = local % 6;
    EXPECT_FALSE(y < 5 && (x == 0 || x == 5)) << "masked cell " << i;
  }
  EXPECT_EQ(distal_pad_indices(1, true)[0], 84 + 12 * 6 + 5);
}

TEST(DsaProtocol, MatrixInfoRoundTrips) {
  MatrixInfo in{0, 3.4f, 3.4f, 6, 13};
  std::vector<std::uint8_t> payload(kMatrixInfoBytes);
  encode_matrix_info(in, payload);
  MatrixInfo out;
  ASSERT_TRUE(decode_matrix_info(payload, out));
  EXPECT_EQ(out.cells_x, 6);
  EXPECT_EQ(out.cells_y, 13);
  EXPECT_FLOAT_EQ(out.texel_width_mm, 3.4f);
  EXPECT_FALSE(decode_matrix_info(std::span(payload).first(51), out));
}
