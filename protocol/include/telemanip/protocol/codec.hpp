#pragma once
// Wire format: explicit little-endian, no struct memcpy.
//
//   offset size field
//   0      2    magic 0x54 0x4D ("TM")
//   2      1    version (kWireVersion)
//   3      1    type (1 = command, 2 = feedback)
//   4      8    session id (u64)
//   12     8    sequence (u64)
//   20     8    send time [ns] (i64)
//   28     ...  payload (doubles as IEEE-754 binary64 bit patterns)
//   end-32 32   MAC: HMAC-SHA-512-256 over all preceding bytes (zeros with --insecure)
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
constexpr std::uint8_t kWireVersion = 1;
constexpr std::uint8_t kTypeCommand = 1;
constexpr std::uint8_t kTypeFeedback = 2;

constexpr std::size_t kHeaderSize = 28;
constexpr std::size_t kMacSize = 32;
constexpr std::size_t kCommandPayloadSize = 16;
constexpr std::size_t kFeedbackPayloadSize = 76;
constexpr std::size_t kCommandDatagramSize = kHeaderSize + kCommandPayloadSize + kMacSize;    // 76
constexpr std::size_t kFeedbackDatagramSize = kHeaderSize + kFeedbackPayloadSize + kMacSize;  // 136
// Anything longer is rejected as oversized before any other work.
constexpr std::size_t kMaxDatagramSize = 256;

using DatagramBuffer = std::array<std::uint8_t, kMaxDatagramSize>;

enum class DecodeStatus : std::uint8_t {
  kOk = 0,
  kTruncated,     // shorter than header + MAC
  kOversized,     // longer than kMaxDatagramSize
  kBadMagic,
  kBadVersion,
  kBadType,       // unknown type, or a type this receiver does not accept
  kBadLength,     // length does not match the type
  kBadMac,
  kNonFinite,     // a NaN or Inf field
  kOutOfRange,    // e.g. B not 0/1, unknown grasp state
  kReplay,        // sequence not newer than the newest accepted of this session
  kRetiredSession,  // a session that was already replaced by a newer one
  kStaleSession,    // another session, older than the live one by the peer's clock
  kCount
};

const char* to_string(DecodeStatus s);

// Encoders write the datagram without MAC and return its full size (MAC space included);
// the Authenticator fills the MAC in place.
std::size_t encode(const CommandMsg& msg, std::span<std::uint8_t> out);
std::size_t encode(const FeedbackMsg& msg, std::span<std::uint8_t> out);

// Structural checks only (length, magic, version, type) - cheap, before the MAC.
DecodeStatus check_frame(std::span<const std::uint8_t> datagram, std::uint8_t expected_type);

// Full decode of a frame that passed check_frame and the MAC.
DecodeStatus decode(std::span<const std::uint8_t> datagram, CommandMsg& out);
DecodeStatus decode(std::span<const std::uint8_t> datagram, FeedbackMsg& out);

template <typename Msg>
constexpr std::uint8_t message_type();
template <>
constexpr std::uint8_t message_type<CommandMsg>() { return kTypeCommand; }
template <>
constexpr std::uint8_t message_type<FeedbackMsg>() { return kTypeFeedback; }

}  // namespace telemanip::protocol
