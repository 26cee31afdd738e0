#pragma once
// The receiving half of a link, without a socket: every datagram goes through frame checks,
// MAC, decode (finite, in range) and the session guard, in that order; each rejection is
// counted by reason and dropped. The newest accepted message is held (sample-and-hold by
// sequence number), which is what gamma(t - T(t)) means for a sampled channel.
#include <array>
#include <cstdint>
#include <span>

#include "telemanip/common/json_writer.hpp"
#include "telemanip/common/latency_histogram.hpp"
#include "telemanip/protocol/authenticator.hpp"
#include "telemanip/protocol/codec.hpp"
#include "telemanip/protocol/session_guard.hpp"

namespace telemanip::protocol {

struct ReceiveCounters {
  std::uint64_t datagrams = 0;  // every datagram seen, valid or not
  std::uint64_t accepted = 0;
  std::uint64_t duplicate = 0;  // same sequence as the newest accepted (part of kReplay)
  std::uint64_t stale = 0;      // older than the newest accepted: reordered or replayed
  std::uint64_t sessions_adopted = 0;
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

template <typename Msg>
class MessageReceiver {
 public:
  MessageReceiver(const Authenticator& auth, std::int64_t adopt_after_silence_ns = 1'000'000'000)
      : auth_(auth), guard_(adopt_after_silence_ns) {}

  DecodeStatus on_datagram(std::span<const std::uint8_t> datagram, std::int64_t now_ns) {
    ++counters_.datagrams;
    DecodeStatus s = check_frame(datagram, message_type<Msg>());
    if (s == DecodeStatus::kOk && !auth_.verify(datagram)) s = DecodeStatus::kBadMac;
    Msg msg;
    if (s == DecodeStatus::kOk) s = decode(datagram, msg);
    if (s == DecodeStatus::kOk) s = apply_guard(msg.header, now_ns);
    if (s != DecodeStatus::kOk) {
      ++counters_.rejected[static_cast<std::size_t>(s)];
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

  bool has_message() const { return has_message_; }
  const Msg& newest() const { return newest_; }
  std::int64_t newest_receive_ns() const { return newest_receive_ns_; }
  // True once after each newly accepted message.
  bool take_fresh() {
    const bool f = fresh_;
    fresh_ = false;
    return f;
  }
  const ReceiveCounters& counters() const { return counters_; }
  std::uint64_t session_id() const { return guard_.session_id(); }
  // Receive time minus the peer's send time: a one-way delay only where both share a clock.
  const LatencyHistogram& one_way_delay() const { return one_way_delay_; }
  // The same at 1 us resolution up to 20 ms (software latency with no shim delay).
  const LatencyHistogram& one_way_delay_fine() const { return one_way_fine_; }

 private:
  DecodeStatus apply_guard(const Header& h, std::int64_t now_ns) {
    const std::uint64_t newest_seq = guard_.newest_sequence();
    switch (guard_.check_and_accept(h, now_ns)) {
      case SessionGuard::Verdict::kAccepted: return DecodeStatus::kOk;
      case SessionGuard::Verdict::kAdoptedNewSession:
        ++counters_.sessions_adopted;
        return DecodeStatus::kOk;
      case SessionGuard::Verdict::kReplay:
        ++(h.sequence == newest_seq ? counters_.duplicate : counters_.stale);
        return DecodeStatus::kReplay;
      case SessionGuard::Verdict::kRetiredSession: return DecodeStatus::kRetiredSession;
      case SessionGuard::Verdict::kStaleSession: return DecodeStatus::kStaleSession;
    }
    return DecodeStatus::kReplay;
  }

  const Authenticator& auth_;
  SessionGuard guard_;
  Msg newest_{};
  std::int64_t newest_receive_ns_ = 0;
  bool has_message_ = false;
  bool fresh_ = false;
  ReceiveCounters counters_;
  LatencyHistogram one_way_delay_{250'000};  // 0.25 ms bins, up to 5 s
  LatencyHistogram one_way_fine_{1'000};     // 1 us bins, up to 20 ms
};

}  // namespace telemanip::protocol
