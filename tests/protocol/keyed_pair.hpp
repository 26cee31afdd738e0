#pragma once
// Test fixture: an initiator and a responder channel under one PSK with a session already
// established between them (the handshake run directly, as the virtual-time runner does), and
// the byte helpers the protocol tests share.
#include <cstdint>
#include <span>
#include <vector>

#include "telemanip/protocol/message_sender.hpp"
#include "telemanip/protocol/secure_channel.hpp"

namespace telemanip::protocol::testing {

constexpr std::int64_t kMs = 1'000'000;  // ns
constexpr std::int64_t kS = 1'000 * kMs;
using Bytes = std::vector<std::uint8_t>;

// A copy of bytes the channel lends (its buffers are reused by the next call).
inline Bytes copy_bytes(std::span<const std::uint8_t> s) {
  return {s.begin(), s.end()};
}

// A COMMAND carrying gamma_rad, sealed by tx at now_ns.
inline Bytes sealed_command(MessageSender& tx, std::int64_t now_ns, double gamma_rad = 0.1) {
  CommandMsg m;
  m.gamma_l_rad = gamma_rad;
  return copy_bytes(tx.seal(m, now_ns));
}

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
