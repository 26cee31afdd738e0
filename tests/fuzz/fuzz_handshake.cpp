// libFuzzer target: the handshake messages. The input is either taken whole as a datagram
// offered to a responder and to an initiator with two HELLOs outstanding, or (first byte odd)
// read as mutations of genuine HELLO, WELCOME, RETRY and COOKIE messages: bytes changed,
// truncated, extended. Findings: a crash or sanitizer report; a message that differs from every
// genuine one and is accepted (or answered with a COOKIE); an accepted WELCOME that does not
// give both sides the same session.
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "telemanip/protocol/secure_channel.hpp"

using namespace telemanip::protocol;

namespace {
Key key_of(std::uint8_t seed) {
  Key k{};
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(i * 5 + seed);
  return k;
}
const Authenticator psk{key_of(3)};

std::uint64_t g_rng = 1;
void fake_random(void* out, std::size_t n) {
  auto* p = static_cast<std::uint8_t*>(out);
  for (std::size_t i = 0; i < n; ++i) {
    g_rng = g_rng * 6364136223846793005ull + 1442695040888963407ull;
    p[i] = static_cast<std::uint8_t>(g_rng >> 56);
  }
}
std::int64_t g_wall = 0;
std::int64_t fake_wall() {
  return ++g_wall;
}

HandshakeConfig config() {
  HandshakeConfig c;
  c.random_bytes = &fake_random;
  c.wall_clock_ns = &fake_wall;
  c.hello_retry_ns = 1;
  return c;
}
PeerAddress from_address() {
  PeerAddress a;
  a.bytes[0] = 2;
  a.bytes[1] = 9;
  a.size = 16;
  return a;
}
const PeerAddress kFrom = from_address();
using Bytes = std::vector<std::uint8_t>;
Bytes copy(std::span<const std::uint8_t> s) {
  return {s.begin(), s.end()};
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  g_rng = 7;
  g_wall = 1'000;
  SecureChannel initiator(psk, Role::kInitiator, config()), responder(psk, Role::kResponder, config());
  std::span<const std::uint8_t> reply, none;
  const Bytes hello0 = copy(initiator.poll(0));  // no cookie yet: answered with a COOKIE
  if (responder.on_handshake(hello0, kFrom, 0, reply) != DecodeStatus::kCookieRequired) std::abort();
  const Bytes cookie = copy(reply);
  if (initiator.on_handshake(cookie, kFrom, 0, none) != DecodeStatus::kOk) std::abort();
  const Bytes hello1 = copy(initiator.poll(0));
  const Bytes hello2 = copy(initiator.poll(10));  // two outstanding
  if (responder.on_handshake(hello1, kFrom, 0, reply) != DecodeStatus::kOk) std::abort();
  const Bytes welcome = copy(reply);
  Retry r;
  r.session_id = 42;
  const RetryBytes retry = build_retry(psk, r);
  const std::vector<Bytes> genuine = {hello0, hello1, hello2, welcome, Bytes(retry.begin(), retry.end()), cookie};

  Bytes d;
  if (size > 0 && (data[0] & 1)) {  // mutate a genuine message
    const std::size_t which = size > 1 ? data[1] % genuine.size() : 0;
    d = genuine[which];
    for (std::size_t i = 2; i + 1 < size; i += 2) {
      const std::uint8_t op = data[i], arg = data[i + 1];
      if (op < 200) {
        if (!d.empty()) d[op % d.size()] ^= arg;
      } else if (op < 230) {
        d.resize(d.size() > arg ? d.size() - arg % 8 : 0);
      } else {
        d.push_back(arg);
      }
    }
  } else {
    d.assign(data, data + size);
  }
  bool is_genuine = false;
  for (const auto& g : genuine) is_genuine |= g == d;

  const auto at_responder = responder.on_handshake(d, kFrom, 100, reply);
  if ((at_responder == DecodeStatus::kOk || at_responder == DecodeStatus::kCookieRequired) && !is_genuine) std::abort();
  const auto at_initiator = initiator.on_handshake(d, kFrom, 100, reply);
  if (at_initiator == DecodeStatus::kOk) {
    if (!is_genuine) std::abort();
    // A WELCOME was taken: both sides must now hold the same session.
    if (d == welcome && responder.find(initiator.live().id()) == SecureChannel::Slot::kNone) std::abort();
  }
  return 0;
}
