// The v5 wire format pinned byte for byte: a handshake with fixed secrets, the session keys it
// derives, and a command and a feedback sealed under them. The expected bytes live in
// wire_v5_vectors.txt, which tests/protocol/check_wire_vectors.py recomputes with an
// independent implementation (Python: hashlib BLAKE2b, python3-cryptography X25519 and
// ChaCha20-Poly1305), so the format is what the documentation says, not what this code does.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>

#include "telemanip/protocol/handshake.hpp"
#include "telemanip/protocol/message_sender.hpp"
#include "test_util.hpp"

using namespace telemanip::protocol;

namespace {
template <std::size_t N>
std::array<std::uint8_t, N> counting_from(std::uint8_t first) {
  std::array<std::uint8_t, N> a{};
  for (std::size_t i = 0; i < N; ++i) a[i] = static_cast<std::uint8_t>(first + i);
  return a;
}

std::map<std::string, std::string> load_vectors() {
  std::map<std::string, std::string> v;
  std::ifstream in(WIRE_VECTORS_FILE);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string name, eq, hex;
    ls >> name >> eq >> hex;
    v[name] = hex;
  }
  return v;
}

struct Computed {
  std::map<std::string, std::string> values;
};

Computed compute() {
  Computed c;
  Authenticator auth(counting_from<kKeySize>(0x00));  // PSK 00 01 .. 1f
  const SecretKey ei = counting_from<kSecretKeySize>(0x20);
  const SecretKey er = counting_from<kSecretKeySize>(0x60);
  constexpr std::uint64_t kRekeys = 0x1122334455667788;
  const Identity local = identity_from_name("local", "test"), remote = identity_from_name("remote", "test");
  Hello h{
      counting_from<kHandshakeNonceSize>(0x40), public_key_of(ei), 1'700'000'000'123'456'789, kRekeys, local, remote,
      counting_from<kCookieSize>(0xc0)};
  const HelloBytes hello = build_hello(auth, h);
  Welcome w{counting_from<kHandshakeNonceSize>(0x80), public_key_of(er), hash_of(hello), kRekeys};
  const WelcomeBytes welcome = build_welcome(auth, w);
  SessionKeys ki, kr;
  EXPECT_TRUE(derive_session_keys(auth, ei, w.ephemeral, hello, welcome, local, remote, ki));
  EXPECT_TRUE(derive_session_keys(auth, er, h.ephemeral, hello, welcome, local, remote, kr));
  // Another pair's identities under the same PSK and transcript give other keys.
  SessionKeys other;
  EXPECT_TRUE(
      derive_session_keys(auth, ei, w.ephemeral, hello, welcome, local, identity_from_name("remote-b", "test"), other));
  EXPECT_NE(other.initiator_to_responder, ki.initiator_to_responder);
  EXPECT_EQ(ki.id, kr.id);
  EXPECT_EQ(ki.initiator_to_responder, kr.initiator_to_responder);
  EXPECT_EQ(ki.responder_to_initiator, kr.responder_to_initiator);
  c.values["hello"] = hexify(hello);
  c.values["welcome"] = hexify(welcome);
  c.values["key_initiator_to_responder"] = hexify(ki.initiator_to_responder);
  c.values["key_responder_to_initiator"] = hexify(ki.responder_to_initiator);
  c.values["session_id"] = std::to_string(ki.id);
  c.values["retry"] = hexify(build_retry(auth, Retry{ki.id, counting_from<kCookieSize>(0xa0)}));
  c.values["cookie"] = hexify(build_cookie(auth, CookieReply{hash_of(hello), counting_from<kCookieSize>(0xd0)}));

  SessionCipher initiator, responder;
  initiator.assign(ki, Role::kInitiator);
  responder.assign(kr, Role::kResponder);
  CommandMsg cmd;
  cmd.header = {initiator.id(), 3, 1000};
  cmd.gamma_l_rad = 0.5;
  cmd.q_l_rad = 1.0;
  cmd.port_value = 0.25;
  cmd.port = PortKind::kEnergy;
  cmd.flags = kCommandFlagDeviceFault;
  DatagramBuffer buf{};
  std::size_t n = encode(cmd, buf);
  initiator.seal(std::span(buf.data(), n));
  c.values["command_sealed"] = hexify(std::span(buf.data(), n));
  FeedbackMsg fb;
  fb.header = {responder.id(), 0x0a0b, 2'000'000'000};
  fb.gamma_r_rad = -0.5;
  fb.b = 1;
  fb.grasp_state = GraspState::kHolding;
  fb.f_k_n = 5.0;
  fb.d_k_mm = 40.0;
  fb.echo_sequence = 3;
  fb.port_value = -1.5;
  n = encode(fb, buf);
  responder.seal(std::span(buf.data(), n));
  c.values["feedback_sealed"] = hexify(std::span(buf.data(), n));
  return c;
}
}  // namespace

TEST(WireVectors, HandshakeKeysAndSealedDatagramsMatchTheIndependentImplementation) {
  const auto expected = load_vectors();
  const auto computed = compute();
  for (const auto& [name, value] : computed.values) {
    const auto it = expected.find(name);
    if (it == expected.end()) {
      ADD_FAILURE() << "missing in the vectors file:\n" << name << " = " << value;
      continue;
    }
    EXPECT_EQ(value, it->second) << name;
  }
}

TEST(WireVectors, TheSealedVectorsOpen) {
  // The same keys open what they sealed, and a flipped bit anywhere does not.
  Authenticator auth(counting_from<kKeySize>(0x00));
  const auto v = load_vectors();
  ASSERT_TRUE(v.count("command_sealed"));
  const auto bytes = unhexify(v.at("command_sealed"));
  SessionKeys k;
  const SecretKey er = counting_from<kSecretKeySize>(0x60);
  const auto hello = unhexify(v.at("hello")), welcome = unhexify(v.at("welcome"));
  PublicKey ei_pub{};
  std::copy_n(hello.begin() + 20, kPublicKeySize, ei_pub.begin());
  ASSERT_TRUE(derive_session_keys(auth, er, ei_pub, hello, welcome, identity_from_name("local", "test"),
                                  identity_from_name("remote", "test"), k));
  SessionCipher responder;
  responder.assign(k, Role::kResponder);
  DatagramBuffer plain{};
  EXPECT_TRUE(responder.open(bytes, plain));
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    auto flipped = bytes;
    flipped[i] ^= 0x80;
    EXPECT_FALSE(responder.open(flipped, plain)) << "byte " << i;
  }
}
