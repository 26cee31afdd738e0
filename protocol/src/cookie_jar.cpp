#include "telemanip/protocol/cookie_jar.hpp"

#include <sodium.h>

namespace telemanip::protocol {

CookieJar::~CookieJar() {
  sodium_memzero(secret_.data(), secret_.size());
  sodium_memzero(previous_.data(), previous_.size());
}

void CookieJar::rotate_if_due(std::int64_t now_ns) {
  if (have_secret_ && now_ns - secret_born_ns_ < rotation_ns_) return;
  if (have_secret_) {
    previous_ = secret_;
    // A secret two rotations old is no longer honoured.
    have_previous_ = now_ns - secret_born_ns_ < 2 * rotation_ns_;
  }
  if (random_ != nullptr) {
    random_(secret_.data(), secret_.size());
  } else {
    randombytes_buf(secret_.data(), secret_.size());
  }
  have_secret_ = true;
  secret_born_ns_ = now_ns;
}

Cookie CookieJar::mac(const Secret& secret, const PeerAddress& from) {
  Cookie c{};
  crypto_generichash(c.data(), c.size(), from.bytes.data(), from.size, secret.data(), secret.size());
  return c;
}

Cookie CookieJar::cookie_for(const PeerAddress& from, std::int64_t now_ns) {
  rotate_if_due(now_ns);
  return mac(secret_, from);
}

bool CookieJar::valid(const Cookie& cookie, const PeerAddress& from, std::int64_t now_ns) {
  rotate_if_due(now_ns);
  const Cookie current = mac(secret_, from);
  if (sodium_memcmp(current.data(), cookie.data(), cookie.size()) == 0) return true;
  if (!have_previous_) return false;
  const Cookie previous = mac(previous_, from);
  return sodium_memcmp(previous.data(), cookie.data(), cookie.size()) == 0;
}

}  // namespace telemanip::protocol
