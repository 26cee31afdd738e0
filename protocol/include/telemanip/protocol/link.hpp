#pragma once
// One station's end of the channel: outgoing messages are stamped, sealed, delayed by this
// station's shim (each station delays its own outgoing direction) and handed to the
// transport; incoming datagrams are drained from the transport and checked by the receiver,
// which holds the newest valid one. service() is called once per loop tick.
#include <cstdint>
#include <optional>

#include "telemanip/protocol/delay_shim.hpp"
#include "telemanip/protocol/datagram_transport.hpp"
#include "telemanip/protocol/message_receiver.hpp"
#include "telemanip/protocol/message_sender.hpp"

namespace telemanip::protocol {

struct LinkCounters {
  std::uint64_t sent = 0;        // datagrams handed to the transport
  std::uint64_t send_failed = 0; // transport refused (no peer yet, socket error)
  std::uint64_t receive_capped = 0;  // service() calls that stopped at the per-tick budget
};

// Most datagrams one service() call takes from the transport. A flood of well-formed datagrams
// with a wrong MAC costs ~1.2 us each to reject, so this bounds the receive path to ~80 us of a
// 1 ms tick, however fast they come; what is left waits in the socket for the next tick (the
// kernel drops what its buffer cannot hold). Legitimate traffic is at most 20 datagrams per ms.
inline constexpr std::size_t kMaxDatagramsPerService = 64;

template <typename TxMsg, typename RxMsg>
class Link {
 public:
  Link(const Authenticator& auth, std::uint64_t session_id, ChannelModel outgoing,
       DatagramTransport& transport, bool reply_to_sender, std::size_t shim_capacity = kDefaultShimCapacity)
      : sender_(auth, session_id),
        receiver_(auth),
        shim_(std::move(outgoing), shim_capacity),
        transport_(transport),
        reply_to_sender_(reply_to_sender) {}

  void send(const TxMsg& msg, std::int64_t now_ns) {
    const auto bytes = sender_.seal(msg, now_ns);
    if (shim_.passthrough()) {
      transmit(bytes);
    } else {
      shim_.enqueue(bytes, now_ns);
    }
  }

  // One loop tick: releases due datagrams, checks what is left to receive within this tick's
  // budget, and opens the budget of the next tick.
  void service(std::int64_t now_ns) {
    shim_.release_due(now_ns, [this](std::span<const std::uint8_t> b, std::int64_t, std::int64_t) { transmit(b); });
    receive_pending(now_ns);
    budget_left_ = kMaxDatagramsPerService;
  }

  // Checks the datagrams waiting in the transport, stamped now_ns (their arrival when called
  // on a wake-up), at most what is left of this tick's kMaxDatagramsPerService. Returns false
  // when the budget is spent (what is left waits for the next tick).
  bool receive_pending(std::int64_t now_ns) {
    while (budget_left_ > 0) {
      const std::size_t n = transport_.receive(rx_buffer_);
      if (n == 0) return true;
      --budget_left_;
      const auto status = receiver_.on_datagram(std::span<const std::uint8_t>(rx_buffer_.data(), n), now_ns);
      if (status == DecodeStatus::kOk && reply_to_sender_) transport_.reply_to_last_sender();
    }
    ++counters_.receive_capped;
    return false;
  }

  MessageReceiver<RxMsg>& receiver() { return receiver_; }
  const MessageReceiver<RxMsg>& receiver() const { return receiver_; }
  const MessageSender& sender() const { return sender_; }
  DelayShim& shim() { return shim_; }
  const DelayShim& shim() const { return shim_; }
  const LinkCounters& counters() const { return counters_; }
  DatagramTransport& transport() { return transport_; }

 private:
  void transmit(std::span<const std::uint8_t> bytes) {
    if (transport_.send(bytes)) {
      ++counters_.sent;
    } else {
      ++counters_.send_failed;
    }
  }

  MessageSender sender_;
  MessageReceiver<RxMsg> receiver_;
  DelayShim shim_;
  DatagramTransport& transport_;
  bool reply_to_sender_;
  LinkCounters counters_;
  std::size_t budget_left_ = kMaxDatagramsPerService;
  // One byte longer than the largest valid datagram, so an oversized one is recognisable.
  std::array<std::uint8_t, kMaxDatagramSize + 1> rx_buffer_{};
};

using LocalLink = Link<CommandMsg, FeedbackMsg>;
using RemoteLink = Link<FeedbackMsg, CommandMsg>;

}  // namespace telemanip::protocol
