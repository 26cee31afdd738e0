#pragma once
// The handshake messages, in the spirit of WireGuard / Noise with a pre-shared key: each side
// contributes a fresh random nonce and an ephemeral X25519 key, both authenticated with the
// PSK; the session keys come from the PSK, the X25519 result, the transcript and both
// stations' identities (Authenticator::derive_session). Building and parsing only; the state
// machine that decides when to send and what to accept is SecureChannel (secure_channel.hpp).
//
// Every message starts with the 4 bytes of a data datagram: 0x54 0x4D, version, type; the
// MAC is keyed BLAKE2b-256 under the handshake key (crypto_kdf subkey 1, context "TMhshake")
// over every byte before it. All integers little-endian. Identities are 32 bytes: a name of
// 1-32 characters [A-Za-z0-9._-], zero-padded (station_identity.hpp).
//
//   HELLO (type 3, initiator -> responder), 180 bytes
//     4   16  initiator nonce (random)
//     20  32  initiator ephemeral X25519 public key
//     52  8   initiator timestamp (i64, CLOCK_REALTIME [ns]): strictly increasing per initiator,
//             so a responder refuses a HELLO not newer than the newest it accepted
//     60  8   the session this HELLO re-keys (u64; the initiator's live session, 0 = none)
//     68  32  initiator identity
//     100 32  responder identity (the station the initiator means to reach)
//     132 16  cookie: echoed from the responder's last COOKIE or RETRY to this initiator
//             (zeros when it holds none); the responder does no X25519 without a valid one
//     148 32  MAC
//   WELCOME (type 4, responder -> initiator), 124 bytes
//     4   16  responder nonce (random)
//     20  32  responder ephemeral X25519 public key
//     52  32  BLAKE2b-256 of the whole HELLO it answers
//     84  8   the session the new one continues (u64): the HELLO's field when it names the
//             responder's live session (a re-key of the same two processes), else 0
//     92  32  MAC
//   RETRY (type 5, responder -> initiator), 60 bytes: "I hold no such session, handshake again"
//     4   8   the session id the responder could not open (u64)
//     12  16  a cookie for the address the data came from (see COOKIE)
//     28  32  MAC
//   COOKIE (type 6, responder -> initiator), 84 bytes: "send that HELLO again with this"
//     4   32  BLAKE2b-256 of the whole HELLO it answers
//     52  16  cookie: opaque to the initiator (the responder's keyed hash of the source
//             address and the initiator identity under a secret that is random per process
//             and renewed every 2 minutes; a restarted responder honours no earlier cookie)
//     68  32  MAC
//
//   transcript = BLAKE2b-256(HELLO || WELCOME), both whole
//   shared     = X25519(own ephemeral secret, peer ephemeral public), refused when all zero
//   master     = BLAKE2b-256(key = PSK, shared || transcript || initiator id || responder id)
//   keys       = crypto_kdf(master, context "TMsessn5"): subkey 1 = initiator->responder,
//                subkey 2 = responder->initiator (32 bytes each), subkey 3 = session id
//                (first 8 bytes of a 16-byte subkey, u64 LE; 0 becomes 1)
#include <array>
#include <cstdint>
#include <span>

#include "telemanip/protocol/authenticator.hpp"
#include "telemanip/protocol/codec.hpp"
#include "telemanip/protocol/session_cipher.hpp"
#include "telemanip/protocol/station_identity.hpp"

namespace telemanip::protocol {

constexpr std::size_t kHandshakeNonceSize = 16;
constexpr std::size_t kPublicKeySize = 32;
constexpr std::size_t kSecretKeySize = 32;
constexpr std::size_t kCookieSize = 16;
constexpr std::size_t kHelloSize = 180;
constexpr std::size_t kWelcomeSize = 124;
constexpr std::size_t kRetrySize = 60;
constexpr std::size_t kCookieMessageSize = 84;

using HandshakeNonce = std::array<std::uint8_t, kHandshakeNonceSize>;
using PublicKey = std::array<std::uint8_t, kPublicKeySize>;
using SecretKey = std::array<std::uint8_t, kSecretKeySize>;
using Hash = std::array<std::uint8_t, Authenticator::kHashSize>;
using HelloBytes = std::array<std::uint8_t, kHelloSize>;
using WelcomeBytes = std::array<std::uint8_t, kWelcomeSize>;
using RetryBytes = std::array<std::uint8_t, kRetrySize>;
using CookieBytes = std::array<std::uint8_t, kCookieMessageSize>;
using Cookie = std::array<std::uint8_t, kCookieSize>;

struct Hello {
  HandshakeNonce nonce{};
  PublicKey ephemeral{};
  std::int64_t timestamp_ns = 0;
  std::uint64_t rekeys_session = 0;
  Identity initiator{};
  Identity responder{};
  Cookie cookie{};
};
struct Welcome {
  HandshakeNonce nonce{};
  PublicKey ephemeral{};
  Hash hello_hash{};
  std::uint64_t continues_session = 0;
};
struct Retry {
  std::uint64_t session_id = 0;
  Cookie cookie{};
};
struct CookieReply {
  Hash hello_hash{};
  Cookie cookie{};
};

// The public key of an X25519 secret (crypto_scalarmult_base).
PublicKey public_key_of(const SecretKey& secret);
Hash hash_of(std::span<const std::uint8_t> bytes);  // unkeyed BLAKE2b-256

HelloBytes build_hello(const Authenticator& auth, const Hello& m);
WelcomeBytes build_welcome(const Authenticator& auth, const Welcome& m);
RetryBytes build_retry(const Authenticator& auth, const Retry& m);
CookieBytes build_cookie(const Authenticator& auth, const CookieReply& m);

// Size, prefix and MAC, in that order (the MAC is the only cryptographic work); kOk fills out.
DecodeStatus parse_hello(const Authenticator& auth, std::span<const std::uint8_t> d, Hello& out);
DecodeStatus parse_welcome(const Authenticator& auth, std::span<const std::uint8_t> d, Welcome& out);
DecodeStatus parse_retry(const Authenticator& auth, std::span<const std::uint8_t> d, Retry& out);
DecodeStatus parse_cookie(const Authenticator& auth, std::span<const std::uint8_t> d, CookieReply& out);

// The session both sides derive; false (out untouched) for a low-order peer key. The
// identities are the HELLO's (initiator, responder).
bool derive_session_keys(const Authenticator& auth, const SecretKey& own_secret, const PublicKey& peer_public,
                         std::span<const std::uint8_t> hello, std::span<const std::uint8_t> welcome,
                         const Identity& initiator, const Identity& responder, SessionKeys& out);

}  // namespace telemanip::protocol
