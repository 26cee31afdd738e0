#pragma once
// The sending half of a link, without a socket: stamps session, sequence and send time,
// encodes, seals. Hot-path safe (fixed buffer, no allocation).
#include <cstdint>
#include <span>

#include "telemanip/protocol/authenticator.hpp"
#include "telemanip/protocol/codec.hpp"

namespace telemanip::protocol {

class MessageSender {
 public:
  MessageSender(const Authenticator& auth, std::uint64_t session_id)
      : auth_(auth), session_id_(session_id) {}

  // Returns the sealed datagram; valid until the next call.
  template <typename Msg>
  std::span<const std::uint8_t> seal(Msg msg, std::int64_t now_ns) {
    msg.header.session_id = session_id_;
    msg.header.sequence = ++sequence_;
    msg.header.send_time_ns = now_ns;
    const std::size_t n = encode(msg, buffer_);
    auth_.seal(std::span<std::uint8_t>(buffer_.data(), n));
    return {buffer_.data(), n};
  }
  std::uint64_t session_id() const { return session_id_; }
  std::uint64_t last_sequence() const { return sequence_; }

 private:
  const Authenticator& auth_;
  std::uint64_t session_id_;
  std::uint64_t sequence_ = 0;
  DatagramBuffer buffer_{};
};

}  // namespace telemanip::protocol
