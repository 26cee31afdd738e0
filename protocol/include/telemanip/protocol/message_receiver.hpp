#pragma once
// The receiving half of a link, without a socket: every data datagram goes through frame
// checks, the session lookup and AEAD open (secure mode), decode (finite, in range) and the
// sequence check, in that order; each rejection is counted by reason and dropped. In secure
// mode a datagram of an earlier session cannot open (other keys): no clock or silence rule is
// needed. In insecure mode the SessionGuard's adoption rule decides instead. The newest accepted message is held
// (sample-and-hold by sequence number), which is what gamma(t - T(t)) means for a sampled channel.
// With a delay bound set, a datagram delayed beyond it (DelayBoundGuard) is refused as
// kTooLate after the sequence check and moves nothing: condition (3) holds only up to the bound.
#include <array>
#include <cstdint>
#include <span>

#include "telemanip/common/json_writer.hpp"
#include "telemanip/common/latency_histogram.hpp"
#include "telemanip/protocol/byte_io.hpp"
#include "telemanip/protocol/codec.hpp"
#include "telemanip/protocol/delay_bound_guard.hpp"
#include "telemanip/protocol/secure_channel.hpp"
#include "telemanip/protocol/session_guard.hpp"

namespace telemanip::protocol {

struct ReceiveCounters {
  std::uint64_t datagrams = 0;  // every datagram seen, valid or not
  std::uint64_t accepted = 0;
  std::uint64_t duplicate = 0;         // same sequence as the newest accepted (part of kReplay)
  std::uint64_t stale = 0;             // older than the newest accepted: reordered or replayed
  std::uint64_t sessions_adopted = 0;  // sessions whose data became the accepted stream
  std::array<std::uint64_t, static_cast<std::size_t>(DecodeStatus::kCount)> rejected{};

  std::uint64_t rejected_total() const {
    std::uint64_t n = 0;
    for (auto v : rejected) n += v;
    return n;
  }
  std::uint64_t rejected_for(DecodeStatus s) const { return rejected[static_cast<std::size_t>(s)]; }
};

// Rejection counts keyed by reason name, for the summaries.
JsonObject rejected_by_reason_json(const ReceiveCounters& c);
// f(reason name, count) for every reason with a non-zero count (the consoles' tables).
template <typename F>
void for_each_rejection(const ReceiveCounters& c, F&& f) {
  for (std::size_t i = 1; i < c.rejected.size(); ++i) {
    if (c.rejected[i]) f(to_string(static_cast<DecodeStatus>(i)), c.rejected[i]);
  }
}

template <typename Msg>
class MessageReceiver {
 public:
  explicit MessageReceiver(SecureChannel& channel, std::int64_t adopt_after_silence_ns = 1'000'000'000)
      : channel_(channel), guard_(adopt_after_silence_ns) {}

  DecodeStatus on_datagram(std::span<const std::uint8_t> datagram, std::int64_t now_ns) {
    ++counters_.datagrams;
    DecodeStatus s = check_frame(datagram, message_type<Msg>());
    Msg msg;
    if (s == DecodeStatus::kOk)
      s = channel_.secure() ? open_secure(datagram, now_ns, msg) : open_insecure(datagram, now_ns, msg);
    if (s != DecodeStatus::kOk) {
      count_rejected(s);
      return s;
    }
    ++counters_.accepted;
    newest_ = msg;
    newest_receive_ns_ = now_ns;
    has_message_ = true;
    fresh_ = true;
    // The peer's send time is authenticated but arbitrary: guard the subtraction.
    std::int64_t one_way_ns = 0;
    if (!__builtin_sub_overflow(now_ns, msg.header.send_time_ns, &one_way_ns)) {
      one_way_delay_.record(one_way_ns);
      one_way_fine_.record(one_way_ns);
    }
    return s;
  }

  // Refuse datagrams delayed more than bound_s beyond the session's smallest delay (0: off).
  void set_delay_bound(double bound_s) { delay_guard_ = DelayBoundGuard(bound_s); }

  // A datagram the link handled elsewhere (a handshake message): counted here so that every
  // datagram and every rejection shows in one place.
  void count_other(DecodeStatus s) {
    ++counters_.datagrams;
    if (s != DecodeStatus::kOk) count_rejected(s);
  }
  // The session id of the last datagram rejected as kUnknownSession.
  std::uint64_t last_unknown_session() const { return last_unknown_session_; }

  bool has_message() const { return has_message_; }
  const Msg& newest() const { return newest_; }
  std::int64_t newest_receive_ns() const { return newest_receive_ns_; }
  // Whether a message was accepted since the last take_fresh().
  bool is_fresh() const { return fresh_; }
  // True once after each newly accepted message.
  bool take_fresh() {
    const bool f = fresh_;
    fresh_ = false;
    return f;
  }
  const ReceiveCounters& counters() const { return counters_; }
  // The session of the accepted stream (0: none yet).
  std::uint64_t session_id() const { return stream_session_; }
  // Receive time minus the peer's send time: a one-way delay only where both share a clock.
  const LatencyHistogram& one_way_delay() const { return one_way_delay_; }
  // The same at 1 us resolution up to 20 ms (software latency with no shim delay).
  const LatencyHistogram& one_way_delay_fine() const { return one_way_fine_; }
  // How often the round trip check raised the delay floor (delay_bound_guard.hpp).
  std::uint64_t delay_floor_rebased() const { return delay_guard_.floor_rebased(); }
  // The scratch buffer the payload is opened into (all zeros between datagrams; for its test).
  const DatagramBuffer& plaintext_scratch() const { return plain_; }

 private:
  void count_rejected(DecodeStatus s) { ++counters_.rejected[static_cast<std::size_t>(s)]; }

  DecodeStatus open_secure(std::span<const std::uint8_t> d, std::int64_t now_ns, Msg& msg) {
    const std::uint64_t id = ByteReader(d, 4).u64();  // the header's session id
    const SecureChannel::Slot slot = channel_.find(id);
    if (slot == SecureChannel::Slot::kNone) {
      last_unknown_session_ = id;
      return DecodeStatus::kUnknownSession;
    }
    if (!channel_.cipher(slot).open(d, plain_)) return DecodeStatus::kBadMac;
    const DecodeStatus decoded = decode(std::span<const std::uint8_t>(plain_.data(), d.size()), msg);
    wipe_bytes(std::span(plain_.data(), d.size()));  // the plaintext lives on only in msg
    if (decoded != DecodeStatus::kOk) return decoded;
    if (slot == SecureChannel::Slot::kPrevious && id != stream_session_) {
      // The session a re-key replaced, after the stream moved on to its successor: older than
      // everything accepted since (sample and hold), like any reordered datagram.
      ++counters_.stale;
      return DecodeStatus::kReplay;
    }
    if (slot == SecureChannel::Slot::kPending0 || slot == SecureChannel::Slot::kPending1)
      channel_.confirm(slot, now_ns);
    if (id != stream_session_) {  // the first datagram of a newly live session
      // A re-key continues the same two processes' stream: the sequence goes on (one counter
      // per sender) and so do the clocks, so the delay floor is kept; any other new session
      // (a restarted peer) starts both again.
      if (channel_.live_continues() == 0 || channel_.live_continues() != stream_session_) {
        newest_sequence_ = 0;
        delay_guard_.restart();
      }
      stream_session_ = id;
      ++counters_.sessions_adopted;
    }
    if (msg.header.sequence <= newest_sequence_) {
      ++(msg.header.sequence == newest_sequence_ ? counters_.duplicate : counters_.stale);
      return DecodeStatus::kReplay;
    }
    if (!delay_guard_.accept(msg.header.send_time_ns, now_ns, round_trip_of(msg, now_ns)))
      return DecodeStatus::kTooLate;
    newest_sequence_ = msg.header.sequence;
    channel_.note_authentic(now_ns);
    return DecodeStatus::kOk;
  }

  DecodeStatus open_insecure(std::span<const std::uint8_t> d, std::int64_t now_ns, Msg& msg) {
    if (auto s = decode(d, msg); s != DecodeStatus::kOk) return s;
    // In clear the send time is only the sender's word, but the bound still drops a late burst
    // of the stream's own session; a newly adopted session starts its floor.
    const bool same_session = msg.header.session_id == guard_.session_id();
    if (same_session && msg.header.sequence > guard_.newest_sequence() &&
        !delay_guard_.accept(msg.header.send_time_ns, now_ns))
      return DecodeStatus::kTooLate;
    const std::uint64_t newest_seq = guard_.newest_sequence();
    switch (guard_.check_and_accept(msg.header, now_ns)) {
      case SessionGuard::Verdict::kAccepted:
        break;
      case SessionGuard::Verdict::kAdoptedNewSession:
        ++counters_.sessions_adopted;
        break;
      case SessionGuard::Verdict::kReplay:
        ++(msg.header.sequence == newest_seq ? counters_.duplicate : counters_.stale);
        return DecodeStatus::kReplay;
      case SessionGuard::Verdict::kRetiredSession:
        return DecodeStatus::kRetiredSession;
      case SessionGuard::Verdict::kStaleSession:
        return DecodeStatus::kStaleSession;
    }
    if (!same_session) {  // the first session, or one just adopted: its first datagram starts the floor
      delay_guard_.restart();
      delay_guard_.accept(msg.header.send_time_ns, now_ns);
    }
    stream_session_ = msg.header.session_id;
    return DecodeStatus::kOk;
  }

  // A feedback's round trip [ns] from its echo (round_trip_ns), or -1 where it carries none.
  static std::int64_t round_trip_of(const Msg& msg, std::int64_t now_ns) {
    if constexpr (requires { msg.echo_hold_ns; }) {
      if (msg.echo_sequence == 0) return -1;
      return round_trip_ns(now_ns, msg.echo_send_time_ns, msg.echo_hold_ns).value_or(-1);
    } else {
      return -1;
    }
  }

  SecureChannel& channel_;
  SessionGuard guard_;           // insecure mode only
  DelayBoundGuard delay_guard_;  // off until set_delay_bound()
  std::uint64_t stream_session_ = 0;
  std::uint64_t newest_sequence_ = 0;  // secure mode, of stream_session_
  std::uint64_t last_unknown_session_ = 0;
  DatagramBuffer plain_{};
  Msg newest_{};
  std::int64_t newest_receive_ns_ = 0;
  bool has_message_ = false;
  bool fresh_ = false;
  ReceiveCounters counters_;
  LatencyHistogram one_way_delay_{250'000};  // 0.25 ms bins, up to 5 s
  LatencyHistogram one_way_fine_{1'000};     // 1 us bins, up to 20 ms
};

}  // namespace telemanip::protocol
