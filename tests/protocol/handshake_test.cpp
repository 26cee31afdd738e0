// The handshake state machine on an injected clock: establishment (with its cookie round),
// what a replayed, truncated or wrongly keyed handshake message does (nothing but a counted
// rejection), a live session that stays until its successor is confirmed, re-keying after a
// restart of either side. Cookies, per-source budgets, identities and session lifetimes are
// in handshake_v5_test.cpp.
#include <gtest/gtest.h>

#include <vector>

#include "keyed_pair.hpp"
#include "telemanip/protocol/message_receiver.hpp"
#include "telemanip/protocol/message_sender.hpp"

using namespace telemanip::protocol;
using telemanip::protocol::testing::address_for_test;
using telemanip::protocol::testing::Bytes;
using telemanip::protocol::testing::copy_bytes;
using telemanip::protocol::testing::key_of;
using telemanip::protocol::testing::KeyedPair;
using telemanip::protocol::testing::kMs;
using telemanip::protocol::testing::sealed_command;

namespace {

const PeerAddress kFrom = address_for_test(1);

std::int64_t fake_wall_ns = 1'700'000'000'000'000'000;
std::int64_t fake_wall() {
  return fake_wall_ns;
}
HandshakeConfig fake_wall_config() {
  HandshakeConfig c;
  c.wall_clock_ns = &fake_wall;
  return c;
}

// One handshake on the wire between two channels at now_ns, from the initiator's address;
// returns the WELCOME. A responder that has given this initiator no cookie yet answers the
// first HELLO with a COOKIE, and the initiator sends the HELLO again at once with it.
Bytes handshake(SecureChannel& initiator, SecureChannel& responder, std::int64_t now_ns, Bytes* hello_out = nullptr) {
  std::span<const std::uint8_t> reply, none;
  for (int round = 0; round < 2; ++round) {
    const Bytes hello = copy_bytes(initiator.poll(now_ns));
    EXPECT_EQ(hello.size(), kHelloSize);
    const DecodeStatus s = responder.on_handshake(hello, kFrom, now_ns, reply);
    if (s == DecodeStatus::kCookieRequired) {
      EXPECT_EQ(initiator.on_handshake(copy_bytes(reply), kFrom, now_ns, none), DecodeStatus::kOk);
      continue;
    }
    EXPECT_EQ(s, DecodeStatus::kOk);
    const Bytes welcome = copy_bytes(reply);
    EXPECT_EQ(initiator.on_handshake(welcome, kFrom, now_ns, none), DecodeStatus::kOk);
    if (hello_out) *hello_out = hello;
    return welcome;
  }
  ADD_FAILURE() << "no WELCOME after a cookie round";
  return {};
}

}  // namespace

TEST(Handshake, EstablishesOneSessionWithTheSameIdOnBothSides) {
  Authenticator auth(key_of(1));
  SecureChannel initiator(auth, Role::kInitiator), responder(auth, Role::kResponder);
  EXPECT_TRUE(initiator.live().empty());
  handshake(initiator, responder, 0);
  ASSERT_FALSE(initiator.live().empty());
  EXPECT_TRUE(responder.live().empty());  // pending until data opens under it
  EXPECT_NE(responder.find(initiator.live().id()), SecureChannel::Slot::kNone);
  MessageSender tx(initiator, 0);
  MessageReceiver<CommandMsg> rx(responder);
  EXPECT_EQ(rx.on_datagram(sealed_command(tx, 1), 1), DecodeStatus::kOk);
  EXPECT_EQ(responder.live().id(), initiator.live().id());
  EXPECT_EQ(responder.counters().sessions_confirmed, 1u);
  // And the other direction opens too.
  MessageSender back(responder, 0);
  MessageReceiver<FeedbackMsg> lrx(initiator);
  EXPECT_EQ(lrx.on_datagram(copy_bytes(back.seal(FeedbackMsg{}, 2)), 2), DecodeStatus::kOk);
}

TEST(Handshake, ReplayedTruncatedOrWronglyKeyedMessagesAreRejectedAndChangeNothing) {
  Authenticator auth(key_of(1)), wrong(key_of(2));
  SecureChannel initiator(auth, Role::kInitiator), responder(auth, Role::kResponder);
  Bytes hello;
  const Bytes welcome = handshake(initiator, responder, 0, &hello);
  MessageSender tx(initiator, 0);
  MessageReceiver<CommandMsg> rx(responder);
  ASSERT_EQ(rx.on_datagram(sealed_command(tx, 1), 1), DecodeStatus::kOk);
  const std::uint64_t live = responder.live().id();
  std::span<const std::uint8_t> reply;
  EXPECT_EQ(responder.on_handshake(hello, kFrom, 10 * kMs, reply), DecodeStatus::kHandshakeReplay);
  EXPECT_TRUE(reply.empty());
  EXPECT_EQ(responder.on_handshake(std::span(hello).first(50), kFrom, 10 * kMs, reply), DecodeStatus::kTruncated);
  SecureChannel impostor(wrong, Role::kInitiator);
  EXPECT_EQ(responder.on_handshake(copy_bytes(impostor.poll(0)), kFrom, 10 * kMs, reply), DecodeStatus::kBadMac);
  Bytes flipped = hello;
  flipped[60] ^= 1;  // the MAC
  EXPECT_EQ(responder.on_handshake(flipped, kFrom, 10 * kMs, reply), DecodeStatus::kBadMac);
  EXPECT_EQ(initiator.on_handshake(welcome, kFrom, 10 * kMs, reply), DecodeStatus::kHandshakeReplay);
  // A WELCOME to somebody else's HELLO is refused too.
  SecureChannel someone(auth, Role::kInitiator), their_responder(auth, Role::kResponder);
  const Bytes theirs = handshake(someone, their_responder, 0);
  EXPECT_EQ(initiator.on_handshake(theirs, kFrom, 10 * kMs, reply), DecodeStatus::kHandshakeReplay);
  EXPECT_EQ(responder.live().id(), live);
  EXPECT_EQ(responder.counters().hellos_accepted, 1u);
  EXPECT_EQ(rx.on_datagram(sealed_command(tx, 20 * kMs), 20 * kMs), DecodeStatus::kOk);
}

TEST(Handshake, ALowOrderEphemeralKeyIsRefused) {
  Authenticator auth(key_of(1));
  SecureChannel responder(auth, Role::kResponder);
  Hello h;
  h.timestamp_ns = 5;  // ephemeral all zeros: a point of small order, shared secret would be 0
  h.initiator = identity_from_name(kDefaultLocalIdentity, "test");
  h.responder = identity_from_name(kDefaultRemoteIdentity, "test");
  std::span<const std::uint8_t> reply;
  ASSERT_EQ(responder.on_handshake(build_hello(auth, h), kFrom, 0, reply), DecodeStatus::kCookieRequired);
  CookieReply c;
  ASSERT_EQ(parse_cookie(auth, reply, c), DecodeStatus::kOk);
  h.cookie = c.cookie;
  h.timestamp_ns = 6;
  EXPECT_EQ(responder.on_handshake(build_hello(auth, h), kFrom, 0, reply), DecodeStatus::kBadKey);
  EXPECT_TRUE(reply.empty());
}

TEST(Handshake, HellosAreRateLimitedPerSourceAndX25519OverAll) {
  Authenticator auth(key_of(1));
  HandshakeConfig cfg;
  cfg.hello_burst = 4;
  cfg.hello_interval_ns = 100 * kMs;
  cfg.per_source.hello_burst = 4;
  cfg.per_source.hello_interval_ns = 100 * kMs;
  SecureChannel responder(auth, Role::kResponder, cfg);
  // 20 authentic, fresh HELLOs from one address at once: that address's own budget.
  int answered = 0, limited = 0;
  for (int i = 0; i < 20; ++i) {
    SecureChannel initiator(auth, Role::kInitiator);
    std::span<const std::uint8_t> reply;
    const auto s = responder.on_handshake(copy_bytes(initiator.poll(0)), kFrom, 0, reply);
    answered += s == DecodeStatus::kCookieRequired;
    limited += s == DecodeStatus::kRateLimited;
  }
  EXPECT_EQ(answered, 4);
  EXPECT_EQ(limited, 16);
  // Another address is not touched by it, and with its cookie completes its handshake.
  SecureChannel other(auth, Role::kInitiator);
  const PeerAddress elsewhere = address_for_test(2);
  std::span<const std::uint8_t> reply, none;
  ASSERT_EQ(responder.on_handshake(copy_bytes(other.poll(0)), elsewhere, 0, reply), DecodeStatus::kCookieRequired);
  ASSERT_EQ(other.on_handshake(copy_bytes(reply), elsewhere, 0, none), DecodeStatus::kOk);
  EXPECT_EQ(responder.on_handshake(copy_bytes(other.poll(0)), elsewhere, 0, reply), DecodeStatus::kOk);
  EXPECT_EQ(responder.counters().hellos_accepted, 1u);
  // X25519 itself is bounded over all sources: 20 initiators with cookies at once, 3 more.
  int x25519 = 0;
  for (int i = 0; i < 20; ++i) {
    SecureChannel initiator(auth, Role::kInitiator);
    const PeerAddress from = address_for_test(static_cast<std::uint8_t>(10 + i));
    ASSERT_EQ(responder.on_handshake(copy_bytes(initiator.poll(0)), from, 0, reply), DecodeStatus::kCookieRequired);
    ASSERT_EQ(initiator.on_handshake(copy_bytes(reply), from, 0, none), DecodeStatus::kOk);
    x25519 += responder.on_handshake(copy_bytes(initiator.poll(0)), from, 0, reply) == DecodeStatus::kOk;
  }
  EXPECT_EQ(x25519, 3);
}

TEST(Handshake, TheLiveSessionStaysUntilANewOneIsConfirmedByData) {
  Authenticator auth(key_of(1));
  SecureChannel first(auth, Role::kInitiator), responder(auth, Role::kResponder);
  handshake(first, responder, 0);
  MessageSender tx1(first, 0);
  MessageReceiver<CommandMsg> rx(responder);
  ASSERT_EQ(rx.on_datagram(sealed_command(tx1, 1, 0.1), 1), DecodeStatus::kOk);
  const std::uint64_t old_id = responder.live().id();
  // The operator's station restarts and handshakes again.
  SecureChannel second(auth, Role::kInitiator);
  handshake(second, responder, 100 * kMs);
  EXPECT_EQ(responder.live().id(), old_id);  // still live, still sealing feedback under the old keys
  EXPECT_EQ(rx.on_datagram(sealed_command(tx1, 110 * kMs, 0.2), 110 * kMs), DecodeStatus::kOk);
  MessageSender tx2(second, 0);
  EXPECT_EQ(rx.on_datagram(sealed_command(tx2, 120 * kMs, 0.3), 120 * kMs), DecodeStatus::kOk);
  EXPECT_EQ(responder.live().id(), second.live().id());
  EXPECT_EQ(rx.counters().sessions_adopted, 2u);
  // Now the old session's datagrams no longer open: its keys are gone.
  EXPECT_EQ(rx.on_datagram(sealed_command(tx1, 130 * kMs, 0.4), 130 * kMs), DecodeStatus::kUnknownSession);
  EXPECT_DOUBLE_EQ(rx.newest().gamma_l_rad, 0.3);
}

TEST(Handshake, ARestartedResponderAsksForANewHandshakeWithARetry) {
  Authenticator auth(key_of(1));
  HandshakeConfig cfg;
  cfg.hello_retry_ns = 10'000 * kMs;  // a RETRY does not wait for this
  cfg.retry_interval_ns = 250 * kMs;
  SecureChannel initiator(auth, Role::kInitiator, cfg), old_responder(auth, Role::kResponder);
  handshake(initiator, old_responder, 0);
  SecureChannel restarted(auth, Role::kResponder, cfg);  // holds no session
  MessageSender tx(initiator, 0);
  MessageReceiver<CommandMsg> rx(restarted);
  const Bytes cmd = sealed_command(tx, 10 * kMs);
  ASSERT_EQ(rx.on_datagram(cmd, 10 * kMs), DecodeStatus::kUnknownSession);
  const Bytes retry = copy_bytes(restarted.on_unknown_session(rx.last_unknown_session(), kFrom, 10 * kMs));
  ASSERT_EQ(retry.size(), kRetrySize);
  EXPECT_TRUE(restarted.on_unknown_session(rx.last_unknown_session(), kFrom, 11 * kMs).empty());  // rate-limited
  EXPECT_TRUE(initiator.poll(20 * kMs).empty());                                                  // nothing to do yet
  std::span<const std::uint8_t> reply;
  ASSERT_EQ(initiator.on_handshake(retry, kFrom, 20 * kMs, reply), DecodeStatus::kOk);
  EXPECT_TRUE(initiator.poll(249 * kMs).empty());  // at most one RETRY-triggered HELLO per 250 ms
  const std::uint64_t before = initiator.live().id();
  handshake(initiator, restarted, 250 * kMs);
  EXPECT_NE(initiator.live().id(), before);
  EXPECT_EQ(restarted.counters().cookies_sent, 0u);  // the RETRY carried the cookie: one round trip
  EXPECT_EQ(rx.on_datagram(sealed_command(tx, 251 * kMs), 251 * kMs), DecodeStatus::kOk);
  // A RETRY about a session no longer in use is a replay.
  EXPECT_EQ(initiator.on_handshake(retry, kFrom, 260 * kMs, reply), DecodeStatus::kHandshakeReplay);
}

TEST(Handshake, ASilentPeerIsReKeyedAndAnUnansweredHelloResent) {
  Authenticator auth(key_of(1));
  HandshakeConfig cfg = fake_wall_config();
  cfg.hello_retry_ns = 100 * kMs;
  cfg.rekey_after_silence_ns = 300 * kMs;
  SecureChannel initiator(auth, Role::kInitiator, cfg), responder(auth, Role::kResponder, cfg);
  std::span<const std::uint8_t> cookie;
  ASSERT_EQ(responder.on_handshake(copy_bytes(initiator.poll(0)), kFrom, 0, cookie), DecodeStatus::kCookieRequired);
  ASSERT_EQ(initiator.on_handshake(copy_bytes(cookie), kFrom, 0, cookie), DecodeStatus::kOk);
  const Bytes first = copy_bytes(initiator.poll(0));  // at once, with the cookie
  EXPECT_TRUE(initiator.poll(99 * kMs).empty());
  const Bytes second = copy_bytes(initiator.poll(100 * kMs));  // the first went unanswered
  ASSERT_EQ(second.size(), kHelloSize);
  EXPECT_NE(first, second);
  // The WELCOME to the FIRST hello still counts (it may simply have been slow) ...
  std::span<const std::uint8_t> welcome, none;
  ASSERT_EQ(responder.on_handshake(first, kFrom, 150 * kMs, welcome), DecodeStatus::kOk);
  ASSERT_EQ(initiator.on_handshake(copy_bytes(welcome), kFrom, 150 * kMs, none), DecodeStatus::kOk);
  // ... and the wall clock standing still does not make the next HELLO look like a replay.
  EXPECT_TRUE(initiator.poll(400 * kMs).empty());
  const Bytes rekey = copy_bytes(initiator.poll(451 * kMs));  // 300 ms without anything authentic
  ASSERT_EQ(rekey.size(), kHelloSize);
  EXPECT_EQ(responder.on_handshake(rekey, kFrom, 451 * kMs, welcome), DecodeStatus::kOk);
}

TEST(Handshake, InsecureChannelsNeverHandshake) {
  Authenticator none(std::nullopt);
  SecureChannel initiator(none, Role::kInitiator);
  EXPECT_TRUE(initiator.poll(0).empty());
  std::span<const std::uint8_t> reply;
  Authenticator auth(key_of(1));
  SecureChannel keyed(auth, Role::kInitiator);
  EXPECT_EQ(initiator.on_handshake(copy_bytes(keyed.poll(0)), kFrom, 0, reply), DecodeStatus::kBadType);
}
