// What wire v5 added to the handshake, on an injected clock: cookies (a recorded HELLO costs
// no X25519 after a restart, whatever its timestamp), budgets per source address (a stranger
// cannot spend the initiator's RETRY or HELLO budget), identities (a handshake cannot be
// spliced between two station pairs that share a key), and sessions that end: re-keyed after
// a time or a number of datagrams with nothing lost, wiped after their lifetime or, at the
// responder, after a silence.
#include <gtest/gtest.h>

#include <deque>
#include <vector>

#include "keyed_pair.hpp"
#include "telemanip/common/clock.hpp"
#include "telemanip/common/config_error.hpp"
#include "telemanip/protocol/cookie_jar.hpp"
#include "telemanip/protocol/link.hpp"
#include "telemanip/protocol/memory_transport.hpp"
#include "telemanip/protocol/message_receiver.hpp"
#include "telemanip/protocol/message_sender.hpp"

using namespace telemanip;
using namespace telemanip::protocol;
using telemanip::protocol::testing::address_for_test;
using telemanip::protocol::testing::Bytes;
using telemanip::protocol::testing::copy_bytes;
using telemanip::protocol::testing::key_of;
using telemanip::protocol::testing::kMs;
using telemanip::protocol::testing::kS;
using telemanip::protocol::testing::sealed_command;

namespace {
const PeerAddress kLocal = address_for_test(1);
const PeerAddress kStranger = address_for_test(66);

// The initiator's HELLO(s) until a WELCOME, all from `from`; every HELLO sent is appended to
// sent_hellos. Returns the final status at the responder.
DecodeStatus handshake(SecureChannel& initiator, SecureChannel& responder, std::int64_t now_ns, const PeerAddress& from,
                       std::vector<Bytes>* sent_hellos = nullptr) {
  std::span<const std::uint8_t> reply, none;
  DecodeStatus s = DecodeStatus::kOk;
  for (int round = 0; round < 2; ++round) {
    const Bytes hello = copy_bytes(initiator.poll(now_ns));
    if (hello.empty()) {
      ADD_FAILURE() << "no HELLO due at " << now_ns << " ns";
      return DecodeStatus::kCount;
    }
    if (sent_hellos) sent_hellos->push_back(hello);
    s = responder.on_handshake(hello, from, now_ns, reply);
    if (s != DecodeStatus::kOk && s != DecodeStatus::kCookieRequired) return s;
    EXPECT_EQ(initiator.on_handshake(copy_bytes(reply), from, now_ns, none), DecodeStatus::kOk);
    if (s == DecodeStatus::kOk) return s;
  }
  return s;
}

HandshakeConfig named(std::string_view own, std::string_view peer = {}) {
  HandshakeConfig c;
  c.own_identity = identity_from_name(own, "test");
  if (!peer.empty()) c.peer_identity = identity_from_name(peer, "test");
  return c;
}
}  // namespace

TEST(Cookies, TheFirstHelloIsAnsweredWithACookieAndNoX25519) {
  Authenticator auth(key_of(1));
  SecureChannel initiator(auth, Role::kInitiator), responder(auth, Role::kResponder);
  const Bytes hello = copy_bytes(initiator.poll(0));
  std::span<const std::uint8_t> reply;
  ASSERT_EQ(responder.on_handshake(hello, kLocal, 0, reply), DecodeStatus::kCookieRequired);
  EXPECT_EQ(reply.size(), kCookieMessageSize);
  EXPECT_LT(reply.size(), hello.size());  // no amplification
  EXPECT_EQ(responder.counters().hellos_accepted, 0u);
  std::span<const std::uint8_t> none;
  ASSERT_EQ(initiator.on_handshake(copy_bytes(reply), kLocal, 0, none), DecodeStatus::kOk);
  const Bytes cookie_reply = copy_bytes(reply);
  const Bytes second = copy_bytes(initiator.poll(0));  // at once
  ASSERT_EQ(second.size(), kHelloSize);
  // The COOKIE answered the first HELLO, once: replayed, it answers nothing outstanding.
  EXPECT_EQ(initiator.on_handshake(cookie_reply, kLocal, 0, none), DecodeStatus::kHandshakeReplay);
  ASSERT_EQ(responder.on_handshake(second, kLocal, 0, reply), DecodeStatus::kOk);
  EXPECT_EQ(responder.counters().hellos_accepted, 1u);
}

TEST(Cookies, RecordedHellosCostNoX25519AfterARestartWhateverTheirTimestamp) {
  Authenticator auth(key_of(1));
  std::vector<Bytes> recorded;
  {
    SecureChannel responder(auth, Role::kResponder);
    for (int run = 0; run < 30; ++run) {  // 30 earlier runs of the local station, each keyed
      SecureChannel initiator(auth, Role::kInitiator);
      ASSERT_EQ(handshake(initiator, responder, run * kS, kLocal, &recorded), DecodeStatus::kOk);
    }
  }
  ASSERT_EQ(recorded.size(), 60u);  // each: one without a cookie, one with
  SecureChannel restarted(auth, Role::kResponder);
  int cookie_replies = 0;
  for (std::size_t i = 0; i < recorded.size(); ++i) {  // in ascending timestamp order, from the same address
    std::span<const std::uint8_t> reply;
    const DecodeStatus s =
        restarted.on_handshake(recorded[i], kLocal, 100 * kS + static_cast<std::int64_t>(i) * kS, reply);
    EXPECT_TRUE(s == DecodeStatus::kCookieRequired) << i << " " << to_string(s);
    cookie_replies += !reply.empty();
  }
  EXPECT_EQ(restarted.counters().hellos_accepted, 0u);
  EXPECT_EQ(cookie_replies, 60);
  // The real local station still gets in at once.
  SecureChannel local(auth, Role::kInitiator);
  EXPECT_EQ(handshake(local, restarted, 200 * kS, kLocal), DecodeStatus::kOk);
  EXPECT_EQ(restarted.counters().hellos_accepted, 1u);
}

TEST(Cookies, ACookieIsBoundToTheAddressItWasGivenTo) {
  Authenticator auth(key_of(1));
  SecureChannel initiator(auth, Role::kInitiator), responder(auth, Role::kResponder);
  std::span<const std::uint8_t> reply, none;
  ASSERT_EQ(responder.on_handshake(copy_bytes(initiator.poll(0)), kLocal, 0, reply), DecodeStatus::kCookieRequired);
  ASSERT_EQ(initiator.on_handshake(copy_bytes(reply), kLocal, 0, none), DecodeStatus::kOk);
  const Bytes with_cookie = copy_bytes(initiator.poll(0));
  EXPECT_EQ(responder.on_handshake(with_cookie, kStranger, 0, reply), DecodeStatus::kCookieRequired);
  EXPECT_EQ(responder.counters().hellos_accepted, 0u);
}

TEST(Cookies, ACookieOutlivesOneRotationButNotTwo) {
  CookieJar jar(nullptr, 10 * kS);
  const Cookie c = jar.cookie_for(kLocal, 0);
  EXPECT_TRUE(jar.valid(c, kLocal, 9 * kS));
  EXPECT_TRUE(jar.valid(c, kLocal, 15 * kS));  // the previous secret
  EXPECT_FALSE(jar.valid(c, kLocal, 25 * kS));
  EXPECT_FALSE(jar.valid(c, kStranger, 1 * kS));
}

TEST(SourceBudgets, AStrangerCannotSpendTheInitiatorsRetry) {
  Authenticator auth(key_of(1));
  SecureChannel initiator(auth, Role::kInitiator), old_responder(auth, Role::kResponder);
  ASSERT_EQ(handshake(initiator, old_responder, 0, kLocal), DecodeStatus::kOk);
  SecureChannel restarted(auth, Role::kResponder);
  // A stranger sends command-shaped frames of unknown sessions every millisecond.
  int to_stranger = 0;
  for (std::int64_t t = 0; t < 1000 * kMs; t += kMs) {
    to_stranger += !restarted.on_unknown_session(0x1234, kStranger, t).empty();
    if (t == 600 * kMs) {  // the real initiator's first command after the restart, mid-flood
      const Bytes retry = copy_bytes(restarted.on_unknown_session(initiator.live().id(), kLocal, t));
      ASSERT_EQ(retry.size(), kRetrySize) << "the stranger spent the initiator's RETRY";
      std::span<const std::uint8_t> none;
      ASSERT_EQ(initiator.on_handshake(retry, kLocal, t, none), DecodeStatus::kOk);
      // The RETRY's cookie makes it one round trip: HELLO, WELCOME.
      EXPECT_EQ(handshake(initiator, restarted, t, kLocal), DecodeStatus::kOk);
      EXPECT_EQ(restarted.counters().cookies_sent, 0u);
      EXPECT_EQ(restarted.counters().hellos_accepted, 1u);
    }
  }
  EXPECT_EQ(to_stranger, 4);  // its own interval: 0, 250, 500 and 750 ms
}

TEST(SourceBudgets, AFullTableGivesAReplacedAddressAFreshBudget) {
  SourceBudgetConfig cfg;
  cfg.hello_burst = 1;
  cfg.hello_interval_ns = 1 * kS;
  SourceBudgets budgets(cfg);
  ASSERT_TRUE(budgets.allow_hello(kLocal, 0));
  EXPECT_FALSE(budgets.allow_hello(kLocal, 1));
  for (std::uint8_t i = 0; i < SourceBudgets::kEntries; ++i)
    EXPECT_TRUE(budgets.allow_hello(address_for_test(static_cast<std::uint8_t>(100 + i)), 2 + i));
  EXPECT_TRUE(budgets.allow_hello(kLocal, 100));  // evicted: back with a full budget, never less
}

TEST(Identities, AHandshakeSplicedBetweenTwoPairsThatShareAKeyIsRefused) {
  Authenticator auth(key_of(1));  // both pairs hold this one key
  HandshakeConfig remote_a = named("remote-a"), remote_b = named("remote-b");
  remote_a.accepted.add(identity_from_name("local-a", "test"), "test");
  remote_b.accepted.add(identity_from_name("local-b", "test"), "test");
  SecureChannel local_a(auth, Role::kInitiator, named("local-a", "remote-a"));
  SecureChannel ra(auth, Role::kResponder, remote_a), rb(auth, Role::kResponder, remote_b);
  std::span<const std::uint8_t> reply;
  // local A's HELLO (answered by its own remote with a cookie first) delivered to remote B.
  const Bytes hello = copy_bytes(local_a.poll(0));
  EXPECT_EQ(rb.on_handshake(hello, kLocal, 0, reply), DecodeStatus::kWrongIdentity);
  EXPECT_TRUE(reply.empty());
  EXPECT_EQ(handshake(local_a, ra, 2 * kS, kLocal), DecodeStatus::kOk);  // its HELLO resent
  // A local B that names remote A is not one remote A accepts.
  SecureChannel local_b(auth, Role::kInitiator, named("local-b", "remote-a"));
  EXPECT_EQ(ra.on_handshake(copy_bytes(local_b.poll(0)), kStranger, 0, reply), DecodeStatus::kWrongIdentity);
  EXPECT_EQ(rb.counters().cookies_sent + rb.counters().hellos_accepted, 0u);
}

TEST(Identities, TheKeysDependOnTheIdentities) {
  // Two initiators with one ephemeral secret, one transcript, other identities: other keys.
  Authenticator auth(key_of(1));
  const SecretKey ei{1, 2, 3}, er{4, 5, 6};
  Hello h;
  h.ephemeral = public_key_of(ei);
  const HelloBytes hello = build_hello(auth, h);
  const WelcomeBytes welcome = build_welcome(auth, Welcome{{}, public_key_of(er), hash_of(hello), 0});
  SessionKeys a, b;
  ASSERT_TRUE(derive_session_keys(auth, ei, public_key_of(er), hello, welcome, identity_from_name("a", "t"),
                                  identity_from_name("r", "t"), a));
  ASSERT_TRUE(derive_session_keys(auth, ei, public_key_of(er), hello, welcome, identity_from_name("b", "t"),
                                  identity_from_name("r", "t"), b));
  EXPECT_NE(a.initiator_to_responder, b.initiator_to_responder);
  EXPECT_NE(a.id, b.id);
}

TEST(Identities, BadNamesStopTheProgram) {
  EXPECT_THROW(identity_from_name("", "--identity"), ConfigError);
  EXPECT_THROW(identity_from_name("has space", "--identity"), ConfigError);
  EXPECT_THROW(identity_from_name(std::string(33, 'a'), "--identity"), ConfigError);
  EXPECT_EQ(identity_name(identity_from_name(std::string(32, 'a'), "--identity")), std::string(32, 'a'));
}

namespace {
// Both stations' links over an in-memory pipe with a constant delay each way, stepped at 1 kHz:
// a command and a feedback every tick, as the programs send them.
struct LinkedPair {
  explicit LinkedPair(HandshakeConfig cfg, double delay_s = 0.05)
      : auth(key_of(3)),
        local(auth, 1, ChannelModel(parse_channel_spec("constant:delay=" + std::to_string(delay_s))), pipe.a(), false,
              kDefaultShimCapacity, cfg),
        remote(auth, 2, ChannelModel(parse_channel_spec("constant:delay=" + std::to_string(delay_s))), pipe.b(), true,
               kDefaultShimCapacity, cfg) {
    local.receiver().set_delay_bound(0.65);
    remote.receiver().set_delay_bound(0.65);
  }
  void step(std::int64_t t) {
    local.service(t);
    CommandMsg c;
    c.gamma_l_rad = static_cast<double>(t) * 1e-9;
    if (!local.channel().live().empty()) ++commands_sealed;
    local.send(c, t);
    remote.service(t);
    if (remote.receiver().take_fresh()) {
      ++commands_taken;
      if (remote.receiver().newest().gamma_l_rad < last_gamma) ++went_back;
      last_gamma = remote.receiver().newest().gamma_l_rad;
    }
    remote.send(FeedbackMsg{}, t);
  }
  Authenticator auth;
  MemoryPipe pipe;
  LocalLink local;
  RemoteLink remote;
  std::uint64_t commands_sealed = 0, commands_taken = 0, went_back = 0;
  double last_gamma = -1.0;
};
}  // namespace

TEST(Sessions, ReKeyingEverySecondLosesNoCommandAndNoFeedback) {
  HandshakeConfig cfg;
  cfg.rekey_after_ns = 1 * kS;
  cfg.reject_after_ns = 3 * kS / 2;
  cfg.hello_retry_ns = hello_retry_for(0.1);
  LinkedPair p(cfg);
  const std::int64_t end = 20 * kS;
  for (std::int64_t t = 0; t <= end; t += kMs) p.step(t);
  const auto& lc = p.local.channel().counters();
  const auto& rc = p.remote.channel().counters();
  EXPECT_GE(lc.rekeys, 17u);  // every 1 s + the re-key's round trip of 0.1 s
  EXPECT_EQ(lc.rekeys, rc.rekeys);
  EXPECT_EQ(lc.sessions_expired + rc.sessions_expired, 0u);
  // Every command sealed reached the remote's stream but the 50 ms still in flight at the end.
  EXPECT_GE(p.commands_taken + 51, p.commands_sealed);
  EXPECT_EQ(p.went_back, 0u);
  EXPECT_EQ(p.remote.receiver().counters().rejected_total(), 0u);
  EXPECT_EQ(p.local.receiver().counters().rejected_total(), 0u);
  EXPECT_EQ(p.local.receiver().counters().stale + p.remote.receiver().counters().stale, 0u);
  EXPECT_EQ(p.local.counters().no_session + p.remote.counters().no_session > 0, true);  // only before the first
  const std::uint64_t feedback_after_start = p.local.receiver().counters().accepted;
  EXPECT_GE(feedback_after_start + 1000, static_cast<std::uint64_t>(end / kMs));  // the first handshake: 4 x 50 ms
}

TEST(Sessions, ASessionWhoseReKeyGoesUnansweredEndsAtItsLifetime) {
  Authenticator auth(key_of(1));
  HandshakeConfig cfg;
  cfg.rekey_after_ns = 1 * kS;
  cfg.reject_after_ns = 2 * kS;
  SecureChannel initiator(auth, Role::kInitiator, cfg), responder(auth, Role::kResponder, cfg);
  ASSERT_EQ(handshake(initiator, responder, 0, kLocal), DecodeStatus::kOk);
  EXPECT_TRUE(initiator.poll(999 * kMs).empty());
  const Bytes rekey = copy_bytes(initiator.poll(1 * kS));  // due; the responder never hears it
  ASSERT_EQ(rekey.size(), kHelloSize);
  initiator.tick(2 * kS - 1);
  EXPECT_FALSE(initiator.live().empty());
  initiator.tick(2 * kS);
  EXPECT_TRUE(initiator.live().empty());
  EXPECT_EQ(initiator.counters().sessions_expired, 1u);
  MessageSender tx(initiator, 0);
  EXPECT_TRUE(tx.seal(CommandMsg{}, 2 * kS).empty());  // nothing leaves under an ended session
}

TEST(Sessions, ReKeyingAfterANumberOfDatagrams) {
  Authenticator auth(key_of(1));
  HandshakeConfig cfg;
  cfg.rekey_after_messages = 100;
  SecureChannel initiator(auth, Role::kInitiator, cfg), responder(auth, Role::kResponder, cfg);
  ASSERT_EQ(handshake(initiator, responder, 0, kLocal), DecodeStatus::kOk);
  MessageSender tx(initiator, 0);
  for (int i = 0; i < 99; ++i) tx.seal(CommandMsg{}, i);
  EXPECT_TRUE(initiator.poll(100).empty());
  tx.seal(CommandMsg{}, 100);
  EXPECT_EQ(initiator.poll(101).size(), kHelloSize);
}

TEST(Sessions, TheRespondersSilentSessionIsRetiredAndARetryBringsItBack) {
  Authenticator auth(key_of(1));
  HandshakeConfig cfg;
  cfg.retire_after_silence_ns = 1 * kS;
  SecureChannel initiator(auth, Role::kInitiator, cfg), responder(auth, Role::kResponder, cfg);
  ASSERT_EQ(handshake(initiator, responder, 0, kLocal), DecodeStatus::kOk);
  MessageSender tx(initiator, 0);
  MessageReceiver<CommandMsg> rx(responder);
  ASSERT_EQ(rx.on_datagram(sealed_command(tx, 1), 1), DecodeStatus::kOk);
  responder.tick(1 * kS);
  EXPECT_FALSE(responder.live().empty());
  responder.tick(1 * kS + 2);
  EXPECT_TRUE(responder.live().empty());
  EXPECT_EQ(responder.counters().sessions_retired, 1u);
  // Commands injected later under it no longer open; the sender gets a RETRY.
  EXPECT_EQ(rx.on_datagram(sealed_command(tx, 2 * kS), 2 * kS), DecodeStatus::kUnknownSession);
  EXPECT_EQ(responder.on_unknown_session(rx.last_unknown_session(), kLocal, 2 * kS).size(), kRetrySize);
}

TEST(Sessions, AReplacedSessionsLateDatagramIsStaleNotAccepted) {
  Authenticator auth(key_of(1));
  HandshakeConfig cfg;
  cfg.rekey_after_ns = 1 * kS;
  SecureChannel initiator(auth, Role::kInitiator, cfg), responder(auth, Role::kResponder, cfg);
  ASSERT_EQ(handshake(initiator, responder, 0, kLocal), DecodeStatus::kOk);
  MessageSender tx(initiator, 0);
  MessageReceiver<CommandMsg> rx(responder);
  ASSERT_EQ(rx.on_datagram(sealed_command(tx, 1, 0.1), 1), DecodeStatus::kOk);
  const Bytes late_old = sealed_command(tx, 2, 0.2);  // sealed under the old session, delivered late
  ASSERT_EQ(handshake(initiator, responder, 1 * kS, kLocal), DecodeStatus::kOk);
  EXPECT_EQ(initiator.live_continues(), responder.live().id());
  ASSERT_EQ(rx.on_datagram(sealed_command(tx, 1 * kS + 1, 0.3), 1 * kS + 1), DecodeStatus::kOk);
  EXPECT_EQ(responder.counters().rekeys, 1u);
  EXPECT_EQ(rx.on_datagram(late_old, 1 * kS + 2), DecodeStatus::kReplay);
  EXPECT_EQ(rx.counters().stale, 1u);
  EXPECT_DOUBLE_EQ(rx.newest().gamma_l_rad, 0.3);
}
