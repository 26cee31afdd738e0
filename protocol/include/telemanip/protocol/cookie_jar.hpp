#pragma once
// The responder's cookies (WireGuard's cookie reply, for a pre-shared key): a cookie is the
// first 16 bytes of BLAKE2b keyed with a secret that is random per process and renewed every
// rotation_ns, over the source address it was given to. The responder hands one out in every
// COOKIE and RETRY, and does X25519 only for a HELLO that echoes a cookie of the current or
// the previous secret for the address it came from. A HELLO recorded before a restart, or
// replayed from another address, carries no such cookie, so it costs one MAC check and a
// COOKIE reply to its sender, whatever its timestamp - and only the PSK's holder can put a
// cookie into a HELLO (the HELLO's MAC covers it). The secrets are wiped on destruction.
#include <array>
#include <cstdint>

#include "telemanip/protocol/datagram_transport.hpp"
#include "telemanip/protocol/handshake.hpp"

namespace telemanip::protocol {

class CookieJar {
 public:
  using RandomBytes = void (*)(void* out, std::size_t size);  // nullptr = libsodium randombytes_buf

  explicit CookieJar(RandomBytes random = nullptr, std::int64_t rotation_ns = 120'000'000'000)
      : random_(random), rotation_ns_(rotation_ns) {}
  ~CookieJar();
  CookieJar(const CookieJar&) = delete;
  CookieJar& operator=(const CookieJar&) = delete;

  Cookie cookie_for(const PeerAddress& from, std::int64_t now_ns);
  bool valid(const Cookie& cookie, const PeerAddress& from, std::int64_t now_ns);

 private:
  using Secret = std::array<std::uint8_t, 32>;
  void rotate_if_due(std::int64_t now_ns);
  static Cookie mac(const Secret& secret, const PeerAddress& from);

  RandomBytes random_;
  std::int64_t rotation_ns_;
  bool have_secret_ = false;
  bool have_previous_ = false;
  std::int64_t secret_born_ns_ = 0;
  Secret secret_{};
  Secret previous_{};
};

}  // namespace telemanip::protocol
