#pragma once
// One established session as one side holds it: the two direction keys and the session id
// that the handshake derived. Data datagrams are sealed with ChaCha20-Poly1305-IETF:
//   key   = this side's sending key (initiator->responder or responder->initiator)
//   nonce = 4 zero bytes || sequence (u64 LE); a sender never repeats a sequence, and each
//           direction has its own key, so no (key, nonce) pair is ever used twice
//   AD    = the 28 header bytes (magic, version, type, session id, sequence, send time)
//   the payload is encrypted in place and the 16-byte tag fills the datagram's last bytes.
// A datagram of any other session fails to open: it was sealed under other keys.
#include <cstdint>
#include <span>

#include "telemanip/protocol/authenticator.hpp"
#include "telemanip/protocol/codec.hpp"

namespace telemanip::protocol {

enum class Role : std::uint8_t { kInitiator, kResponder };

struct SessionKeys {
  std::uint64_t id = 0;  // 0 = none
  Key initiator_to_responder{};
  Key responder_to_initiator{};
  void wipe();
};

class SessionCipher {
 public:
  SessionCipher() = default;
  ~SessionCipher() { clear(); }
  SessionCipher(const SessionCipher&) = delete;
  SessionCipher& operator=(const SessionCipher&) = delete;

  // Takes the keys (and wipes them in `keys`).
  void assign(SessionKeys& keys, Role role);
  // Takes other's session, leaving other empty.
  void take(SessionCipher& other);
  void clear();
  bool empty() const { return id_ == 0; }
  std::uint64_t id() const { return id_; }
  // How many datagrams this session has sealed (the re-key rule counts them).
  std::uint64_t sealed() const { return sealed_; }

  // datagram: a whole encoded data datagram, payload in clear; encrypts it and writes the tag.
  void seal(std::span<std::uint8_t> datagram) const;
  // Checks the tag and writes the datagram with its payload in clear into plain (same size);
  // false (plain untouched beyond scratch) when it was not sealed by this session's peer.
  bool open(std::span<const std::uint8_t> datagram, std::span<std::uint8_t> plain) const;

 private:
  std::uint64_t id_ = 0;
  mutable std::uint64_t sealed_ = 0;  // a count, not state of the keys: sealing stays a const use of them
  Key send_key_{};
  Key receive_key_{};
};

// --insecure: the payload stays in clear and the tag is all zeros.
void seal_insecure(std::span<std::uint8_t> datagram);

}  // namespace telemanip::protocol
