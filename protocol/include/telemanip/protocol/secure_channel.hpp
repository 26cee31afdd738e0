#pragma once
// The session state of one link end: when to send a HELLO, what to accept, which keys open a
// data datagram. Pure logic on an injected clock (now_ns) - no socket, no thread.
//
// Initiator (local station): sends a HELLO while it holds no session, when the responder asks
// with an authentic RETRY (at once, at most one per retry_interval_ns), or when nothing
// authentic has come for rekey_after_silence_ns; a HELLO unanswered for hello_retry_ns is sent
// again (the previous one stays answerable). An
// authentic WELCOME that answers one of its two newest HELLOs makes the new session live at
// once; the ephemeral secrets are wiped.
// Responder (remote station): an authentic HELLO newer than every HELLO accepted before
// (its timestamp) is answered with a WELCOME, within a rate; its session is PENDING - the
// live session, if any, stays live and keeps sending - until a data datagram opens under the
// pending keys, which confirms it. A replayed HELLO therefore costs one MAC check and changes
// nothing. An unauthenticated message leaves no state. Holding no live session, it answers data
// it cannot open with a RETRY (within a rate), so a restarted responder is re-keyed within
// about one round trip.
// With an insecure Authenticator the channel is inert: no handshake, nothing sealed.
#include <array>
#include <cstdint>
#include <span>

#include "telemanip/common/json_writer.hpp"
#include "telemanip/protocol/handshake.hpp"
#include "telemanip/protocol/session_cipher.hpp"

namespace telemanip::protocol {

struct HandshakeConfig {
  std::int64_t hello_retry_ns = 1'500'000'000;  // initiator: resend an unanswered HELLO after
  std::int64_t rekey_after_silence_ns =
      3'000'000'000;  // initiator: handshake again after this long without anything authentic
  std::int64_t hello_interval_ns = 100'000'000;  // responder: sustained HELLO rate 1 per this ...
  int hello_burst = 4;                           // ... with bursts of this many
  std::int64_t retry_interval_ns =
      250'000'000;  // responder: at most one RETRY per this; initiator: at most one HELLO per this in answer to RETRYs
  std::int64_t (*wall_clock_ns)() = nullptr;                    // HELLO timestamps; nullptr = CLOCK_REALTIME
  void (*random_bytes)(void* out, std::size_t size) = nullptr;  // nullptr = libsodium randombytes_buf
};

// The handshake retry interval for a link whose round trip is at most round_trip_bound_s:
// a HELLO is resent only after its WELCOME would have been back, plus a margin.
std::int64_t hello_retry_for(double round_trip_bound_s);

struct HandshakeCounters {
  std::uint64_t hellos_sent = 0;
  std::uint64_t hellos_accepted = 0;  // answered with a WELCOME
  std::uint64_t welcomes_accepted = 0;
  std::uint64_t retries_sent = 0;
  std::uint64_t retries_accepted = 0;
  std::uint64_t sessions_confirmed = 0;  // responder: pending sessions made live by data
};

class SecureChannel {
 public:
  enum class Slot : std::uint8_t { kNone, kLive, kPending0, kPending1 };

  SecureChannel(const Authenticator& auth, Role role, HandshakeConfig cfg = {});
  ~SecureChannel();
  SecureChannel(const SecureChannel&) = delete;
  SecureChannel& operator=(const SecureChannel&) = delete;

  bool secure() const { return auth_.secure(); }
  Role role() const { return role_; }
  // The session this side seals with; empty until one is established.
  const SessionCipher& live() const { return live_; }

  // Which held session a data datagram's session id names, and its cipher.
  Slot find(std::uint64_t session_id) const;
  const SessionCipher& cipher(Slot slot) const;
  // A data datagram opened under a pending session: it becomes live, the old one is wiped.
  void confirm(Slot slot);
  // An authentic data datagram from the peer at now_ns (the initiator's silence rule).
  void note_authentic(std::int64_t now_ns) { last_authentic_ns_ = now_ns; }

  // Initiator: the HELLO to send now, or an empty span. Call once per tick.
  std::span<const std::uint8_t> poll(std::int64_t now_ns);
  // A handshake datagram (type 3-5). On kOk, reply is what to send back to its sender
  // (possibly empty); it stays valid until the next call.
  DecodeStatus on_handshake(std::span<const std::uint8_t> d, std::int64_t now_ns, std::span<const std::uint8_t>& reply);
  // Responder: a data datagram of session_id could not be attributed; a RETRY to send back
  // to its sender, or an empty span.
  std::span<const std::uint8_t> on_unknown_session(std::uint64_t session_id, std::int64_t now_ns);

  const HandshakeCounters& counters() const { return counters_; }

 private:
  struct Outstanding {  // one HELLO the initiator sent and may get a WELCOME for
    bool valid = false;
    SecretKey secret{};
    HelloBytes hello{};
    Hash hash{};
    void wipe();
  };

  DecodeStatus on_hello(std::span<const std::uint8_t> d, std::int64_t now_ns, std::span<const std::uint8_t>& reply);
  DecodeStatus on_welcome(std::span<const std::uint8_t> d, std::int64_t now_ns);
  DecodeStatus on_retry(std::span<const std::uint8_t> d);
  bool hello_rate_allows(std::int64_t now_ns);
  void random(std::span<std::uint8_t> out) const;
  std::int64_t wall_clock_ns() const;

  const Authenticator& auth_;
  Role role_;
  HandshakeConfig cfg_;
  SessionCipher live_;
  std::array<SessionCipher, 2> pending_{};  // responder: the two newest answered HELLOs
  std::size_t pending_next_ = 0;
  HandshakeCounters counters_;
  // Initiator.
  std::array<Outstanding, 2> outstanding_{};  // [0] newest
  bool have_sent_hello_ = false;
  std::int64_t last_hello_ns_ = 0;
  std::int64_t last_hello_timestamp_ns_ = 0;
  std::int64_t last_authentic_ns_ = 0;
  bool retry_requested_ = false;
  // Responder.
  std::int64_t newest_hello_timestamp_ns_ = INT64_MIN;
  std::int64_t hello_tat_ns_ = INT64_MIN;  // GCRA theoretical arrival time of the rate limit
  bool have_sent_retry_ = false;
  std::int64_t last_retry_ns_ = 0;
  // Scratch for replies.
  WelcomeBytes welcome_{};
  RetryBytes retry_{};
};

// The counters and mode for the summaries ("handshake" block).
JsonObject handshake_json(const SecureChannel& channel);

// Runs one handshake between two channels directly (no transport, no delay) and confirms it
// on the responder, as if it had happened before now_ns: the virtual-time runner starts keyed.
void establish_in_process(SecureChannel& initiator, SecureChannel& responder, std::int64_t now_ns);

}  // namespace telemanip::protocol
