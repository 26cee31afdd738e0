#pragma once
// The pre-shared key: key files, and the keyed functions of the handshake. With --insecure
// there is no key, no handshake and no encryption, and both programs say so loudly at start.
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
// others, or holds anything but the key. Returned as the optional the programs keep (built in
// place: no copy of the key is left behind in a temporary).
std::optional<Key> load_key_file(const std::string& path);
// Writes a fresh random key with mode 0600, atomically; refuses to overwrite an existing file.
void write_new_key_file(const std::string& path);
// Overwrites a key in memory with zeros (not optimised away) and empties it.
void wipe_key(std::optional<Key>& key);
// Overwrites bytes that held secrets or plaintext with zeros (not optimised away).
void wipe_bytes(std::span<std::uint8_t> bytes);

// Wipes a key when the scope ends however it ends: an error on the way from the key file to
// the Authenticator (a busy port, a bad log dir) leaves no copy behind.
class KeyWipeGuard {
 public:
  explicit KeyWipeGuard(std::optional<Key>& key) : key_(key) {}
  ~KeyWipeGuard() { wipe_key(key_); }
  KeyWipeGuard(const KeyWipeGuard&) = delete;
  KeyWipeGuard& operator=(const KeyWipeGuard&) = delete;

 private:
  std::optional<Key>& key_;
};

// A random 64-bit session id from the OS generator (never 0).
std::uint64_t random_session_id();

struct SessionKeys;

// The pre-shared key and what is derived from it. It never seals a data datagram itself: it
// authenticates the handshake messages (handshake.hpp) and turns a handshake's X25519 result
// and transcript into the per-session keys (session_cipher.hpp). nullopt = insecure mode.
class Authenticator {
 public:
  static constexpr std::size_t kHandshakeMacSize = 32;  // BLAKE2b-256
  static constexpr std::size_t kHashSize = 32;          // BLAKE2b-256

  explicit Authenticator(std::optional<Key> key);
  ~Authenticator();  // wipes the keys
  Authenticator(const Authenticator&) = delete;
  Authenticator& operator=(const Authenticator&) = delete;
  bool secure() const { return psk_.has_value(); }

  // Writes the handshake MAC (keyed BLAKE2b-256 under the handshake key) of message into mac.
  void handshake_mac(std::span<const std::uint8_t> message, std::span<std::uint8_t, kHandshakeMacSize> mac) const;
  // Constant-time check of the last kHandshakeMacSize bytes of a handshake datagram.
  bool verify_handshake_mac(std::span<const std::uint8_t> datagram) const;
  // The session's keys and id from the X25519 shared secret, the transcript hash and the two
  // stations' identities (32 bytes each, handshake.hpp).
  void derive_session(std::span<const std::uint8_t, 32> shared_secret,
                      std::span<const std::uint8_t, kHashSize> transcript, std::span<const std::uint8_t, 32> initiator,
                      std::span<const std::uint8_t, 32> responder, SessionKeys& out) const;

 private:
  std::optional<Key> psk_;
  Key handshake_key_{};  // crypto_kdf subkey 1, context "TMhshake", of the pre-shared key
};

}  // namespace telemanip::protocol
