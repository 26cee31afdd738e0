#pragma once
// The sending half of a link, without a socket: stamps session, sequence and send time,
// encodes, seals under the live session (secure) or leaves it in clear (--insecure).
// Hot-path safe (fixed buffer, no allocation).
#include <cstdint>
#include <span>

#include "telemanip/protocol/codec.hpp"
#include "telemanip/protocol/secure_channel.hpp"

namespace telemanip::protocol {

class MessageSender {
 public:
  // insecure_session_id: the session id of this process in insecure mode (secure mode takes
  // the handshake's).
  MessageSender(const SecureChannel& channel, std::uint64_t insecure_session_id)
      : channel_(channel), insecure_session_id_(insecure_session_id) {}

  // Returns the sealed datagram, valid until the next call; empty while a secure channel holds
  // no session yet (nothing may leave unsealed).
  template <typename Msg>
  std::span<const std::uint8_t> seal(Msg msg, std::int64_t now_ns) {
    const bool secure = channel_.secure();
    if (secure && channel_.live().empty()) return {};
    msg.header.session_id = secure ? channel_.live().id() : insecure_session_id_;
    // One counter for every session: a sequence is never used twice under any key.
    msg.header.sequence = ++sequence_;
    msg.header.send_time_ns = now_ns;
    const std::size_t n = encode(msg, buffer_);
    const std::span<std::uint8_t> d(buffer_.data(), n);
    if (secure) {
      channel_.live().seal(d);
    } else {
      seal_insecure(d);
    }
    return d;
  }
  std::uint64_t session_id() const { return channel_.secure() ? channel_.live().id() : insecure_session_id_; }
  std::uint64_t last_sequence() const { return sequence_; }

 private:
  const SecureChannel& channel_;
  std::uint64_t insecure_session_id_;
  std::uint64_t sequence_ = 0;
  DatagramBuffer buffer_{};
};

}  // namespace telemanip::protocol
