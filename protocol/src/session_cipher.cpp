#include "telemanip/protocol/session_cipher.hpp"

#include <sodium.h>

#include <cstring>

#include "telemanip/protocol/byte_io.hpp"

namespace telemanip::protocol {

static_assert(crypto_aead_chacha20poly1305_ietf_ABYTES == kTagSize);
static_assert(crypto_aead_chacha20poly1305_ietf_NPUBBYTES == 12);

namespace {
using Nonce = std::array<std::uint8_t, crypto_aead_chacha20poly1305_ietf_NPUBBYTES>;

// 4 zero bytes || the header's sequence field (offset 12, already u64 LE on the wire).
Nonce nonce_of(std::span<const std::uint8_t> datagram) {
  Nonce n{};
  std::memcpy(n.data() + 4, datagram.data() + 12, 8);
  return n;
}
}  // namespace

void SessionKeys::wipe() {
  sodium_memzero(initiator_to_responder.data(), initiator_to_responder.size());
  sodium_memzero(responder_to_initiator.data(), responder_to_initiator.size());
  id = 0;
}

void SessionCipher::assign(SessionKeys& keys, Role role) {
  id_ = keys.id;
  sealed_ = 0;
  const bool initiator = role == Role::kInitiator;
  send_key_ = initiator ? keys.initiator_to_responder : keys.responder_to_initiator;
  receive_key_ = initiator ? keys.responder_to_initiator : keys.initiator_to_responder;
  keys.wipe();
}

void SessionCipher::take(SessionCipher& other) {
  id_ = other.id_;
  sealed_ = other.sealed_;
  send_key_ = other.send_key_;
  receive_key_ = other.receive_key_;
  other.clear();
}

void SessionCipher::clear() {
  sodium_memzero(send_key_.data(), send_key_.size());
  sodium_memzero(receive_key_.data(), receive_key_.size());
  id_ = 0;
  sealed_ = 0;
}

void SessionCipher::seal(std::span<std::uint8_t> d) const {
  ++sealed_;
  const Nonce nonce = nonce_of(d);
  std::uint8_t* payload = d.data() + kHeaderSize;
  const std::size_t payload_size = d.size() - kHeaderSize - kTagSize;
  crypto_aead_chacha20poly1305_ietf_encrypt_detached(payload, payload + payload_size, nullptr, payload, payload_size,
                                                     d.data(), kHeaderSize, nullptr, nonce.data(), send_key_.data());
}

bool SessionCipher::open(std::span<const std::uint8_t> d, std::span<std::uint8_t> plain) const {
  if (d.size() < kHeaderSize + kTagSize || plain.size() < d.size()) return false;
  const Nonce nonce = nonce_of(d);
  const std::size_t payload_size = d.size() - kHeaderSize - kTagSize;
  if (crypto_aead_chacha20poly1305_ietf_decrypt_detached(plain.data() + kHeaderSize, nullptr, d.data() + kHeaderSize,
                                                         payload_size, d.data() + kHeaderSize + payload_size, d.data(),
                                                         kHeaderSize, nonce.data(), receive_key_.data()) != 0) {
    return false;
  }
  std::memcpy(plain.data(), d.data(), kHeaderSize);
  std::memset(plain.data() + kHeaderSize + payload_size, 0, kTagSize);
  return true;
}

void seal_insecure(std::span<std::uint8_t> d) {
  std::memset(d.data() + d.size() - kTagSize, 0, kTagSize);
}

}  // namespace telemanip::protocol
