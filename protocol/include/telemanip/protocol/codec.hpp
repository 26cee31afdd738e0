#pragma once
// Wire format of the data datagrams (version 5): explicit little-endian, no struct memcpy.
//
//   offset size field
//   0      2    magic 0x54 0x4D ("TM")
//   2      1    version (kWireVersion)
//   3      1    type (1 = command, 2 = feedback; 3-6 are the handshake, see handshake.hpp)
//   4      8    session id (u64): which session's keys sealed it (derived by the handshake)
//   12     8    sequence (u64): strictly increasing per sender; also the AEAD nonce
//   20     8    send time [ns] (i64)
//   28     ...  payload (doubles as IEEE-754 binary64 bit patterns), ENCRYPTED
//   end-16 16   Poly1305 tag
//
// Payloads, in this order (messages.hpp says what each field means):
//   command  (26 B): gamma_l f64, q_l f64, port_value f64, port u8 (PortKind, < kCount),
//                    flags u8 (CommandFlags; undefined bits set are rejected)
//   feedback (84 B): gamma_r f64, b u8 (0/1), grasp_state u8, flags u16, f_k f64, beta1 f64,
//                    beta2 f64, alpha f64, d_k f64, echo_sequence u64, echo_send_time i64,
//                    echo_hold i64 (>= 0), port_value f64
// Version 3 added the two port fields (the wave and TDPA schemes, README "Controllers");
// version 4 the command's flags (the operator's device faulted: the remote holds); version 5
// changed only the handshake (identities, cookies, re-keying; handshake.hpp).
//
// Sealing (session_cipher.hpp): ChaCha20-Poly1305-IETF with the sender's direction key,
// nonce = 4 zero bytes || sequence (u64 LE), associated data = the 28 header bytes, the
// payload encrypted in place. With --insecure the payload is in clear and the tag all zeros.
//
// Decoding never throws: it returns a DecodeStatus, and a message with any non-finite or
// out-of-range field is rejected, so nothing unchecked reaches a controller.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "telemanip/protocol/messages.hpp"

namespace telemanip::protocol {

constexpr std::uint8_t kMagic0 = 0x54;  // 'T'
constexpr std::uint8_t kMagic1 = 0x4D;  // 'M'
constexpr std::uint8_t kWireVersion = 5;
constexpr std::uint8_t kTypeCommand = 1;
constexpr std::uint8_t kTypeFeedback = 2;
constexpr std::uint8_t kTypeHello = 3;    // handshake: initiator -> responder
constexpr std::uint8_t kTypeWelcome = 4;  // handshake: responder -> initiator
constexpr std::uint8_t kTypeRetry = 5;    // responder -> initiator: "I hold no session, re-key"
constexpr std::uint8_t kTypeCookie = 6;   // responder -> initiator: "send that HELLO again with this cookie"

constexpr std::size_t kHeaderSize = 28;
constexpr std::size_t kTagSize = 16;  // Poly1305
constexpr std::size_t kCommandPayloadSize = 26;
constexpr std::size_t kFeedbackPayloadSize = 84;
constexpr std::size_t kCommandDatagramSize = kHeaderSize + kCommandPayloadSize + kTagSize;    // 70
constexpr std::size_t kFeedbackDatagramSize = kHeaderSize + kFeedbackPayloadSize + kTagSize;  // 128
// Anything longer is rejected as oversized before any other work.
constexpr std::size_t kMaxDatagramSize = 256;

using DatagramBuffer = std::array<std::uint8_t, kMaxDatagramSize>;

enum class DecodeStatus : std::uint8_t {
  kOk = 0,
  kTruncated,  // shorter than its type's size
  kOversized,  // longer than kMaxDatagramSize
  kBadMagic,
  kBadVersion,
  kBadType,         // unknown type, or a type this receiver does not accept
  kBadLength,       // length does not match the type
  kBadMac,          // authentication failed: AEAD tag of a data datagram, MAC of a handshake one
  kNonFinite,       // a NaN or Inf field
  kOutOfRange,      // e.g. B not 0/1, unknown grasp state
  kReplay,          // sequence not newer than the newest accepted of this session
  kRetiredSession,  // a session that was already replaced by a newer one
  kStaleSession,    // another session, older than the live one by the peer's clock
  // Secure mode (the handshake):
  kUnknownSession,   // sealed under a session this station does not hold (earlier or foreign)
  kHandshakeReplay,  // a HELLO not newer than the newest accepted, a WELCOME or RETRY that answers nothing outstanding
  kRateLimited,      // an authentic HELLO beyond the responder's handshake rate
  kBadKey,           // an ephemeral public key of low order (the shared secret would be zero)
  kTooLate,          // delayed beyond the configured bound (delay_bound_guard.hpp): counted as lost
  kWrongIdentity,    // a HELLO addressed to another responder, or from an initiator not accepted here
  kCookieRequired,   // an authentic HELLO without a valid cookie: answered with a COOKIE, no X25519
  kCount
};

const char* to_string(DecodeStatus s);

// Encoders write the datagram in clear and return its full size (tag space included); the
// SessionCipher then encrypts the payload and fills the tag in place.
std::size_t encode(const CommandMsg& msg, std::span<std::uint8_t> out);
std::size_t encode(const FeedbackMsg& msg, std::span<std::uint8_t> out);

// Structural checks only (length, magic, version, type) - cheap, before any cryptography.
DecodeStatus check_frame(std::span<const std::uint8_t> datagram, std::uint8_t expected_type);

// Full decode of a frame that passed check_frame, with its payload in clear (opened).
DecodeStatus decode(std::span<const std::uint8_t> datagram, CommandMsg& out);
DecodeStatus decode(std::span<const std::uint8_t> datagram, FeedbackMsg& out);

template <typename Msg>
constexpr std::uint8_t message_type();
template <>
constexpr std::uint8_t message_type<CommandMsg>() {
  return kTypeCommand;
}
template <>
constexpr std::uint8_t message_type<FeedbackMsg>() {
  return kTypeFeedback;
}

}  // namespace telemanip::protocol
