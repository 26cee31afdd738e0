#include "telemanip/protocol/codec.hpp"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "telemanip/protocol/session_cipher.hpp"
#include "test_util.hpp"

using namespace telemanip::protocol;

namespace {
CommandMsg sample_command() {
  CommandMsg m;
  m.header = {0x0102030405060708ull, 3, 1000};
  m.gamma_l_rad = 0.5;
  m.q_l_rad = 1.0;
  m.port_value = -3.0;
  m.port = PortKind::kWave;
  return m;
}
FeedbackMsg sample_feedback() {
  FeedbackMsg m;
  m.header = {0x1112131415161718ull, 0x0a0b, -2};
  m.gamma_r_rad = -0.5;
  m.b = 1;
  m.grasp_state = GraspState::kHolding;
  m.flags = kFlagCommandTimeout | kFlagSafeStop;
  m.f_k_n = 5.0;
  m.beta1_rad = 0.25;
  m.beta2_rad = 2.0;
  m.alpha_rad = 0.125;
  m.d_k_mm = 40.0;
  m.echo_sequence = 7;
  m.echo_send_time_ns = 0x123456789ll;
  m.echo_hold_ns = 5;
  m.port_value = 0.75;
  return m;
}
const std::string kZeroTag(32, '0');  // --insecure: tag all zeros
}  // namespace

TEST(Codec, CommandGoldenBytes) {
  DatagramBuffer buf{};
  const auto n = encode(sample_command(), buf);
  ASSERT_EQ(n, kCommandDatagramSize);
  seal_insecure(std::span(buf.data(), n));
  EXPECT_EQ(hexify(std::span(buf.data(), n)),
            "544d0501"
            "0807060504030201"
            "0300000000000000"
            "e803000000000000"
            "000000000000e03f"  // gamma_l 0.5
            "000000000000f03f"  // q_l 1
            "00000000000008c0"  // port_value -3
            "01"                // port: wave
            "00"                // flags
                + kZeroTag);
}

TEST(Codec, FeedbackGoldenBytes) {
  DatagramBuffer buf{};
  const auto n = encode(sample_feedback(), buf);
  ASSERT_EQ(n, kFeedbackDatagramSize);
  seal_insecure(std::span(buf.data(), n));
  EXPECT_EQ(hexify(std::span(buf.data(), n)),
            "544d0502"
            "1817161514131211"
            "0b0a000000000000"
            "feffffffffffffff"
            "000000000000e0bf"  // gamma_r -0.5
            "01"                // B
            "03"                // holding
            "0300"              // flags
            "0000000000001440"  // f_k 5
            "000000000000d03f"  // beta1 0.25
            "0000000000000040"  // beta2 2
            "000000000000c03f"  // alpha 0.125
            "0000000000004440"  // d_k 40
            "0700000000000000"
            "8967452301000000"
            "0500000000000000"
            "000000000000e83f"  // port_value 0.75
                + kZeroTag);
}

// The sealed bytes under a fixed session are pinned, with an independent implementation, in
// wire_vectors_test.cpp.

TEST(Codec, RoundTripRandomValues) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> angle(-10.0, 10.0);
  for (int i = 0; i < 2000; ++i) {
    CommandMsg c;
    c.header = {rng() | 1, rng(), static_cast<std::int64_t>(rng() >> 1)};
    c.gamma_l_rad = angle(rng);
    c.q_l_rad = angle(rng) * 1e-300;  // subnormals survive too
    c.port_value = angle(rng);
    c.port = static_cast<PortKind>(rng() % static_cast<int>(PortKind::kCount));
    DatagramBuffer buf{};
    const auto n = encode(c, buf);
    CommandMsg back;
    ASSERT_EQ(decode(std::span<const std::uint8_t>(buf.data(), n), back), DecodeStatus::kOk);
    EXPECT_EQ(back.port_value, c.port_value);
    EXPECT_EQ(back.port, c.port);
    EXPECT_EQ(back.header.session_id, c.header.session_id);
    EXPECT_EQ(back.header.sequence, c.header.sequence);
    EXPECT_EQ(back.header.send_time_ns, c.header.send_time_ns);
    EXPECT_EQ(back.gamma_l_rad, c.gamma_l_rad);
    EXPECT_EQ(back.q_l_rad, c.q_l_rad);

    FeedbackMsg f;
    f.header = {rng() | 1, rng(), static_cast<std::int64_t>(rng() >> 1)};
    f.gamma_r_rad = angle(rng);
    f.b = static_cast<std::uint8_t>(rng() & 1);
    f.grasp_state = static_cast<GraspState>(rng() % static_cast<int>(GraspState::kCount));
    f.flags = static_cast<std::uint16_t>(rng());
    f.f_k_n = angle(rng);
    f.beta1_rad = angle(rng);
    f.beta2_rad = angle(rng);
    f.alpha_rad = angle(rng);
    f.d_k_mm = angle(rng) * 100;
    f.echo_sequence = rng();
    f.echo_send_time_ns = static_cast<std::int64_t>(rng() >> 1);
    f.echo_hold_ns = static_cast<std::int64_t>(rng() >> 2);
    f.port_value = angle(rng);
    const auto m = encode(f, buf);
    FeedbackMsg fb;
    ASSERT_EQ(decode(std::span<const std::uint8_t>(buf.data(), m), fb), DecodeStatus::kOk);
    EXPECT_EQ(fb.gamma_r_rad, f.gamma_r_rad);
    EXPECT_EQ(fb.b, f.b);
    EXPECT_EQ(fb.grasp_state, f.grasp_state);
    EXPECT_EQ(fb.flags, f.flags);
    EXPECT_EQ(fb.f_k_n, f.f_k_n);
    EXPECT_EQ(fb.beta1_rad, f.beta1_rad);
    EXPECT_EQ(fb.beta2_rad, f.beta2_rad);
    EXPECT_EQ(fb.alpha_rad, f.alpha_rad);
    EXPECT_EQ(fb.d_k_mm, f.d_k_mm);
    EXPECT_EQ(fb.echo_sequence, f.echo_sequence);
    EXPECT_EQ(fb.echo_send_time_ns, f.echo_send_time_ns);
    EXPECT_EQ(fb.echo_hold_ns, f.echo_hold_ns);
    EXPECT_EQ(fb.port_value, f.port_value);
  }
}

TEST(Codec, RejectsTruncatedOversizedAndBadLength) {
  DatagramBuffer buf{};
  const auto n = encode(sample_command(), buf);
  CommandMsg out;
  EXPECT_EQ(decode(std::span<const std::uint8_t>(buf.data(), n - 1), out), DecodeStatus::kTruncated);
  EXPECT_EQ(decode(std::span<const std::uint8_t>(buf.data(), 10), out), DecodeStatus::kTruncated);
  std::array<std::uint8_t, kMaxDatagramSize + 1> big{};
  std::copy(buf.begin(), buf.begin() + static_cast<long>(n), big.begin());
  EXPECT_EQ(decode(std::span<const std::uint8_t>(big.data(), big.size()), out), DecodeStatus::kOversized);
  EXPECT_EQ(decode(std::span<const std::uint8_t>(big.data(), n + 8), out), DecodeStatus::kBadLength);
}

TEST(Codec, RejectsWrongMagicVersionType) {
  DatagramBuffer buf{};
  const auto n = encode(sample_command(), buf);
  CommandMsg out;
  auto with = [&](std::size_t at, std::uint8_t v) {
    DatagramBuffer b = buf;
    b[at] = v;
    return decode(std::span<const std::uint8_t>(b.data(), n), out);
  };
  EXPECT_EQ(with(0, 0x00), DecodeStatus::kBadMagic);
  EXPECT_EQ(with(1, 0x00), DecodeStatus::kBadMagic);
  EXPECT_EQ(with(2, kWireVersion + 1), DecodeStatus::kBadVersion);
  EXPECT_EQ(with(3, kTypeFeedback), DecodeStatus::kBadType);
  EXPECT_EQ(with(3, 0x7f), DecodeStatus::kBadType);
}

TEST(Codec, RejectsNonFiniteFields) {
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                     -std::numeric_limits<double>::infinity()}) {
    CommandMsg c = sample_command();
    c.q_l_rad = bad;
    DatagramBuffer buf{};
    const auto n = encode(c, buf);
    CommandMsg out;
    EXPECT_EQ(decode(std::span<const std::uint8_t>(buf.data(), n), out), DecodeStatus::kNonFinite);
    FeedbackMsg f = sample_feedback();
    f.d_k_mm = bad;
    auto m = encode(f, buf);
    FeedbackMsg fo;
    EXPECT_EQ(decode(std::span<const std::uint8_t>(buf.data(), m), fo), DecodeStatus::kNonFinite);
    c = sample_command();
    c.port_value = bad;
    m = encode(c, buf);
    EXPECT_EQ(decode(std::span<const std::uint8_t>(buf.data(), m), out), DecodeStatus::kNonFinite);
    f = sample_feedback();
    f.port_value = bad;
    m = encode(f, buf);
    EXPECT_EQ(decode(std::span<const std::uint8_t>(buf.data(), m), fo), DecodeStatus::kNonFinite);
  }
}

TEST(Codec, RejectsOutOfRangeFeedback) {
  DatagramBuffer buf{};
  FeedbackMsg f = sample_feedback();
  auto n = encode(f, buf);
  buf[kHeaderSize + 8] = 2;  // B must be 0 or 1
  FeedbackMsg out;
  EXPECT_EQ(decode(std::span<const std::uint8_t>(buf.data(), n), out), DecodeStatus::kOutOfRange);
  n = encode(f, buf);
  buf[kHeaderSize + 9] = static_cast<std::uint8_t>(GraspState::kCount);
  EXPECT_EQ(decode(std::span<const std::uint8_t>(buf.data(), n), out), DecodeStatus::kOutOfRange);
}

TEST(Codec, RejectsAnUnknownPortKind) {
  DatagramBuffer buf{};
  const auto n = encode(sample_command(), buf);
  buf[kHeaderSize + 24] = static_cast<std::uint8_t>(PortKind::kCount);
  CommandMsg out;
  EXPECT_EQ(decode(std::span<const std::uint8_t>(buf.data(), n), out), DecodeStatus::kOutOfRange);
  buf[kHeaderSize + 24] = static_cast<std::uint8_t>(PortKind::kEnergy);
  ASSERT_EQ(decode(std::span<const std::uint8_t>(buf.data(), n), out), DecodeStatus::kOk);
  EXPECT_EQ(out.port, PortKind::kEnergy);
}

TEST(Codec, TheCommandFlagsRoundTripAndUndefinedBitsAreRejected) {
  CommandMsg c = sample_command();
  c.flags = kCommandFlagDeviceFault;
  DatagramBuffer buf{};
  const auto n = encode(c, buf);
  CommandMsg out;
  ASSERT_EQ(decode(std::span<const std::uint8_t>(buf.data(), n), out), DecodeStatus::kOk);
  EXPECT_EQ(out.flags, kCommandFlagDeviceFault);
  for (int bit = 1; bit < 8; ++bit) {
    buf[kHeaderSize + 25] = static_cast<std::uint8_t>(1u << bit);
    EXPECT_EQ(decode(std::span<const std::uint8_t>(buf.data(), n), out), DecodeStatus::kOutOfRange) << bit;
  }
}
