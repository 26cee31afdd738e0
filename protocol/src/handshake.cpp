#include "telemanip/protocol/handshake.hpp"

#include <sodium.h>

#include "telemanip/protocol/byte_io.hpp"

namespace telemanip::protocol {

static_assert(crypto_scalarmult_BYTES == kPublicKeySize && crypto_scalarmult_SCALARBYTES == kSecretKeySize);

namespace {
constexpr std::size_t kMac = Authenticator::kHandshakeMacSize;

void write_prefix(ByteWriter& w, std::uint8_t type) {
  w.u8(kMagic0);
  w.u8(kMagic1);
  w.u8(kWireVersion);
  w.u8(type);
}

template <std::size_t N>
void append_mac(const Authenticator& auth, std::array<std::uint8_t, N>& d) {
  auth.handshake_mac(std::span<const std::uint8_t>(d.data(), N - kMac),
                     std::span<std::uint8_t, kMac>(d.data() + N - kMac, kMac));
}

DecodeStatus check(const Authenticator& auth, std::span<const std::uint8_t> d, std::uint8_t type, std::size_t size) {
  if (d.size() > kMaxDatagramSize) return DecodeStatus::kOversized;
  if (d.size() < 4) return DecodeStatus::kTruncated;
  if (d[0] != kMagic0 || d[1] != kMagic1) return DecodeStatus::kBadMagic;
  if (d[2] != kWireVersion) return DecodeStatus::kBadVersion;
  if (d[3] != type) return DecodeStatus::kBadType;
  if (d.size() != size) return d.size() < size ? DecodeStatus::kTruncated : DecodeStatus::kBadLength;
  if (!auth.verify_handshake_mac(d)) return DecodeStatus::kBadMac;
  return DecodeStatus::kOk;
}
}  // namespace

PublicKey public_key_of(const SecretKey& secret) {
  PublicKey pk{};
  crypto_scalarmult_base(pk.data(), secret.data());
  return pk;
}

Hash hash_of(std::span<const std::uint8_t> bytes) {
  Hash h{};
  crypto_generichash(h.data(), h.size(), bytes.data(), bytes.size(), nullptr, 0);
  return h;
}

HelloBytes build_hello(const Authenticator& auth, const Hello& m) {
  HelloBytes d{};
  ByteWriter w(d);
  write_prefix(w, kTypeHello);
  w.bytes(m.nonce);
  w.bytes(m.ephemeral);
  w.i64(m.timestamp_ns);
  w.u64(m.rekeys_session);
  w.bytes(m.initiator);
  w.bytes(m.responder);
  w.bytes(m.cookie);
  append_mac(auth, d);
  return d;
}

WelcomeBytes build_welcome(const Authenticator& auth, const Welcome& m) {
  WelcomeBytes d{};
  ByteWriter w(d);
  write_prefix(w, kTypeWelcome);
  w.bytes(m.nonce);
  w.bytes(m.ephemeral);
  w.bytes(m.hello_hash);
  w.u64(m.continues_session);
  append_mac(auth, d);
  return d;
}

RetryBytes build_retry(const Authenticator& auth, const Retry& m) {
  RetryBytes d{};
  ByteWriter w(d);
  write_prefix(w, kTypeRetry);
  w.u64(m.session_id);
  w.bytes(m.cookie);
  append_mac(auth, d);
  return d;
}

CookieBytes build_cookie(const Authenticator& auth, const CookieReply& m) {
  CookieBytes d{};
  ByteWriter w(d);
  write_prefix(w, kTypeCookie);
  w.bytes(m.hello_hash);
  w.bytes(m.cookie);
  append_mac(auth, d);
  return d;
}

DecodeStatus parse_hello(const Authenticator& auth, std::span<const std::uint8_t> d, Hello& out) {
  if (auto s = check(auth, d, kTypeHello, kHelloSize); s != DecodeStatus::kOk) return s;
  ByteReader r(d, 4);
  r.bytes(out.nonce);
  r.bytes(out.ephemeral);
  out.timestamp_ns = r.i64();
  out.rekeys_session = r.u64();
  r.bytes(out.initiator);
  r.bytes(out.responder);
  r.bytes(out.cookie);
  return DecodeStatus::kOk;
}

DecodeStatus parse_welcome(const Authenticator& auth, std::span<const std::uint8_t> d, Welcome& out) {
  if (auto s = check(auth, d, kTypeWelcome, kWelcomeSize); s != DecodeStatus::kOk) return s;
  ByteReader r(d, 4);
  r.bytes(out.nonce);
  r.bytes(out.ephemeral);
  r.bytes(out.hello_hash);
  out.continues_session = r.u64();
  return DecodeStatus::kOk;
}

DecodeStatus parse_retry(const Authenticator& auth, std::span<const std::uint8_t> d, Retry& out) {
  if (auto s = check(auth, d, kTypeRetry, kRetrySize); s != DecodeStatus::kOk) return s;
  ByteReader r(d, 4);
  out.session_id = r.u64();
  r.bytes(out.cookie);
  return DecodeStatus::kOk;
}

DecodeStatus parse_cookie(const Authenticator& auth, std::span<const std::uint8_t> d, CookieReply& out) {
  if (auto s = check(auth, d, kTypeCookie, kCookieMessageSize); s != DecodeStatus::kOk) return s;
  ByteReader r(d, 4);
  r.bytes(out.hello_hash);
  r.bytes(out.cookie);
  return DecodeStatus::kOk;
}

bool derive_session_keys(const Authenticator& auth, const SecretKey& own_secret, const PublicKey& peer_public,
                         std::span<const std::uint8_t> hello, std::span<const std::uint8_t> welcome,
                         const Identity& initiator, const Identity& responder, SessionKeys& out) {
  std::array<std::uint8_t, crypto_scalarmult_BYTES> shared{};
  // libsodium returns -1 when the result is all zeros (a low-order peer key).
  if (crypto_scalarmult(shared.data(), own_secret.data(), peer_public.data()) != 0) {
    sodium_memzero(shared.data(), shared.size());
    return false;
  }
  crypto_generichash_state st;
  Hash transcript{};
  crypto_generichash_init(&st, nullptr, 0, transcript.size());
  crypto_generichash_update(&st, hello.data(), hello.size());
  crypto_generichash_update(&st, welcome.data(), welcome.size());
  crypto_generichash_final(&st, transcript.data(), transcript.size());
  auth.derive_session(shared, transcript, initiator, responder, out);
  sodium_memzero(shared.data(), shared.size());
  return true;
}

}  // namespace telemanip::protocol
