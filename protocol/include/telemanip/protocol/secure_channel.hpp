#pragma once
// The session state of one link end: when to send a HELLO, what to accept, which keys open a
// data datagram, when a session ends. Pure logic on an injected clock (now_ns) - no socket,
// no thread.
//
// Initiator (local station): sends a HELLO while it holds no session, when the responder asks
// with an authentic RETRY (at once, at most one per retry_interval_ns), when an authentic
// COOKIE answers its newest HELLO (at once, echoing the cookie), when nothing authentic has
// come for rekey_after_silence_ns, and when its live session is rekey_after_ns old or has
// sealed rekey_after_messages datagrams; a HELLO unanswered for hello_retry_ns is sent again
// (the previous one stays answerable). An authentic WELCOME that answers one of its two
// newest HELLOs makes the new session live at once (it seals with it from then on); the
// session it replaces still opens the peer's datagrams for hello_retry_ns, so a re-key loses
// nothing in flight. The ephemeral secrets are wiped.
// Responder (remote station): answers an authentic HELLO addressed to its identity from an
// accepted identity, newer than every HELLO accepted before (its timestamp), within the
// sender's own rate, and carrying a valid cookie for its source address (cookie_jar.hpp),
// with a WELCOME; without the cookie it answers with a COOKIE and does no X25519. The new
// session is PENDING - the live session, if any, stays live and keeps sending - until a data
// datagram opens under the pending keys, which confirms it; a confirmed re-key of its live
// session keeps the old one open for hello_retry_ns. Holding no live session, it answers data
// it cannot open with a RETRY (within the sender's own interval) that carries a cookie, so a
// restarted responder is re-keyed within about one round trip. Unauthenticated messages move
// only the per-source budgets (source_budgets.hpp), which no other source shares.
// Both: a session older than reject_after_ns or past reject_after_messages is wiped; so is a
// responder's session silent for retire_after_silence_ns.
// With an insecure Authenticator the channel is inert: no handshake, nothing sealed.
#include <array>
#include <cstdint>
#include <span>

#include "telemanip/common/json_writer.hpp"
#include "telemanip/protocol/cookie_jar.hpp"
#include "telemanip/protocol/datagram_transport.hpp"
#include "telemanip/protocol/handshake.hpp"
#include "telemanip/protocol/session_cipher.hpp"
#include "telemanip/protocol/source_budgets.hpp"
#include "telemanip/protocol/station_identity.hpp"

namespace telemanip::protocol {

struct HandshakeConfig {
  std::int64_t hello_retry_ns = 1'500'000'000;  // initiator: resend an unanswered HELLO after
  std::int64_t rekey_after_silence_ns =
      3'000'000'000;  // initiator: handshake again after this long without anything authentic
  std::int64_t hello_interval_ns = 100'000'000;  // responder: X25519 for at most 1 HELLO per this ...
  int hello_burst = 4;                           // ... with bursts of this many (over all sources)
  SourceBudgetConfig per_source{};               // responder: each source's own HELLO rate and RETRY interval
  std::int64_t retry_interval_ns = 250'000'000;  // initiator: at most one HELLO per this in answer to RETRYs
  // Session lifetime (WireGuard's REKEY_AFTER_TIME / REJECT_AFTER_TIME and _MESSAGES).
  std::int64_t rekey_after_ns = 120'000'000'000;
  std::int64_t reject_after_ns = 180'000'000'000;
  std::uint64_t rekey_after_messages = 1ULL << 28;
  std::uint64_t reject_after_messages = (1ULL << 28) + (1ULL << 24);
  std::int64_t retire_after_silence_ns = 0;  // responder: wipe a live session silent this long (0 = never)
  std::int64_t cookie_rotation_ns = 120'000'000'000;
  // Identities: the initiator names itself and the responder it means to reach; the responder
  // names itself and the initiators it accepts (empty = only kDefaultLocalIdentity).
  Identity own_identity{};   // zeros = the role's default name
  Identity peer_identity{};  // initiator: the responder's; zeros = kDefaultRemoteIdentity
  AcceptedIdentities accepted{};
  std::int64_t (*wall_clock_ns)() = nullptr;                    // HELLO timestamps; nullptr = CLOCK_REALTIME
  void (*random_bytes)(void* out, std::size_t size) = nullptr;  // nullptr = libsodium randombytes_buf
};

// The handshake retry interval for a link whose round trip is at most round_trip_bound_s:
// a HELLO is resent only after its WELCOME would have been back, plus a margin.
std::int64_t hello_retry_for(double round_trip_bound_s);

struct HandshakeCounters {
  std::uint64_t hellos_sent = 0;
  std::uint64_t hellos_accepted = 0;  // answered with a WELCOME (each one X25519)
  std::uint64_t welcomes_accepted = 0;
  std::uint64_t retries_sent = 0;
  std::uint64_t retries_accepted = 0;
  std::uint64_t cookies_sent = 0;
  std::uint64_t cookies_accepted = 0;
  std::uint64_t sessions_confirmed = 0;  // responder: pending sessions made live by data
  std::uint64_t rekeys = 0;              // live sessions replaced by their successor (same two processes)
  std::uint64_t sessions_expired = 0;    // wiped at reject_after_ns / reject_after_messages
  std::uint64_t sessions_retired = 0;    // responder: wiped after retire_after_silence_ns
};

class SecureChannel {
 public:
  enum class Slot : std::uint8_t { kNone, kLive, kPrevious, kPending0, kPending1 };

  SecureChannel(const Authenticator& auth, Role role, HandshakeConfig cfg = {});
  ~SecureChannel();
  SecureChannel(const SecureChannel&) = delete;
  SecureChannel& operator=(const SecureChannel&) = delete;

  bool secure() const { return auth_.secure(); }
  Role role() const { return role_; }
  // The session this side seals with; empty until one is established.
  const SessionCipher& live() const { return live_; }
  // The session the live one continues (a re-key of the same two processes), or 0.
  std::uint64_t live_continues() const { return live_continues_; }

  // Which held session a data datagram's session id names, and its cipher.
  Slot find(std::uint64_t session_id) const;
  const SessionCipher& cipher(Slot slot) const;
  // A data datagram opened under a pending session at now_ns: it becomes live.
  void confirm(Slot slot, std::int64_t now_ns);
  // An authentic data datagram from the peer at now_ns (the silence rules).
  void note_authentic(std::int64_t now_ns) { last_authentic_ns_ = now_ns; }

  // Once per tick, before anything is received or sent: ends sessions past their lifetime.
  void tick(std::int64_t now_ns);
  // Initiator: the HELLO to send now, or an empty span. Call once per tick.
  std::span<const std::uint8_t> poll(std::int64_t now_ns);
  // A handshake datagram (type 3-6) from `from`. On kOk or kCookieRequired, reply is what to
  // send back to its sender (possibly empty); it stays valid until the next call.
  DecodeStatus on_handshake(std::span<const std::uint8_t> d, const PeerAddress& from, std::int64_t now_ns,
                            std::span<const std::uint8_t>& reply);
  // Responder: a data datagram of session_id from `from` could not be attributed; a RETRY to
  // send back to its sender, or an empty span.
  std::span<const std::uint8_t> on_unknown_session(std::uint64_t session_id, const PeerAddress& from,
                                                   std::int64_t now_ns);

  const HandshakeCounters& counters() const { return counters_; }
  const Identity& own_identity() const { return own_identity_; }

 private:
  struct Outstanding {  // one HELLO the initiator sent and may get a WELCOME for
    bool valid = false;
    SecretKey secret{};
    HelloBytes hello{};
    Hash hash{};
    void wipe();
  };

  DecodeStatus on_hello(std::span<const std::uint8_t> d, const PeerAddress& from, std::int64_t now_ns,
                        std::span<const std::uint8_t>& reply);
  DecodeStatus on_welcome(std::span<const std::uint8_t> d, std::int64_t now_ns);
  DecodeStatus on_retry(std::span<const std::uint8_t> d);
  DecodeStatus on_cookie(std::span<const std::uint8_t> d);
  // The live session steps down to the previous slot (open only) and `next` takes its place.
  void replace_live(SessionCipher& next, std::uint64_t continues, std::int64_t now_ns);
  bool rekey_due(std::int64_t now_ns) const;
  void random(std::span<std::uint8_t> out) const;
  std::int64_t wall_clock_ns() const;

  const Authenticator& auth_;
  Role role_;
  HandshakeConfig cfg_;
  Identity own_identity_{};
  Identity peer_identity_{};  // initiator
  SessionCipher live_;
  std::int64_t live_since_ns_ = 0;
  std::uint64_t live_continues_ = 0;
  SessionCipher previous_;  // the session live before a re-key: opens only, until previous_until_ns_
  std::int64_t previous_until_ns_ = 0;
  std::int64_t last_authentic_ns_ = 0;
  HandshakeCounters counters_;
  // Initiator.
  std::array<Outstanding, 2> outstanding_{};  // [0] newest
  bool have_sent_hello_ = false;
  bool awaiting_answer_ = false;  // a HELLO is out and no WELCOME has answered it yet
  std::int64_t last_hello_ns_ = 0;
  std::int64_t last_hello_timestamp_ns_ = 0;
  bool retry_requested_ = false;
  bool cookie_requested_ = false;
  Cookie cookie_{};  // the responder's newest cookie for this initiator (zeros: none)
  // Responder.
  std::array<SessionCipher, 2> pending_{};  // the two newest answered HELLOs
  std::array<std::uint64_t, 2> pending_continues_{};
  std::size_t pending_next_ = 0;
  std::int64_t newest_hello_timestamp_ns_ = INT64_MIN;
  std::int64_t x25519_tat_ns_ = INT64_MIN;  // GCRA over all sources
  SourceBudgets budgets_;
  CookieJar cookies_;
  // Scratch for replies.
  WelcomeBytes welcome_{};
  RetryBytes retry_{};
  CookieBytes cookie_reply_{};
};

// The counters and mode for the summaries ("handshake" block).
JsonObject handshake_json(const SecureChannel& channel);

// Runs one handshake between two channels directly (no transport, no delay) and confirms it
// on the responder, as if it had happened before now_ns: the virtual-time runner starts keyed.
void establish_in_process(SecureChannel& initiator, SecureChannel& responder, std::int64_t now_ns);

}  // namespace telemanip::protocol
