#pragma once
// Test fixture: an initiator and a responder channel under one PSK with a session already
// established between them (the handshake run directly, as the virtual-time runner does).
#include "telemanip/protocol/secure_channel.hpp"

namespace telemanip::protocol::testing {

inline Key key_of(std::uint8_t fill) {
  Key k{};
  k.fill(fill);
  return k;
}

// A distinct source address per n (as the responder's per-source budgets and cookies see it).
inline PeerAddress address_for_test(std::uint8_t n) {
  PeerAddress a;
  a.bytes[0] = 2;  // AF_INET-like: family, then n
  a.bytes[1] = n;
  a.size = 16;
  return a;
}

struct KeyedPair {
  explicit KeyedPair(std::optional<Key> key, HandshakeConfig cfg = {})
      : auth(key), initiator(auth, Role::kInitiator, cfg), responder(auth, Role::kResponder, cfg) {
    establish_in_process(initiator, responder, 0);
  }
  Authenticator auth;
  SecureChannel initiator;
  SecureChannel responder;
};

}  // namespace telemanip::protocol::testing
