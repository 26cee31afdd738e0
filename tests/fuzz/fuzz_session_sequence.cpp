// libFuzzer target: the session state machines of both ends, fed SEQUENCES. An initiator and
// a responder channel (with their receivers) live for the whole input, which is read as a
// program of operations: commands and feedback under the live session, handshakes (delivered,
// lost, or held back and delivered later, with their cookie rounds), a second initiator that
// handshakes in between from another address (a restarted operator station), replays,
// reorders and bit-flips of anything sent so far, forgeries under another PSK, junk, and jumps
// of the clock of up to 5 s (rate limits, re-key on silence and after 2 s, sessions ending at
// 3 s and retired after 1.5 s of silence, cookie secrets renewed every 2 s, late delivery
// past the 0.65 s delay bound). Randomness and the wall clock are deterministic per input.
// Findings: a crash or sanitizer report, or a broken invariant:
//   - an accepted message has a non-finite field;
//   - a byte-identical data datagram is accepted twice;
//   - within a session, an accepted sequence is not above the last accepted one;
//   - a session the responder replaced is accepted again;
//   - a forgery (other PSK) or a bit-flipped datagram is accepted;
//   - an accepted data datagram was delayed past the bound beyond any session's first delay;
//   - the counters do not add up (datagrams = accepted + rejected).
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <set>
#include <vector>

#include <sodium.h>

#include "telemanip/protocol/message_receiver.hpp"
#include "telemanip/protocol/message_sender.hpp"

using namespace telemanip::protocol;

namespace {
Key key_of(std::uint8_t seed) {
  Key k{};
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(i * 7 + seed);
  return k;
}
const Authenticator right{key_of(1)};
const Authenticator wrong{key_of(2)};

// The fake generator restarts from the same seed for every input of one process (programs
// replay exactly within a run), but the seed itself is drawn once per process: keys are never
// the same across processes, so no input - a saved crash or corpus file - can carry a datagram
// that is genuine under the keys it will meet.
const std::uint64_t kProcessSeed = [] {
  std::uint64_t seed = 0;
  randombytes_buf(&seed, sizeof seed);
  return seed | 1;
}();
std::uint64_t g_rng = 1;
void fake_random(void* out, std::size_t n) {
  auto* p = static_cast<std::uint8_t*>(out);
  for (std::size_t i = 0; i < n; ++i) {
    g_rng ^= g_rng << 13;
    g_rng ^= g_rng >> 7;
    g_rng ^= g_rng << 17;
    p[i] = static_cast<std::uint8_t>(g_rng);
  }
}
std::int64_t g_wall = 0;
std::int64_t fake_wall() {
  return g_wall;
}

HandshakeConfig config() {
  HandshakeConfig c;
  c.random_bytes = &fake_random;
  c.wall_clock_ns = &fake_wall;
  // Short enough that the clock jumps (op 9, up to 510 ms) reach resends and re-keys; long
  // enough that X25519 (4 per handshake) does not dominate the execution rate.
  c.hello_retry_ns = 150'000'000;
  c.rekey_after_silence_ns = 400'000'000;
  c.rekey_after_ns = 2'000'000'000;
  c.reject_after_ns = 3'000'000'000;
  c.retire_after_silence_ns = 1'500'000'000;
  c.cookie_rotation_ns = 2'000'000'000;
  return c;
}
constexpr double kDelayBoundS = 0.65;
constexpr std::int64_t kDelayBoundNs = 650'000'000;

PeerAddress address_of(std::uint8_t n) {
  PeerAddress a;
  a.bytes[0] = 2;
  a.bytes[1] = n;
  a.size = 16;
  return a;
}
const PeerAddress kLocalAddress = address_of(1), kSecondAddress = address_of(2), kForgerAddress = address_of(3);

// Reads the input front to back; past its end every read gives zeros.
struct Reader {
  const std::uint8_t* p;
  std::size_t n;
  bool done() const { return n == 0; }
  std::uint8_t u8() {
    if (n == 0) return 0;
    --n;
    return *p++;
  }
  std::uint64_t u64() {
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(u8()) << (8 * i);
    return v;
  }
};

using Bytes = std::vector<std::uint8_t>;
Bytes copy(std::span<const std::uint8_t> s) {
  return {s.begin(), s.end()};
}

// Datagrams are remembered by two 64-bit digests, never by their bytes: comparing stored
// datagrams with memcmp would let libFuzzer's comparison tracing copy genuine datagrams (with
// their tags) into its dictionary. Keys here are deterministic per input, so such a copy of a
// datagram from an earlier execution is genuine under this execution's keys too, and it would
// be reported as a forgery that passed - a false finding no attacker without the keys has.
struct DatagramSet {
  std::set<std::pair<std::uint64_t, std::uint64_t>> digests;
  static std::pair<std::uint64_t, std::uint64_t> digest(const Bytes& d) {
    std::uint64_t a = 0xcbf29ce484222325ull, b = 0x84222325cbf29ce4ull ^ d.size();
    for (std::uint8_t x : d) {
      a = (a ^ x) * 0x100000001b3ull;
      b = (b + x + 1) * 0x9e3779b97f4a7c15ull;
      b ^= b >> 29;
    }
    return {a, b};
  }
  bool insert(const Bytes& d) { return digests.insert(digest(d)).second; }
  bool contains(const Bytes& d) const { return digests.count(digest(d)) != 0; }
};

// TM_FUZZ_TRACE=1 prints every operation, so a finding can be read step by step.
const bool g_trace = std::getenv("TM_FUZZ_TRACE") != nullptr;
void trace(const char* what, const Bytes& d, int status = -1) {
  if (!g_trace) return;
  std::fprintf(stderr, "%-22s len %3zu type %d", what, d.size(), d.size() > 3 ? d[3] : -1);
  if (d.size() >= 20) {
    std::uint64_t id = 0, seq = 0;
    for (int i = 11; i >= 4; --i) id = (id << 8) | d[static_cast<std::size_t>(i)];
    for (int i = 19; i >= 12; --i) seq = (seq << 8) | d[static_cast<std::size_t>(i)];
    std::fprintf(stderr, " session %016llx seq %llu", static_cast<unsigned long long>(id),
                 static_cast<unsigned long long>(seq));
  }
  if (status >= 0) std::fprintf(stderr, " -> %s", to_string(static_cast<DecodeStatus>(status)));
  std::fprintf(stderr, "\n");
}
[[noreturn]] void fail(const char* why) {
  std::fprintf(stderr, "INVARIANT BROKEN: %s\n", why);
  std::abort();
}

// One end: a channel and the receiver of what the other end sends.
template <typename RxMsg>
struct End {
  End(const Authenticator& a, Role role) : channel(a, role, config()), rx(channel), tx(channel, 0) {
    rx.set_delay_bound(kDelayBoundS);
  }
  SecureChannel channel;
  MessageReceiver<RxMsg> rx;
  MessageSender tx;
  std::uint64_t handshake_datagrams = 0, handshake_rejected = 0;
  DatagramSet accepted_bytes;
  std::map<std::uint64_t, std::uint64_t> last_seq;
  std::set<std::uint64_t> superseded;
  std::uint64_t stream = 0;
  std::set<std::uint64_t> sessions_seen;
  std::int64_t largest_first_delay_ns = 0;  // over every session's first accepted datagram

  // Delivers d from `from`; returns what the end answers (WELCOME, RETRY, COOKIE) or nothing;
  // aborts on a broken invariant.
  Bytes deliver(const Bytes& d, std::int64_t now_ns, bool must_reject, const PeerAddress& from) {
    if (d.size() >= 4 && d[0] == kMagic0 && d[1] == kMagic1 &&
        (d[3] == kTypeHello || d[3] == kTypeWelcome || d[3] == kTypeRetry || d[3] == kTypeCookie)) {
      std::span<const std::uint8_t> reply;
      const auto s = channel.on_handshake(d, from, now_ns, reply);
      trace("  handshake delivered", d, static_cast<int>(s));
      const bool taken = s == DecodeStatus::kOk || s == DecodeStatus::kCookieRequired;
      if (taken && must_reject) fail("a forged or flipped handshake message was accepted");
      ++handshake_datagrams;
      handshake_rejected += !taken;
      return copy(reply);
    }
    const auto before = rx.counters().accepted;
    const auto s = rx.on_datagram(d, now_ns);
    trace("  data delivered", d, static_cast<int>(s));
    if (s != DecodeStatus::kOk) {
      if (rx.counters().accepted != before) fail("a rejected datagram was counted as accepted");
      if (s == DecodeStatus::kUnknownSession)
        return copy(channel.on_unknown_session(rx.last_unknown_session(), from, now_ns));
      return {};
    }
    if (must_reject) fail("a forged or flipped data datagram was accepted");
    const auto& m = rx.newest();
    if constexpr (std::is_same_v<RxMsg, CommandMsg>) {
      if (!std::isfinite(m.gamma_l_rad) || !std::isfinite(m.q_l_rad)) std::abort();
    } else {
      if (!std::isfinite(m.gamma_r_rad) || !std::isfinite(m.f_k_n) || m.b > 1) std::abort();
    }
    if (!accepted_bytes.insert(d)) fail("a datagram was accepted twice");
    const std::uint64_t id = m.header.session_id;
    if (superseded.count(id)) fail("a replaced session was accepted again");
    if (auto it = last_seq.find(id); it != last_seq.end() && m.header.sequence <= it->second) {
      fail("a sequence not above the last accepted one of its session was accepted");
    }
    last_seq[id] = m.header.sequence;
    // The send clock is this process's too: the delay is exact. The floor is at most the first
    // accepted delay of some session, so nothing accepted is later than the bound past that
    // (plus the floor's drift allowance over the run, 200 ppm of at most 256 x 5 s).
    const std::int64_t delay = now_ns - m.header.send_time_ns;
    if (sessions_seen.insert(id).second) largest_first_delay_ns = std::max(largest_first_delay_ns, delay);
    if (delay > kDelayBoundNs + largest_first_delay_ns + 300'000'000)
      fail("a datagram past the delay bound was accepted");
    if (stream != 0 && id != stream) superseded.insert(stream);
    stream = id;
    return {};
  }
  void check_counters() const {
    const auto& c = rx.counters();
    // Handshake datagrams are counted by the link, not here: only data datagrams in c.
    if (c.datagrams != c.accepted + c.rejected_total()) fail("the counters do not add up");
  }
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  g_rng = kProcessSeed;
  g_wall = 1'700'000'000'000'000'000;
  Reader in{data, size};
  End<FeedbackMsg> local(right, Role::kInitiator);
  End<CommandMsg> remote(right, Role::kResponder);
  SecureChannel second_local(right, Role::kInitiator, config());  // a restarted operator station
  MessageSender second_tx(second_local, 0);
  SecureChannel forger(wrong, Role::kInitiator, config());
  std::int64_t now_ns = 1'000'000'000;
  std::vector<Bytes> to_remote, to_local;  // everything sent, for replays
  DatagramSet genuine;
  std::vector<std::pair<bool, Bytes>> held;  // (to remote?, datagram) held back
  auto send_to_remote = [&](const Bytes& d, bool must_reject) {
    if (d.empty()) return;
    to_remote.push_back(d);
    const Bytes reply = remote.deliver(d, now_ns, must_reject, kLocalAddress);
    if (!reply.empty()) {
      genuine.insert(reply);
      to_local.push_back(reply);
      held.emplace_back(false, reply);  // answers travel too: delivered by a later op
    }
  };
  auto send_to_local = [&](const Bytes& d, bool must_reject) {
    if (d.empty()) return;
    to_local.push_back(d);
    local.deliver(d, now_ns, must_reject, kLocalAddress);
  };
  for (int op_count = 0; !in.done() && op_count < 256; ++op_count) {
    now_ns += 1'000'000;
    g_wall += static_cast<std::int64_t>(in.u8()) * 1000;
    const int op = in.u8() % 10;
    if (g_trace) {
      static const char* const kNames[] = {"command", "feedback",  "initiator tick",   "deliver held",
                                           "replay",  "bit-flip",  "second initiator", "forgeries",
                                           "junk",    "clock jump"};
      std::fprintf(stderr, "op %s (t = %lld ms)\n", kNames[op], static_cast<long long>(now_ns / 1'000'000));
    }
    switch (op) {
      case 0: {  // a command with fuzzed values
        CommandMsg m;
        const std::uint64_t bits = in.u64();
        std::memcpy(&m.gamma_l_rad, &bits, sizeof bits);
        const Bytes d = copy(local.tx.seal(m, now_ns));
        genuine.insert(d);
        send_to_remote(d, false);
        break;
      }
      case 1: {  // feedback
        FeedbackMsg f;
        f.b = in.u8() & 1;
        const Bytes d = copy(remote.tx.seal(f, now_ns));
        genuine.insert(d);
        send_to_local(d, false);
        break;
      }
      case 2: {  // the initiator's tick: maybe a HELLO, delivered now or held back
        local.channel.tick(now_ns);
        remote.channel.tick(now_ns);
        const Bytes hello = copy(local.channel.poll(now_ns));
        if (hello.empty()) break;
        genuine.insert(hello);
        if (in.u8() & 1) {
          held.emplace_back(true, hello);
        } else {
          send_to_remote(hello, false);
        }
        break;
      }
      case 3: {  // deliver (or drop) something held back
        if (held.empty()) break;
        const std::size_t k = in.u8() % held.size();
        auto [to_r, d] = held[k];
        held.erase(held.begin() + static_cast<std::ptrdiff_t>(k));
        if (in.u8() % 4 == 0) break;  // lost
        if (to_r) {
          send_to_remote(d, false);
        } else {
          send_to_local(d, false);
        }
        break;
      }
      case 4: {  // replay anything sent so far, to its receiver
        const bool to_r = in.u8() & 1;
        auto& hist = to_r ? to_remote : to_local;
        if (hist.empty()) break;
        const Bytes d = hist[in.u8() % hist.size()];
        if (to_r) {
          send_to_remote(d, false);
        } else {
          send_to_local(d, false);
        }
        break;
      }
      case 5: {  // bit-flip anything sent so far
        const bool to_r = in.u8() & 1;
        auto& hist = to_r ? to_remote : to_local;
        if (hist.empty()) break;
        Bytes d = hist[in.u8() % hist.size()];
        if (d.empty()) break;
        const std::size_t at = in.u8() % d.size();
        const auto bit = static_cast<std::uint8_t>(1u << (in.u8() % 8));
        d[at] ^= bit;
        if (g_trace) std::fprintf(stderr, "  flip byte %zu bit 0x%02x\n", at, bit);
        const bool must_reject = !genuine.contains(d);
        if (to_r) {
          send_to_remote(d, must_reject);
        } else {
          send_to_local(d, must_reject);
        }
        break;
      }
      case 6: {  // the restarted operator station: handshake, then commands
        second_local.tick(now_ns);
        const Bytes hello = copy(second_local.poll(now_ns));
        if (!hello.empty()) {
          genuine.insert(hello);
          to_remote.push_back(hello);
          std::span<const std::uint8_t> reply;
          const auto s = remote.channel.on_handshake(hello, kSecondAddress, now_ns, reply);
          if (s == DecodeStatus::kOk || s == DecodeStatus::kCookieRequired) {
            const Bytes answer = copy(reply);  // a WELCOME, or a COOKIE (its HELLO goes next time)
            genuine.insert(answer);
            std::span<const std::uint8_t> none;
            second_local.on_handshake(answer, kSecondAddress, now_ns, none);
          }
        }
        const Bytes d = copy(second_tx.seal(CommandMsg{}, now_ns));
        genuine.insert(d);
        send_to_remote(d, false);
        break;
      }
      case 7: {  // forgeries under another PSK: a HELLO, and a command with the live session id
        send_to_remote(copy(forger.poll(now_ns + static_cast<std::int64_t>(in.u64() % 4) * 30'000'000)), true);
        Bytes d(kCommandDatagramSize);
        for (auto& b : d) b = in.u8();
        d[0] = kMagic0;
        d[1] = kMagic1;
        d[2] = kWireVersion;
        d[3] = kTypeCommand;
        const std::uint64_t live = remote.channel.live().id();
        for (int i = 0; i < 8; ++i) d[4 + i] = static_cast<std::uint8_t>(live >> (8 * i));
        send_to_remote(d, !genuine.contains(d));
        break;
      }
      case 8: {  // junk, to either end
        const bool to_r = in.u8() & 1;
        Bytes d(in.u8());
        for (auto& b : d) b = in.u8();
        if (to_r) {
          send_to_remote(d, !genuine.contains(d));
        } else {
          send_to_local(d, !genuine.contains(d));
        }
        break;
      }
      case 9: {  // the clock jumps (rate limits, HELLO retries, re-keys, lifetimes, late delivery)
        const std::uint8_t b = in.u8();
        now_ns += static_cast<std::int64_t>(in.u8()) * (b & 1 ? 20'000'000 : 2'000'000);
        break;
      }
    }
  }
  local.check_counters();
  remote.check_counters();
  return 0;
}
