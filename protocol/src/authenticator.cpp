#include "telemanip/protocol/authenticator.hpp"

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fmt/format.h>

#include "telemanip/common/config_error.hpp"
#include "telemanip/protocol/codec.hpp"

namespace telemanip::protocol {
namespace {
void ensure_sodium() {
  if (sodium_init() < 0) throw ConfigError("libsodium failed to initialise");
}
}  // namespace

static_assert(crypto_auth_BYTES == kMacSize);
static_assert(crypto_auth_KEYBYTES == kKeySize);

Key load_key_file(const std::string& path) {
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
  Key key{};
  std::size_t bin_len = 0;
  const bool ok = len == 2 * kKeySize &&
                  sodium_hex2bin(key.data(), key.size(), text.data(), len, nullptr, &bin_len, nullptr) == 0 &&
                  bin_len == kKeySize;
  sodium_memzero(text.data(), text.size());
  if (!ok) {
    sodium_memzero(key.data(), key.size());
    throw ConfigError("key file '" + path + "' must hold exactly 64 hex characters and a newline (make one with --keygen)");
  }
  return key;
}

void wipe_key(std::optional<Key>& key) {
  if (key) sodium_memzero(key->data(), key->size());
  key.reset();
}

void write_new_key_file(const std::string& path) {
  ensure_sodium();
  Key key{};
  crypto_auth_keygen(key.data());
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
  const bool written = ::fchmod(fd, 0600) == 0 && ::write(fd, hex.data(), size) == static_cast<ssize_t>(size) &&
                       ::fsync(fd) == 0;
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

Authenticator::Authenticator(std::optional<Key> key) : key_(key) {
  ensure_sodium();
  wipe_key(key);
}

Authenticator::~Authenticator() { wipe_key(key_); }

void Authenticator::seal(std::span<std::uint8_t> d) const {
  std::uint8_t* mac = d.data() + d.size() - kMacSize;
  if (!key_) {
    std::memset(mac, 0, kMacSize);
    return;
  }
  crypto_auth(mac, d.data(), d.size() - kMacSize, key_->data());
}

bool Authenticator::verify(std::span<const std::uint8_t> d) const {
  if (!key_) return true;
  if (d.size() < kMacSize) return false;
  return crypto_auth_verify(d.data() + d.size() - kMacSize, d.data(), d.size() - kMacSize,
                            key_->data()) == 0;
}

}  // namespace telemanip::protocol
