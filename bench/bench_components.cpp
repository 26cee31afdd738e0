// Per-step cost of each hot component, and proof that none of them allocates: a counting
// global operator new; each benchmark fails (SkipWithError) if its timed loop allocated.
#include <benchmark/benchmark.h>
#include <sodium.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <new>

#include "telemanip/common/snapshot.hpp"
#include "telemanip/common/units.hpp"
#include "telemanip/local/local_console.hpp"
#include "telemanip/local/pd_controller.hpp"
#include "telemanip/protocol/delay_shim.hpp"
#include "telemanip/protocol/message_receiver.hpp"
#include "telemanip/protocol/message_sender.hpp"
#include "telemanip/protocol/secure_channel.hpp"
#include "telemanip/remote/checker.hpp"
#include "telemanip/remote/contact_estimator.hpp"
#include "telemanip/remote/remote_console.hpp"
#include "telemanip/remote/sdh2_geometry.hpp"
#include "telemanip/sim/mujoco_hand.hpp"
#include "telemanip/sim/tactile_synthesizer.hpp"

namespace {
std::atomic<std::uint64_t> g_allocations{0};
}

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

using namespace telemanip;

namespace {

// Runs body over the benchmark's loop and marks the run failed if it allocated.
template <typename Body>
void measured(benchmark::State& state, Body&& body) {
  body();  // warm-up outside the count (lazy statics)
  const auto before = g_allocations.load();
  for (auto _ : state) body();
  const auto allocs = g_allocations.load() - before;
  state.counters["allocs"] = static_cast<double>(allocs);
  if (allocs != 0) state.SkipWithError("the hot path allocated");
}

protocol::Key key() {
  protocol::Key k{};
  k.fill(3);
  return k;
}

// A keyed pair with a session established, as the stations hold one after the handshake.
struct Keyed {
  protocol::Authenticator auth{key()};
  protocol::SecureChannel initiator{auth, protocol::Role::kInitiator};
  protocol::SecureChannel responder{auth, protocol::Role::kResponder};
  Keyed() { protocol::establish_in_process(initiator, responder, 0); }
};

void BM_EncodeAndSeal(benchmark::State& state) {
  Keyed k;
  protocol::MessageSender tx(k.initiator, 7);
  protocol::CommandMsg m;
  std::int64_t t = 0;
  measured(state, [&] {
    m.gamma_l_rad = 1e-9 * static_cast<double>(++t);
    benchmark::DoNotOptimize(tx.seal(m, t).data());
  });
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EncodeAndSeal);

void BM_OpenAndDecode(benchmark::State& state) {
  Keyed k;
  protocol::MessageSender tx(k.initiator, 7);
  protocol::MessageReceiver<protocol::CommandMsg> rx(k.responder);
  // A ring of pre-sealed datagrams with increasing sequence numbers, replayed per lap into
  // fresh receivers is not possible without allocation; so each datagram is sealed once and
  // checked by a receiver that accepts it (sequence increases) - sealing is outside the count.
  constexpr int kRing = 4096;
  static std::array<protocol::DatagramBuffer, kRing> ring{};
  static std::array<std::size_t, kRing> len{};
  std::int64_t t = 0, i = 0;
  protocol::CommandMsg m;
  auto refill = [&] {
    for (int r = 0; r < kRing; ++r) {
      const auto b = tx.seal(m, ++t);
      std::copy(b.begin(), b.end(), ring[r].begin());
      len[r] = b.size();
    }
  };
  refill();
  std::int64_t accepted = 0;
  measured(state, [&] {
    if (i == kRing) {
      state.PauseTiming();
      refill();
      i = 0;
      state.ResumeTiming();
    }
    accepted += rx.on_datagram(std::span<const std::uint8_t>(ring[i].data(), len[i]), t) == protocol::DecodeStatus::kOk;
    ++i;
  });
  state.counters["accepted_fraction"] = static_cast<double>(accepted) / static_cast<double>(state.iterations() + 1);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_OpenAndDecode);

// libsodium's own primitive on the same sizes (16-byte command payload, 28-byte header as
// associated data): seal and open of one datagram, the floor for the two above together.
void BM_LibsodiumAeadSealOpen(benchmark::State& state) {
  std::array<std::uint8_t, 32> k{};
  k.fill(3);
  std::array<std::uint8_t, 12> nonce{};
  std::array<std::uint8_t, 28> header{};
  std::array<std::uint8_t, 16> payload{}, tag{}, back{};
  std::uint64_t seq = 0;
  measured(state, [&] {
    ++seq;
    std::memcpy(nonce.data() + 4, &seq, 8);
    crypto_aead_chacha20poly1305_ietf_encrypt_detached(payload.data(), tag.data(), nullptr, payload.data(),
                                                       payload.size(), header.data(), header.size(), nullptr,
                                                       nonce.data(), k.data());
    benchmark::DoNotOptimize(crypto_aead_chacha20poly1305_ietf_decrypt_detached(
        back.data(), nullptr, payload.data(), payload.size(), tag.data(), header.data(), header.size(), nonce.data(),
        k.data()));
  });
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_LibsodiumAeadSealOpen);

std::int64_t g_fake_wall_ns = 1;
std::int64_t fake_wall() {
  return ++g_fake_wall_ns;
}

// A whole handshake's compute, both sides: HELLO built, checked and answered, WELCOME checked,
// keys derived on both sides, the pending session confirmed. No network in it.
void BM_Handshake(benchmark::State& state) {
  protocol::Authenticator auth(key());
  protocol::HandshakeConfig cfg;
  cfg.wall_clock_ns = &fake_wall;
  cfg.hello_interval_ns = 0;             // no rate limit: every iteration is a new HELLO ...
  cfg.per_source.hello_interval_ns = 0;  // ... from the same in-process source (wire v5's per-source budget)
  protocol::SecureChannel responder(auth, protocol::Role::kResponder, cfg);
  measured(state, [&] {
    protocol::SecureChannel initiator(auth, protocol::Role::kInitiator, cfg);
    protocol::establish_in_process(initiator, responder, 0);
    benchmark::DoNotOptimize(responder.live().id());
  });
  if (responder.counters().sessions_confirmed < static_cast<std::uint64_t>(state.iterations()))
    state.SkipWithError("a handshake failed");
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Handshake);

// libsodium's X25519 alone, as a handshake uses it: two public keys and two shared secrets.
void BM_LibsodiumX25519FourOps(benchmark::State& state) {
  std::array<std::uint8_t, 32> a{}, b{}, pa{}, pb{}, s1{}, s2{};
  a.fill(5);
  b.fill(9);
  measured(state, [&] {
    crypto_scalarmult_base(pa.data(), a.data());
    crypto_scalarmult_base(pb.data(), b.data());
    benchmark::DoNotOptimize(crypto_scalarmult(s1.data(), a.data(), pb.data()));
    benchmark::DoNotOptimize(crypto_scalarmult(s2.data(), b.data(), pa.data()));
  });
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_LibsodiumX25519FourOps);

void BM_ShimEnqueueRelease(benchmark::State& state) {
  protocol::DelayShim shim(protocol::ChannelModel(protocol::parse_channel_spec("paper")));
  std::array<std::uint8_t, 76> d{};
  std::int64_t now = 0;
  std::uint64_t released = 0;
  measured(state, [&] {
    now += 1'000'000;
    shim.enqueue(d, now);
    shim.release_due(now, [&](std::span<const std::uint8_t>, std::int64_t, std::int64_t) { ++released; });
  });
  benchmark::DoNotOptimize(released);
}
BENCHMARK(BM_ShimEnqueueRelease);

void BM_LocalControllerStep(benchmark::State& state) {
  local::PdController c(local::ControllerParams{});
  local::ControllerInput in;
  double q = 0;
  measured(state, [&] {
    in.q_l_rad = (q += 1e-6);
    benchmark::DoNotOptimize(c.step(in, 0.001));
  });
}
BENCHMARK(BM_LocalControllerStep);

remote::CheckerInput pinch_input() {
  using namespace remote;
  const double tilt = 10 * kDegToRad;
  const double s = sdh2::kPadPlanarLength_m + sdh2::kPadRadius_m * tilt;
  CheckerInput in;
  const JointPair q{-3 * kDegToRad, tilt + 3 * kDegToRad};
  in.q = {q, q};
  in.q_d = in.q;
  for (auto& c : in.contact) {
    c.valid = true;
    c.at = {s, 0};
    c.force_n = 5;
  }
  in.gamma_l_rad = 0.1;
  return in;
}

void BM_CheckerStep(benchmark::State& state) {
  remote::Checker c(remote::CheckerParams{});
  const auto in = pinch_input();
  measured(state, [&] { benchmark::DoNotOptimize(c.step(in)); });
}
BENCHMARK(BM_CheckerStep);

void BM_TactileSynthesisAndEstimate(benchmark::State& state) {
  sim::TactileSynthesizer synth(sim::PatchModel{0.0035, 2.0});
  remote::TactileFrame frame;
  const sim::PadContact c{{0.027, 0.0004}, 5.0};
  measured(state, [&] {
    synth.synthesize({&c, 1}, frame);
    benchmark::DoNotOptimize(remote::estimate_contact(frame));
  });
}
BENCHMARK(BM_TactileSynthesisAndEstimate);

void BM_MujocoHandStep(benchmark::State& state) {
  sim::MujocoHand hand(sim::load_object("box40"));
  hand.configure(0.001);
  hand.activate();
  auto q = hand.pregrasp_pose();
  hand.set_joint_targets(q);
  std::int64_t now = 0;
  measured(state, [&] { hand.step(now += 1'000'000); });
}
BENCHMARK(BM_MujocoHandStep);

// What the console adds to each 1 kHz tick when it is on: the loop builds its view and
// publishes it through the seqlock. Never an allocation, a lock or a log (the frame is built
// on the console thread, below).
void BM_ConsoleViewPublishRemote(benchmark::State& state) {
  Snapshot<remote::RemoteConsoleView> snapshot;
  remote::RemoteStatus status;
  remote::HandReading reading;
  reading.frames[0].raw.fill(1200);
  protocol::ReceiveCounters rx;
  std::int64_t tick = 0;
  measured(state, [&] {
    snapshot.publish(remote::RemoteConsoleView{tick += 1'000'000, 0, status, reading, rx, 0, 0});
    benchmark::DoNotOptimize(snapshot);
  });
}
BENCHMARK(BM_ConsoleViewPublishRemote);

void BM_ConsoleViewPublishLocal(benchmark::State& state) {
  Snapshot<local::LocalConsoleView> snapshot;
  local::LocalStatus status;
  protocol::FeedbackMsg feedback;
  protocol::ReceiveCounters rx;
  std::int64_t tick = 0;
  measured(state, [&] {
    snapshot.publish(local::LocalConsoleView{tick += 1'000'000, 0, status, feedback, rx, 0, 0});
    benchmark::DoNotOptimize(snapshot);
  });
}
BENCHMARK(BM_ConsoleViewPublishLocal);

// Off the loop, on the console thread, 30 times a second: the remote's JSON frame (it allocates,
// which is why it is never built on the loop thread).
void BM_ConsoleFrameBuildRemote(benchmark::State& state) {
  remote::RemoteConsoleView view;
  view.reading.frames[0].raw.fill(1200);
  view.reading.contact[0].valid = view.reading.contact[1].valid = true;
  const remote::RemoteConsoleConfig config{"box40", 5.0, 1.5, 0.38, 0.65};
  std::size_t bytes = 0;
  for (auto _ : state) bytes = remote::remote_console_frame(view, config, 0).size();
  state.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_ConsoleFrameBuildRemote);

}  // namespace

BENCHMARK_MAIN();
