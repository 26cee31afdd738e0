#pragma once
// Datagram authentication with a 32-byte pre-shared key (libsodium crypto_auth,
// HMAC-SHA-512-256). Gives integrity and authenticity, not confidentiality: the payload
// (angles, forces) travels in clear. With --insecure the MAC field is all zeros and not
// checked, and both programs say so loudly at start.
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

namespace telemanip::protocol {

constexpr std::size_t kKeySize = 32;
using Key = std::array<std::uint8_t, kKeySize>;

// Key files hold the key as 64 hex characters and a newline, mode 0600.
// Throws ConfigError naming the file when it is missing, unreadable, accessible by group or
// others, or holds anything but the key.
Key load_key_file(const std::string& path);
// Writes a fresh random key with mode 0600, atomically; refuses to overwrite an existing file.
void write_new_key_file(const std::string& path);
// Overwrites a key in memory with zeros (not optimised away) and empties it.
void wipe_key(std::optional<Key>& key);

// A random 64-bit session id from the OS generator (never 0).
std::uint64_t random_session_id();

class Authenticator {
 public:
  // nullopt = insecure mode.
  explicit Authenticator(std::optional<Key> key);
  ~Authenticator();  // wipes the key
  Authenticator(const Authenticator&) = delete;
  Authenticator& operator=(const Authenticator&) = delete;
  bool secure() const { return key_.has_value(); }
  // Fills the last kMacSize bytes of datagram with the MAC of the bytes before them.
  void seal(std::span<std::uint8_t> datagram) const;
  // Constant-time check of the trailing MAC (always true in insecure mode).
  bool verify(std::span<const std::uint8_t> datagram) const;

 private:
  std::optional<Key> key_;
};

}  // namespace telemanip::protocol
