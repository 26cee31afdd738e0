#include "telemanip/protocol/link.hpp"

#include <gtest/gtest.h>

#include "telemanip/common/clock.hpp"
#include "telemanip/common/config_error.hpp"
#include "telemanip/protocol/memory_transport.hpp"
#include "telemanip/protocol/udp_transport.hpp"

#include <vector>

using namespace telemanip;
using namespace telemanip::protocol;

namespace {
Key test_key() {
  Key k{};
  k.fill(7);
  return k;
}
}  // namespace

TEST(Link, CommandsAndFeedbackCrossAMemoryPipeWithDelay) {
  Authenticator auth(test_key());
  MemoryPipe pipe;
  LocalLink local(auth, 1, ChannelModel(parse_channel_spec("constant:delay=0.1")), pipe.a(), false);
  RemoteLink remote(auth, 2, ChannelModel(parse_channel_spec("constant:delay=0.2")), pipe.b(), true);
  establish_in_process(local.channel(), remote.channel(), 0);
  std::int64_t first_rx_ns = -1;
  for (std::int64_t t = 0; t <= 400 * kNsPerMs; t += kNsPerMs) {
    CommandMsg c;
    c.gamma_l_rad = ns_to_s(t);
    local.send(c, t);
    local.service(t);
    remote.service(t);
    if (remote.receiver().has_message() && first_rx_ns < 0) first_rx_ns = t;
    if (remote.receiver().has_message()) {
      FeedbackMsg f;
      f.gamma_r_rad = remote.receiver().newest().gamma_l_rad;
      remote.send(f, t);
    }
  }
  EXPECT_EQ(first_rx_ns, 100 * kNsPerMs);
  local.service(400 * kNsPerMs);  // picks up what the remote's shim released at 400 ms
  // At 400 ms the local side holds feedback sent at 200 ms, echoing the command sent at 100 ms.
  ASSERT_TRUE(local.receiver().has_message());
  EXPECT_NEAR(local.receiver().newest().gamma_r_rad, 0.1, 1e-9);
  EXPECT_EQ(local.receiver().counters().rejected_total(), 0u);
}

TEST(Link, TheFirstHandshakeCostsTwoRoundTripsThroughTheShims) {
  // HELLO 100 ms out, COOKIE 200 ms back, the HELLO again with the cookie 100 ms out (sent at
  // 301 ms: in this loop the local side is serviced before the remote releases what is due),
  // WELCOME 200 ms back, then the command's 100 ms: it arrives at 702 ms. The remote holds a
  // session from then; its first feedback is back at 903 ms.
  Authenticator auth(test_key());
  MemoryPipe pipe;
  LocalLink local(auth, 1, ChannelModel(parse_channel_spec("constant:delay=0.1")), pipe.a(), false);
  RemoteLink remote(auth, 2, ChannelModel(parse_channel_spec("constant:delay=0.2")), pipe.b(), true);
  std::int64_t first_command_ns = -1, first_feedback_ns = -1;
  for (std::int64_t t = 0; t <= 1000 * kNsPerMs; t += kNsPerMs) {
    local.service(t);
    local.send(CommandMsg{}, t);
    remote.service(t);
    remote.send(FeedbackMsg{}, t);
    if (first_command_ns < 0 && remote.receiver().has_message()) first_command_ns = t;
    if (first_feedback_ns < 0 && local.receiver().has_message()) first_feedback_ns = t;
  }
  EXPECT_EQ(first_command_ns, 702 * kNsPerMs);
  EXPECT_EQ(first_feedback_ns, 903 * kNsPerMs);
  EXPECT_EQ(local.channel().counters().hellos_sent, 2u);
  EXPECT_EQ(remote.channel().counters().cookies_sent, 1u);
  EXPECT_EQ(remote.channel().counters().hellos_accepted, 1u);
  EXPECT_EQ(remote.channel().counters().sessions_confirmed, 1u);
  EXPECT_EQ(remote.receiver().counters().rejected_total(), 0u);
  EXPECT_EQ(local.receiver().counters().rejected_total(), 0u);
  EXPECT_GT(local.counters().no_session, 0u);  // nothing left unsealed before the session
}

TEST(Link, UdpLoopbackHandshakesDeliversAndRejectsWrongKey) {
  Authenticator auth(test_key());
  Key other = test_key();
  other[0] ^= 1;
  Authenticator wrong(other);
  UdpTransport remote_socket(parse_endpoint("127.0.0.1:0", true), std::nullopt);
  const Endpoint remote_ep{"127.0.0.1", remote_socket.local_port()};
  UdpTransport local_socket(parse_endpoint("127.0.0.1:0", true), remote_ep);
  UdpTransport attacker_socket(parse_endpoint("127.0.0.1:0", true), remote_ep);
  MonotonicClock clock;
  LocalLink local(auth, 1, ChannelModel(parse_channel_spec("none")), local_socket, false);
  LocalLink attacker(wrong, 9, ChannelModel(parse_channel_spec("none")), attacker_socket, false);
  RemoteLink remote(auth, 2, ChannelModel(parse_channel_spec("none")), remote_socket, true);
  // Poll (not sleep) until the command is through, bounded by 2 s: HELLO, WELCOME, command.
  const std::int64_t give_up = clock.now_ns() + 2 * kNsPerSecond;
  CommandMsg c;
  c.gamma_l_rad = 0.25;
  while (!remote.receiver().has_message() && clock.now_ns() < give_up) {
    local.service(clock.now_ns());
    attacker.service(clock.now_ns());  // sends a HELLO under the wrong key
    local.send(c, clock.now_ns());
    remote.service(clock.now_ns());
  }
  ASSERT_TRUE(remote.receiver().has_message());
  EXPECT_DOUBLE_EQ(remote.receiver().newest().gamma_l_rad, 0.25);
  EXPECT_GE(remote.receiver().counters().rejected_for(DecodeStatus::kBadMac), 1u);  // the attacker's HELLO
  EXPECT_EQ(remote.channel().counters().hellos_accepted, 1u);
  // The remote replies to the authenticated sender, not the attacker.
  EXPECT_EQ(remote_socket.peer_string(), "127.0.0.1:" + std::to_string(local_socket.local_port()));
}

TEST(Link, OversizedDatagramIsRejectedAsOversized) {
  Authenticator auth(test_key());
  UdpTransport rx_socket(parse_endpoint("127.0.0.1:0", true), std::nullopt);
  UdpTransport tx_socket(parse_endpoint("127.0.0.1:0", true), Endpoint{"127.0.0.1", rx_socket.local_port()});
  RemoteLink remote(auth, 2, ChannelModel(parse_channel_spec("none")), rx_socket, true);
  std::vector<std::uint8_t> big(1000, 0x54);
  ASSERT_TRUE(tx_socket.send(big));
  MonotonicClock clock;
  const std::int64_t give_up = clock.now_ns() + 2 * kNsPerSecond;
  while (remote.receiver().counters().datagrams < 1 && clock.now_ns() < give_up) remote.service(clock.now_ns());
  EXPECT_EQ(remote.receiver().counters().rejected_for(DecodeStatus::kOversized), 1u);
}

TEST(Link, PortInUseIsConfigError) {
  UdpTransport first(parse_endpoint("127.0.0.1:0", true), std::nullopt);
  EXPECT_THROW(UdpTransport(Endpoint{"127.0.0.1", first.local_port()}, std::nullopt), ConfigError);
  EXPECT_THROW(UdpTransport(Endpoint{"not-an-ip", 1}, std::nullopt), ConfigError);
}

TEST(Link, AFloodOfWellFormedForgeriesCannotHoldServiceInItsLoop) {
  // Datagrams that carry the live session id and fail only the tag: the most expensive kind
  // to reject. However many are pending, one service() call checks at most the per-tick budget.
  Authenticator right(test_key());
  MemoryPipe pipe;
  LocalLink local(right, 1, ChannelModel(parse_channel_spec("none")), pipe.a(), false);
  RemoteLink remote(right, 2, ChannelModel(parse_channel_spec("none")), pipe.b(), true);
  establish_in_process(local.channel(), remote.channel(), 0);
  MessageSender genuine(local.channel(), 5);
  constexpr std::size_t kPending = 10 * kMaxDatagramsPerService;
  for (std::size_t i = 0; i < kPending; ++i) {
    CommandMsg c;
    const auto d = genuine.seal(c, static_cast<std::int64_t>(i));
    std::vector<std::uint8_t> forged(d.begin(), d.end());
    forged.back() ^= 1;
    pipe.b().inject(forged);
  }
  remote.service(0);
  EXPECT_EQ(remote.receiver().counters().datagrams, kMaxDatagramsPerService);
  EXPECT_EQ(remote.receiver().counters().rejected_total(), kMaxDatagramsPerService);
  EXPECT_EQ(remote.counters().receive_capped, 1u);
  // The rest is served over the next ticks, and a genuine command behind them still gets in.
  CommandMsg c;
  c.gamma_l_rad = 0.25;
  pipe.b().inject(genuine.seal(c, 1));
  for (std::int64_t t = 1; t <= 10; ++t) remote.service(t * kNsPerMs);
  EXPECT_EQ(remote.receiver().counters().datagrams, kPending + 1);
  ASSERT_TRUE(remote.receiver().has_message());
  EXPECT_DOUBLE_EQ(remote.receiver().newest().gamma_l_rad, 0.25);
  EXPECT_EQ(remote.counters().receive_capped, 10u);
}

// Both ends with no shim delay and an established session; `sender` forges the local side's
// commands straight into the remote's pipe.
class UndelayedPair : public ::testing::Test {
 protected:
  UndelayedPair() { establish_in_process(local.channel(), remote.channel(), 0); }
  Authenticator right{test_key()};
  MemoryPipe pipe;
  LocalLink local{right, 1, ChannelModel(parse_channel_spec("none")), pipe.a(), false};
  RemoteLink remote{right, 2, ChannelModel(parse_channel_spec("none")), pipe.b(), true};
  MessageSender sender{local.channel(), 5};
};

TEST_F(UndelayedPair, WakeUpsBetweenTicksShareOneBudgetPerTick) {
  for (int i = 0; i < 100; ++i) {
    CommandMsg c;
    pipe.b().inject(sender.seal(c, i));
  }
  // Three wake-ups inside one tick, then the tick: 64 in all, the rest in the next tick.
  EXPECT_FALSE(remote.receive_pending(1) && remote.receive_pending(2) && remote.receive_pending(3));
  remote.service(4);
  EXPECT_EQ(remote.receiver().counters().datagrams, kMaxDatagramsPerService);
  EXPECT_TRUE(remote.receive_pending(5));  // the next tick's budget holds the remaining 36
  EXPECT_EQ(remote.receiver().counters().datagrams, 100u);
  EXPECT_EQ(remote.receiver().newest_receive_ns(), 5);  // stamped when it was taken in
}

TEST_F(UndelayedPair, AWakeUpTakesOneDatagramAndStillCountsAgainstTheTicksBudget) {
  for (int i = 0; i < 3; ++i) {
    CommandMsg c;
    c.gamma_l_rad = 0.1 * (i + 1);
    pipe.b().inject(sender.seal(c, i));
  }
  EXPECT_TRUE(remote.receive_on_wakeup(10));
  EXPECT_EQ(remote.receiver().counters().datagrams, 1u) << "one datagram per wake-up";
  EXPECT_DOUBLE_EQ(remote.receiver().newest().gamma_l_rad, 0.1);
  EXPECT_TRUE(remote.receive_on_wakeup(11));
  EXPECT_TRUE(remote.receive_on_wakeup(12));
  EXPECT_TRUE(remote.receive_on_wakeup(13));  // nothing left: still within the budget
  EXPECT_EQ(remote.receiver().counters().datagrams, 3u);
  EXPECT_EQ(remote.receiver().newest_receive_ns(), 12);
  // A flood: wake-ups one datagram at a time spend the same per-tick budget as a drain.
  remote.service(20);  // a new tick: the budget is whole again
  for (std::size_t i = 0; i < 2 * kMaxDatagramsPerService; ++i) {
    CommandMsg c;
    pipe.b().inject(sender.seal(c, 100 + static_cast<std::int64_t>(i)));
  }
  std::size_t wakeups = 1;
  while (remote.receive_on_wakeup(21)) ASSERT_LT(++wakeups, 2 * kMaxDatagramsPerService);
  EXPECT_EQ(wakeups, kMaxDatagramsPerService) << "the 64th datagram spends the tick's budget";
  EXPECT_EQ(remote.receiver().counters().datagrams, 3u + kMaxDatagramsPerService);
}

TEST_F(UndelayedPair, WithASendClockADatagramIsStampedWhenItLeavesNotAtTheTick) {
  CommandMsg c;
  local.send(c, 1'000);
  remote.service(2'000);
  ASSERT_TRUE(remote.receiver().has_message());
  EXPECT_EQ(remote.receiver().newest().header.send_time_ns, 1'000) << "without a clock: the caller's tick";
  FakeClock send_clock(1'700);
  local.stamp_with(send_clock);
  local.send(c, 1'000);
  remote.service(2'000);
  EXPECT_EQ(remote.receiver().newest().header.send_time_ns, 1'700) << "with one: that clock's now";
}

TEST_F(UndelayedPair, WithASendClockTheRemotesHoldRunsUntilItsAnswerLeaves) {
  FeedbackMsg f;
  f.echo_sequence = 7;
  f.echo_hold_ns = 300;  // measured by the station to its tick, 1'000
  FakeClock send_clock(1'040);
  remote.stamp_with(send_clock);
  remote.send(f, 1'000);
  local.service(2'000);
  ASSERT_TRUE(local.receiver().has_message());
  EXPECT_EQ(local.receiver().newest().header.send_time_ns, 1'040);
  EXPECT_EQ(local.receiver().newest().echo_hold_ns, 340) << "the 40 ns to the seal are part of the hold";
  f.echo_sequence = 0;  // nothing echoed: nothing to extend
  f.echo_hold_ns = 0;
  remote.send(f, 1'000);
  local.service(2'000);
  EXPECT_EQ(local.receiver().newest().echo_hold_ns, 0);
}

// --record's view of a link (LinkObserver): every message sent with the header it was sealed
// with, and every datagram received, handshake or data, with its verdict; its counts are the
// receiver's own.
namespace {
struct CountingObserver final : LinkObserver<CommandMsg, FeedbackMsg> {
  std::vector<CommandMsg> sent_msgs;
  std::uint64_t received_total = 0, handshakes = 0, accepted = 0, refused = 0;
  void sent(const CommandMsg& m, std::int64_t send_ns) override {
    EXPECT_EQ(m.header.send_time_ns, send_ns);
    sent_msgs.push_back(m);
  }
  void received(DecodeStatus s, const FeedbackMsg* msg, std::int64_t, std::size_t bytes, bool handshake) override {
    ++received_total;
    EXPECT_GT(bytes, 0u);
    if (handshake) {
      ++handshakes;
      EXPECT_EQ(msg, nullptr);
    } else if (s == DecodeStatus::kOk) {
      ++accepted;
      EXPECT_NE(msg, nullptr);
    } else {
      ++refused;
      EXPECT_EQ(msg, nullptr);
    }
  }
};
}  // namespace

TEST(Link, AnObserverSeesEverySealedMessageAndEveryDatagramWithItsVerdict) {
  Authenticator auth(test_key());
  MemoryPipe pipe;
  LocalLink local(auth, 1, ChannelModel(parse_channel_spec("constant:delay=0.01")), pipe.a(), false);
  RemoteLink remote(auth, 2, ChannelModel(parse_channel_spec("constant:delay=0.01")), pipe.b(), true);
  CountingObserver seen;
  local.observe(&seen);
  for (std::int64_t t = 0; t <= 500 * kNsPerMs; t += kNsPerMs) {
    CommandMsg c;
    c.gamma_l_rad = ns_to_s(t);
    local.send(c, t);
    local.service(t);
    remote.service(t);
    if (remote.receiver().has_message() && t % (10 * kNsPerMs) == 0) remote.send(FeedbackMsg{}, t);
    if (t == 300 * kNsPerMs) {
      const std::uint8_t junk[40] = {};
      pipe.b().send(junk);  // a datagram the local refuses
    }
  }
  ASSERT_FALSE(seen.sent_msgs.empty());
  EXPECT_EQ(seen.sent_msgs.size(), local.sender().last_sequence());
  for (std::size_t i = 0; i < seen.sent_msgs.size(); ++i) EXPECT_EQ(seen.sent_msgs[i].header.sequence, i + 1);
  const auto& rc = local.receiver().counters();
  EXPECT_EQ(seen.received_total, rc.datagrams);
  EXPECT_EQ(seen.accepted, rc.accepted);
  EXPECT_EQ(seen.refused, 1u);
  EXPECT_GE(seen.handshakes, 2u);  // the COOKIE and the WELCOME
  EXPECT_GT(seen.accepted, 0u);
}
