// libFuzzer target: the receiver's session state machine, fed SEQUENCES. One keyed receiver
// lives for the whole input, which is read as a program of operations: genuine datagrams of
// several sessions with fuzzed sequence numbers, send times and values, replays and bit-flips
// of earlier datagrams, forgeries under another key, junk, and jumps of the clock (which reach
// the silence rule of session adoption). Findings: a crash or sanitizer report, or a broken
// invariant:
//   - an accepted message has a non-finite field;
//   - a byte-identical datagram is accepted twice;
//   - within a session, an accepted sequence is not above the last accepted one;
//   - a session that was replaced is accepted again (retired sessions stay retired);
//   - a forgery (wrong key) or a bit-flipped datagram is accepted;
//   - the counters do not add up (datagrams = accepted + rejected).
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <map>
#include <set>
#include <vector>

#include "telemanip/protocol/message_receiver.hpp"

using namespace telemanip::protocol;

namespace {
Key key_of(std::uint8_t seed) {
  Key k{};
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(i * 7 + seed);
  return k;
}
const Authenticator right{key_of(1)};
const Authenticator wrong{key_of(2)};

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

std::vector<std::uint8_t> sealed(const Authenticator& a, std::uint64_t session, std::uint64_t seq, std::int64_t t_ns,
                                 double gamma) {
  CommandMsg m;
  m.header = {session, seq, t_ns};
  m.gamma_l_rad = gamma;
  DatagramBuffer buf{};
  const std::size_t n = encode(m, buf);
  a.seal(std::span<std::uint8_t>(buf.data(), n));
  return {buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n)};
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Reader in{data, size};
  MessageReceiver<CommandMsg> rx(right);
  std::int64_t now_ns = 1'000'000'000;
  std::vector<std::vector<std::uint8_t>> history;  // every datagram offered so far
  std::set<std::vector<std::uint8_t>> accepted_bytes;
  std::set<std::vector<std::uint8_t>> genuine;  // sealed with the right key
  std::map<std::uint64_t, std::uint64_t> last_seq;  // per accepted session
  std::set<std::uint64_t> retired;
  std::uint64_t live = 0;
  const std::uint64_t sessions[4] = {0x1111, 0x2222, 0x3333, 0xfeedfacecafebeefull};
  for (int op_count = 0; !in.done() && op_count < 256; ++op_count) {
    std::vector<std::uint8_t> d;
    bool must_reject = false;
    switch (in.u8() % 6) {
      case 0: {  // genuine, fuzzed fields
        const std::uint64_t s = sessions[in.u8() % 4];
        const std::uint64_t seq = in.u64() % 64 == 0 ? in.u64() : in.u8();
        const auto t = static_cast<std::int64_t>(in.u64());
        double g = 0;
        const std::uint64_t bits = in.u64();
        std::memcpy(&g, &bits, sizeof g);
        d = sealed(right, s, seq, t, g);
        genuine.insert(d);
        break;
      }
      case 1:  // replay an earlier datagram
        if (history.empty()) continue;
        d = history[in.u8() % history.size()];
        break;
      case 2: {  // bit-flip an earlier one
        if (history.empty()) continue;
        d = history[in.u8() % history.size()];
        if (d.empty()) continue;
        const std::size_t at = in.u8() % d.size();
        d[at] ^= static_cast<std::uint8_t>(1u << (in.u8() % 8));
        // Any bit changed in a genuine datagram breaks its MAC (or the frame); flipping the
        // same bit back gives a genuine one again.
        must_reject = genuine.count(d) == 0;
        break;
      }
      case 3:  // a forgery under another key
        d = sealed(wrong, sessions[in.u8() % 4], in.u8() + 1u, static_cast<std::int64_t>(in.u64()), 0.1);
        must_reject = true;
        break;
      case 4: {  // junk
        const std::size_t len = in.u8();
        for (std::size_t i = 0; i < len; ++i) d.push_back(in.u8());
        break;
      }
      case 5:  // the clock jumps (up to ~4 s: past the silence rule)
        now_ns += static_cast<std::int64_t>(in.u8()) * 16'000'000;
        continue;
    }
    now_ns += 1'000'000;
    const auto before = rx.counters().accepted;
    const DecodeStatus st = rx.on_datagram(d, now_ns);
    history.push_back(d);
    if (st != DecodeStatus::kOk) {
      if (rx.counters().accepted != before) std::abort();
      continue;
    }
    if (must_reject) std::abort();
    const auto& m = rx.newest();
    if (!std::isfinite(m.gamma_l_rad) || !std::isfinite(m.q_l_rad)) std::abort();
    if (!accepted_bytes.insert(d).second) std::abort();
    const std::uint64_t s = m.header.session_id;
    if (retired.count(s)) std::abort();
    if (auto it = last_seq.find(s); it != last_seq.end() && m.header.sequence <= it->second) std::abort();
    last_seq[s] = m.header.sequence;
    if (live != 0 && s != live) retired.insert(live);
    live = s;
  }
  const auto& c = rx.counters();
  if (c.datagrams != c.accepted + c.rejected_total()) std::abort();
  return 0;
}
