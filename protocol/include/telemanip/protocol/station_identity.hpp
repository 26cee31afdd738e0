#pragma once
// A station's identity in the handshake: a name of 1-32 characters [A-Za-z0-9._-], carried
// zero-padded in 32 bytes. Both identities are covered by the HELLO's MAC and go into the key
// derivation, so where several station pairs share one pre-shared key, one pair's handshake
// cannot be spliced onto another: a responder answers only a HELLO addressed to its own
// identity from an initiator identity it is configured to accept.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace telemanip::protocol {

constexpr std::size_t kIdentitySize = 32;
using Identity = std::array<std::uint8_t, kIdentitySize>;

// Throws ConfigError naming what (e.g. "--identity") when name is empty, longer than 32
// characters or holds a character outside [A-Za-z0-9._-].
Identity identity_from_name(std::string_view name, std::string_view what);
// The name an identity holds (its bytes up to the first zero).
std::string identity_name(const Identity& id);

// The default names: a station that configures none still names itself.
inline constexpr std::string_view kDefaultLocalIdentity = "local";
inline constexpr std::string_view kDefaultRemoteIdentity = "remote";

// The local identities a responder accepts (at most kMaxAcceptedIdentities).
struct AcceptedIdentities {
  static constexpr std::size_t kMaxAcceptedIdentities = 16;
  std::array<Identity, kMaxAcceptedIdentities> ids{};
  std::size_t count = 0;
  // Throws ConfigError when full.
  void add(const Identity& id, std::string_view what);
  bool contains(const Identity& id) const;
};

}  // namespace telemanip::protocol
