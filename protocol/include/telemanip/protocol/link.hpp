#pragma once
// One station's end of the channel: outgoing messages are stamped, sealed, delayed by this
// station's shim (each station delays its own outgoing direction) and handed to the
// transport; incoming datagrams are drained from the transport and checked by the receiver,
// which holds the newest valid one; handshake messages go to the SecureChannel, whose answers
// take the same shim back to their sender. service() is called once per loop tick. The local
// station's link is the handshake's initiator, the remote's its responder.
#include <cstdint>
#include <optional>
#include <string>
#include <type_traits>

#include "telemanip/common/clock.hpp"
#include "telemanip/protocol/datagram_transport.hpp"
#include "telemanip/protocol/delay_shim.hpp"
#include "telemanip/protocol/message_receiver.hpp"
#include "telemanip/protocol/message_sender.hpp"

namespace telemanip::protocol {

struct LinkCounters {
  std::uint64_t sent = 0;            // datagrams handed to the transport
  std::uint64_t send_failed = 0;     // transport refused (no peer yet, socket error)
  std::uint64_t receive_capped = 0;  // service() calls that stopped at the per-tick budget
  std::uint64_t no_session = 0;      // messages not sent: secure and no session established yet
  std::uint64_t handshake_sent = 0;  // HELLO, WELCOME and RETRY messages handed to the shim or transport
};

// Most datagrams one service() call takes from the transport. A flood of well-formed datagrams
// with a wrong MAC costs ~1.2 us each to reject, so this bounds the receive path to ~80 us of a
// 1 ms tick, however fast they come; what is left waits in the socket for the next tick (the
// kernel drops what its buffer cannot hold). Legitimate traffic is at most 20 datagrams per ms.
inline constexpr std::size_t kMaxDatagramsPerService = 64;

// Sees every data message a link sends and every datagram it receives (data, and handshake
// messages with the handshake's verdict), on the loop's thread, as it happens (--record): an
// observer copies what it needs into a queue and returns. Handshake messages sent are not shown.
template <typename TxMsg, typename RxMsg>
class LinkObserver {
 public:
  virtual ~LinkObserver() = default;
  // msg as sealed (its header filled in), handed to the shim or the transport at send_ns.
  virtual void sent(const TxMsg& msg, std::int64_t send_ns) = 0;
  // A datagram checked at receive_ns: accepted is the data message when status is kOk, else
  // null (and always null for a handshake message).
  virtual void received(DecodeStatus status, const RxMsg* accepted, std::int64_t receive_ns, std::size_t bytes,
                        bool handshake) = 0;
};

template <typename TxMsg, typename RxMsg>
class Link {
 public:
  static constexpr Role kRole = std::is_same_v<TxMsg, CommandMsg> ? Role::kInitiator : Role::kResponder;

  // insecure_session_id: this process's session id in --insecure mode (see MessageSender).
  Link(const Authenticator& auth, std::uint64_t insecure_session_id, ChannelModel outgoing,
       DatagramTransport& transport, bool reply_to_sender, std::size_t shim_capacity = kDefaultShimCapacity,
       HandshakeConfig handshake = {})
      : channel_(auth, kRole, handshake),
        sender_(channel_, insecure_session_id),
        receiver_(channel_),
        shim_(std::move(outgoing), shim_capacity),
        transport_(transport),
        reply_to_sender_(reply_to_sender) {}

  // now_ns: the caller's tick; with a send clock (stamp_with) the datagram is stamped, and
  // its shim delay counted, from that clock's now instead (and a feedback's hold extended to it).
  void send(TxMsg msg, std::int64_t now_ns) {
    const std::int64_t send_ns = send_clock_ != nullptr ? send_clock_->now_ns() : now_ns;
    if constexpr (requires { msg.echo_hold_ns; }) {
      // The remote's hold of the echoed command lasts until its answer leaves (the field's
      // definition): the caller measured it to now_ns, the seal is send_ns.
      if (msg.echo_sequence != 0) msg.echo_hold_ns += send_ns - now_ns;
    }
    const auto bytes = sender_.seal(msg, send_ns);
    if (bytes.empty()) {
      ++counters_.no_session;
      return;
    }
    emit(bytes, send_ns, nullptr);
    if (observer_ != nullptr) {
      msg.header = {sender_.session_id(), sender_.last_sequence(), send_ns};
      observer_->sent(msg, send_ns);
    }
  }

  // Set before the first service(); the observer must outlive the link's use.
  void observe(LinkObserver<TxMsg, RxMsg>* observer) { observer_ = observer; }

  // The real-time programs stamp each message when it is sealed: its send time is then when
  // it left, not the start of the tick that built it, and a one-way delay measures the channel
  // alone, not also the sender's control step before the send. The virtual-time runner sets
  // none: its stations' clock stands still within a tick.
  void stamp_with(const Clock& clock) { send_clock_ = &clock; }

  // One loop tick: releases due datagrams, checks what is left to receive within this tick's
  // budget, sends a HELLO when the initiator needs one, and opens the budget of the next tick.
  void service(std::int64_t now_ns) {
    channel_.tick(now_ns);
    shim_.release_due(now_ns, [this](std::span<const std::uint8_t> b, std::int64_t, std::int64_t,
                                     const PeerAddress* to) { transmit(b, to); });
    receive_pending(now_ns);
    if (const auto hello = channel_.poll(now_ns); !hello.empty()) emit_handshake(hello, now_ns, nullptr);
    budget_left_ = kMaxDatagramsPerService;
  }

  // Checks the datagrams waiting in the transport, stamped now_ns (their arrival when called
  // on a wake-up), at most what is left of this tick's kMaxDatagramsPerService. Returns false
  // when the budget is spent (what is left waits for the next tick).
  bool receive_pending(std::int64_t now_ns) { return receive_up_to(kMaxDatagramsPerService, now_ns); }

  // The same for a loop woken by its socket: one datagram, as the wait returns again at once
  // while more are waiting. That saves the empty read that ends a drain: one syscall per
  // wake-up, the common case being one datagram per wake-up.
  bool receive_on_wakeup(std::int64_t now_ns) { return receive_up_to(1, now_ns); }

  MessageReceiver<RxMsg>& receiver() { return receiver_; }
  const MessageReceiver<RxMsg>& receiver() const { return receiver_; }
  const MessageSender& sender() const { return sender_; }
  SecureChannel& channel() { return channel_; }
  const SecureChannel& channel() const { return channel_; }
  DelayShim& shim() { return shim_; }
  const DelayShim& shim() const { return shim_; }
  const LinkCounters& counters() const { return counters_; }
  DatagramTransport& transport() { return transport_; }

 private:
  static bool is_handshake(std::span<const std::uint8_t> d) {
    return d.size() >= 4 && d.size() <= kMaxDatagramSize && d[0] == kMagic0 && d[1] == kMagic1 &&
           (d[3] == kTypeHello || d[3] == kTypeWelcome || d[3] == kTypeRetry || d[3] == kTypeCookie);
  }

  // At most `at_most` datagrams (and what is left of the tick's budget); false once the
  // budget is spent.
  bool receive_up_to(std::size_t at_most, std::int64_t now_ns) {
    std::size_t taken = 0;
    while (budget_left_ > 0) {
      if (taken == at_most) return true;
      const std::size_t n = transport_.receive(rx_buffer_);
      if (n == 0) return true;
      --budget_left_;
      ++taken;
      const std::span<const std::uint8_t> d(rx_buffer_.data(), n);
      if (channel_.secure() && is_handshake(d)) {
        std::span<const std::uint8_t> reply;
        const auto status = channel_.on_handshake(d, transport_.last_sender(), now_ns, reply);
        // A HELLO answered with a COOKIE is the handshake's first round, not a rejection: it is
        // counted in the handshake's cookies_sent.
        receiver_.count_other(status == DecodeStatus::kCookieRequired ? DecodeStatus::kOk : status);
        if (observer_ != nullptr) observer_->received(status, nullptr, now_ns, n, true);
        if (!reply.empty()) reply_to_sender_of_last(reply, now_ns);
        continue;
      }
      const auto status = receiver_.on_datagram(d, now_ns);
      if (observer_ != nullptr)
        observer_->received(status, status == DecodeStatus::kOk ? &receiver_.newest() : nullptr, now_ns, n, false);
      if (status == DecodeStatus::kOk && reply_to_sender_) transport_.reply_to_last_sender();
      if (status == DecodeStatus::kUnknownSession) {
        const auto retry =
            channel_.on_unknown_session(receiver_.last_unknown_session(), transport_.last_sender(), now_ns);
        if (!retry.empty()) reply_to_sender_of_last(retry, now_ns);
      }
    }
    ++counters_.receive_capped;
    return false;
  }

  // A handshake answer goes back to where its trigger came from, without making that the peer
  // (only an authentic data datagram does that).
  void reply_to_sender_of_last(std::span<const std::uint8_t> bytes, std::int64_t now_ns) {
    const PeerAddress to = transport_.last_sender();
    emit_handshake(bytes, now_ns, to.size > 0 ? &to : nullptr);
  }
  void emit_handshake(std::span<const std::uint8_t> bytes, std::int64_t now_ns, const PeerAddress* to) {
    ++counters_.handshake_sent;
    emit(bytes, now_ns, to);
  }
  // Through this station's shim, like every datagram it sends.
  void emit(std::span<const std::uint8_t> bytes, std::int64_t now_ns, const PeerAddress* to) {
    if (shim_.passthrough()) {
      transmit(bytes, to);
    } else {
      shim_.enqueue(bytes, now_ns, to);
    }
  }
  void transmit(std::span<const std::uint8_t> bytes, const PeerAddress* to) {
    if (to != nullptr ? transport_.send_to(*to, bytes) : transport_.send(bytes)) {
      ++counters_.sent;
    } else {
      ++counters_.send_failed;
    }
  }

  SecureChannel channel_;
  MessageSender sender_;
  MessageReceiver<RxMsg> receiver_;
  DelayShim shim_;
  DatagramTransport& transport_;
  bool reply_to_sender_;
  const Clock* send_clock_ = nullptr;
  LinkObserver<TxMsg, RxMsg>* observer_ = nullptr;
  LinkCounters counters_;
  std::size_t budget_left_ = kMaxDatagramsPerService;
  // One byte longer than the largest valid datagram, so an oversized one is recognisable.
  std::array<std::uint8_t, kMaxDatagramSize + 1> rx_buffer_{};
};

using LocalLink = Link<CommandMsg, FeedbackMsg>;
using RemoteLink = Link<FeedbackMsg, CommandMsg>;

// Every counter of a link end for a summary's "packets" block, one definition for both
// stations: "<sent_name>_sent" (handed to the transport), "<sent_name>_sealed" (messages
// sealed, some still in the shim at the end), and "<received_name>_datagrams/_accepted/_rejected/
// _duplicate/_stale" name the two directions (commands / feedback); the rest is shared.
template <typename TxMsg, typename RxMsg>
JsonObject link_packets_json(const Link<TxMsg, RxMsg>& link, const std::string& sent_name,
                             const std::string& received_name) {
  const auto& rc = link.receiver().counters();
  JsonObject o;
  o.add(sent_name + "_sent", link.counters().sent)
      .add(sent_name + "_sealed", link.sender().last_sequence())
      .add("send_failed", link.counters().send_failed)
      .add("receive_capped", link.counters().receive_capped)
      .add("shim_lost", link.shim().counters().lost)
      .add("shim_duplicated", link.shim().counters().duplicated)
      .add("shim_overflow", link.shim().counters().overflow)
      .add(received_name + "_datagrams", rc.datagrams)
      .add(received_name + "_accepted", rc.accepted)
      .add(received_name + "_rejected", rc.rejected_total())
      .add(received_name + "_duplicate", rc.duplicate)
      .add(received_name + "_stale", rc.stale)
      .add("sessions_adopted", rc.sessions_adopted)
      .add("no_session", link.counters().no_session)
      .add("handshake_sent", link.counters().handshake_sent)
      .add("handshake", handshake_json(link.channel()))
      .add("rejected_by_reason", rejected_by_reason_json(rc));
  return o;
}

}  // namespace telemanip::protocol
