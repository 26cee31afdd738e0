#include "telemanip/protocol/authenticator.hpp"

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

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
  std::ifstream f(path);
  if (!f) throw ConfigError("key file '" + path + "': " + std::strerror(errno));
  std::string hex;
  f >> hex;
  Key key{};
  std::size_t bin_len = 0;
  if (hex.size() != 2 * kKeySize ||
      sodium_hex2bin(key.data(), key.size(), hex.data(), hex.size(), nullptr, &bin_len, nullptr) !=
          0 ||
      bin_len != kKeySize) {
    throw ConfigError("key file '" + path + "' must hold 64 hex characters (make one with --keygen)");
  }
  return key;
}

void write_new_key_file(const std::string& path) {
  ensure_sodium();
  Key key{};
  crypto_auth_keygen(key.data());
  std::array<char, 2 * kKeySize + 1> hex{};
  sodium_bin2hex(hex.data(), hex.size(), key.data(), key.size());
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0) throw ConfigError("cannot create key file '" + path + "': " + std::strerror(errno));
  std::string text(hex.data(), 2 * kKeySize);
  text += '\n';
  const bool ok = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  ::fchmod(fd, 0600);
  ::close(fd);
  sodium_memzero(key.data(), key.size());
  if (!ok) throw ConfigError("cannot write key file '" + path + "'");
}

std::uint64_t random_session_id() {
  ensure_sodium();
  std::uint64_t id = 0;
  while (id == 0) randombytes_buf(&id, sizeof id);
  return id;
}

Authenticator::Authenticator(std::optional<Key> key) : key_(key) { ensure_sodium(); }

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
