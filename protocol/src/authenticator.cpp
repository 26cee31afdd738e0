#include "telemanip/protocol/authenticator.hpp"

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>
#include <cerrno>
#include <cstring>

#include "telemanip/common/config_error.hpp"
#include "telemanip/protocol/codec.hpp"
#include "telemanip/protocol/session_cipher.hpp"

namespace telemanip::protocol {
namespace {
void ensure_sodium() {
  if (sodium_init() < 0) throw ConfigError("libsodium failed to initialise");
}
}  // namespace

static_assert(crypto_kdf_KEYBYTES == kKeySize);
static_assert(crypto_aead_chacha20poly1305_ietf_KEYBYTES == kKeySize);

std::optional<Key> load_key_file(const std::string& path) {
  ensure_sodium();
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw ConfigError("key file '" + path + "': " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw ConfigError("key file '" + path + "' is not a regular file");
  }
  if ((st.st_mode & 077) != 0) {
    ::close(fd);
    throw ConfigError(fmt::format("key file '{}' is accessible by group or others (mode {:04o}): chmod 600 it", path,
                                  st.st_mode & 07777));
  }
  // 64 hex characters and an optional newline; anything more is refused (a key file that
  // holds something else is not what the user thinks it is).
  std::array<char, 2 * kKeySize + 4> text{};
  const ssize_t n = ::read(fd, text.data(), text.size());
  ::close(fd);
  std::size_t len = n > 0 ? static_cast<std::size_t>(n) : 0;
  if (len > 0 && text[len - 1] == '\n') --len;
  if (len > 0 && text[len - 1] == '\r') --len;
  std::optional<Key> key(std::in_place);  // the one copy: returned without a move (NRVO)
  std::size_t bin_len = 0;
  const bool ok = len == 2 * kKeySize &&
                  sodium_hex2bin(key->data(), key->size(), text.data(), len, nullptr, &bin_len, nullptr) == 0 &&
                  bin_len == kKeySize;
  sodium_memzero(text.data(), text.size());
  if (!ok) {
    wipe_key(key);
    throw ConfigError("key file '" + path +
                      "' must hold exactly 64 hex characters and a newline (make one with --keygen)");
  }
  return key;
}

void wipe_key(std::optional<Key>& key) {
  if (key) sodium_memzero(key->data(), key->size());
  key.reset();
}

void wipe_bytes(std::span<std::uint8_t> bytes) {
  sodium_memzero(bytes.data(), bytes.size());
}

void write_new_key_file(const std::string& path) {
  ensure_sodium();
  Key key{};
  randombytes_buf(key.data(), key.size());
  std::array<char, 2 * kKeySize + 2> hex{};
  sodium_bin2hex(hex.data(), hex.size(), key.data(), key.size());
  sodium_memzero(key.data(), key.size());
  hex[2 * kKeySize] = '\n';
  // Atomic: the key is written and synced under a temporary name (mode 0600 from mkstemp),
  // then linked to its name, which fails if that exists. An interrupted --keygen leaves at
  // most a temporary file, never a partial key under the real name.
  std::string tmp = path + ".tmpXXXXXX";
  const int fd = ::mkstemp(tmp.data());
  if (fd < 0) {
    sodium_memzero(hex.data(), hex.size());
    throw ConfigError("cannot create key file '" + path + "': " + std::strerror(errno));
  }
  const std::size_t size = 2 * kKeySize + 1;
  const bool written =
      ::fchmod(fd, 0600) == 0 && ::write(fd, hex.data(), size) == static_cast<ssize_t>(size) && ::fsync(fd) == 0;
  ::close(fd);
  sodium_memzero(hex.data(), hex.size());
  const int link_rc = written ? ::link(tmp.c_str(), path.c_str()) : -1;
  const int link_errno = errno;
  ::unlink(tmp.c_str());
  if (!written) throw ConfigError("cannot write key file '" + path + "'");
  if (link_rc != 0) throw ConfigError("cannot create key file '" + path + "': " + std::strerror(link_errno));
}

std::uint64_t random_session_id() {
  ensure_sodium();
  std::uint64_t id = 0;
  while (id == 0) randombytes_buf(&id, sizeof id);
  return id;
}

namespace {
constexpr char kHandshakeContext[crypto_kdf_CONTEXTBYTES + 1] = "TMhshake";
constexpr char kSessionContext[crypto_kdf_CONTEXTBYTES + 1] = "TMsessn5";
constexpr std::uint64_t kSubkeyInitiatorToResponder = 1;
constexpr std::uint64_t kSubkeyResponderToInitiator = 2;
constexpr std::uint64_t kSubkeySessionId = 3;
}  // namespace

Authenticator::Authenticator(std::optional<Key> key) : psk_(key) {
  ensure_sodium();
  wipe_key(key);
  if (psk_)
    crypto_kdf_derive_from_key(handshake_key_.data(), handshake_key_.size(), 1, kHandshakeContext, psk_->data());
}

Authenticator::~Authenticator() {
  wipe_key(psk_);
  sodium_memzero(handshake_key_.data(), handshake_key_.size());
}

void Authenticator::handshake_mac(std::span<const std::uint8_t> message,
                                  std::span<std::uint8_t, kHandshakeMacSize> mac) const {
  crypto_generichash(mac.data(), mac.size(), message.data(), message.size(), handshake_key_.data(),
                     handshake_key_.size());
}

bool Authenticator::verify_handshake_mac(std::span<const std::uint8_t> d) const {
  if (!psk_ || d.size() < kHandshakeMacSize) return false;
  std::array<std::uint8_t, kHandshakeMacSize> expected{};
  handshake_mac(d.first(d.size() - kHandshakeMacSize), expected);
  return sodium_memcmp(expected.data(), d.data() + d.size() - kHandshakeMacSize, kHandshakeMacSize) == 0;
}

void Authenticator::derive_session(std::span<const std::uint8_t, 32> shared_secret,
                                   std::span<const std::uint8_t, kHashSize> transcript,
                                   std::span<const std::uint8_t, 32> initiator,
                                   std::span<const std::uint8_t, 32> responder, SessionKeys& out) const {
  // master = BLAKE2b-256(key = PSK, shared secret || transcript || initiator || responder):
  // needs both the PSK and the ephemerals' secret, so a PSK stolen later opens no recorded
  // session (forward secrecy); the identities bind the keys to the two stations named.
  Key master{};
  crypto_generichash_state st;
  crypto_generichash_init(&st, psk_->data(), psk_->size(), master.size());
  crypto_generichash_update(&st, shared_secret.data(), shared_secret.size());
  crypto_generichash_update(&st, transcript.data(), transcript.size());
  crypto_generichash_update(&st, initiator.data(), initiator.size());
  crypto_generichash_update(&st, responder.data(), responder.size());
  crypto_generichash_final(&st, master.data(), master.size());
  sodium_memzero(&st, sizeof st);
  crypto_kdf_derive_from_key(out.initiator_to_responder.data(), kKeySize, kSubkeyInitiatorToResponder, kSessionContext,
                             master.data());
  crypto_kdf_derive_from_key(out.responder_to_initiator.data(), kKeySize, kSubkeyResponderToInitiator, kSessionContext,
                             master.data());
  std::array<std::uint8_t, crypto_kdf_BYTES_MIN> id_bytes{};
  crypto_kdf_derive_from_key(id_bytes.data(), id_bytes.size(), kSubkeySessionId, kSessionContext, master.data());
  sodium_memzero(master.data(), master.size());
  std::uint64_t id = 0;
  for (int i = 7; i >= 0; --i) id = (id << 8) | id_bytes[static_cast<std::size_t>(i)];
  out.id = id == 0 ? 1 : id;  // 0 means "no session" everywhere
}

}  // namespace telemanip::protocol
