// What --record costs the remote's 1 kHz servo tick: two stations holding the same object
// under the same sweeps, one recording into an MCAP file (its helper thread draining the
// queue every 10 ms), one not, stepped in alternating blocks of 500 ticks so that both see the
// same machine; p50 / p99 of each tick's wall time side by side, and the allocations made on
// the loop's thread by each (the harness's in-memory pipe allocates per datagram, the same for
// both): the run fails if the recording one made more than the other.
// Usage: bench_recording [OBJECT] [SECONDS] [FILE.mcap]
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <string>
#include <thread>
#include <vector>

#include "telemanip/common/units.hpp"
#include "telemanip/recording/mcap_recording.hpp"
#include "telemanip/remote/remote_events.hpp"

#include "../tests/remote/remote_harness.hpp"

namespace {
std::atomic<int> g_counting{-1};  // which station's tick is counted (0 plain, 1 recorded)
std::atomic<std::uint64_t> g_allocations[2] = {0, 0};
thread_local bool t_loop_thread = false;
}  // namespace

void* operator new(std::size_t n) {
  if (const int who = g_counting.load(std::memory_order_relaxed); t_loop_thread && who >= 0)
    g_allocations[who].fetch_add(1);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

int main(int argc, char** argv) {
  using namespace telemanip;
  const std::string object = argc > 1 ? argv[1] : "box40";
  const double seconds = argc > 2 ? std::atof(argv[2]) : 20.0;
  const std::string path = argc > 3 ? argv[3] : "/tmp/bench_recording.mcap";
  std::remove(path.c_str());
  t_loop_thread = true;
  recording::McapRecording rec(path);
  test::RemoteHarness plain(object), recorded(object);
  EventQueue& events = rec.add_events("remote", remote::remote_event_channels());
  recorded.record_events(events);
  if (!plain.acquire(10.0) || !recorded.acquire(10.0)) {
    std::fprintf(stderr, "bench_recording: grasp of %s not acquired\n", object.c_str());
    return 1;
  }
  const double t0 = plain.now_s();
  const auto sweep = [&](double t) { return 8.0 * kDegToRad * std::sin(2.0 * kPi * (t - t0) / 8.0); };
  std::vector<double> us_plain, us_recorded;
  const auto ticks = static_cast<std::size_t>(seconds * 1000.0);
  us_plain.reserve(ticks + 1000);
  us_recorded.reserve(ticks + 1000);
  const auto tick = [&](test::RemoteHarness& h, std::vector<double>& us, int who) {
    h.command(sweep);
    g_counting.store(who);
    const auto a = std::chrono::steady_clock::now();
    h.station_tick();
    const auto b = std::chrono::steady_clock::now();
    g_counting.store(-1);
    us.push_back(std::chrono::duration<double, std::micro>(b - a).count());
  };
  while (us_plain.size() < ticks) {
    for (int i = 0; i < 500; ++i) tick(plain, us_plain, 0);
    for (int i = 0; i < 500; ++i) tick(recorded, us_recorded, 1);
  }
  const auto dropped = events.dropped();
  const bool closed = rec.close();
  const auto at = [](std::vector<double>& us, double q) {
    std::sort(us.begin(), us.end());
    return us[std::min(us.size() - 1, static_cast<std::size_t>(q * static_cast<double>(us.size())))];
  };
  const double p50_plain = at(us_plain, 0.5), p99_plain = at(us_plain, 0.99);
  const double p50_rec = at(us_recorded, 0.5), p99_rec = at(us_recorded, 0.99);
  const auto counts = rec.counts();
  std::printf("remote servo tick, %s held, %.0f s of sweeps each, alternating blocks of 500 ticks:\n", object.c_str(),
              seconds);
  std::printf("  without --record  p50 %6.1f us  p99 %6.1f us\n", p50_plain, p99_plain);
  std::printf("  with --record     p50 %6.1f us  p99 %6.1f us  (p99 ratio %.3f)\n", p50_rec, p99_rec,
              p99_rec / p99_plain);
  const auto plain_allocs = g_allocations[0].load(), recorded_allocs = g_allocations[1].load();
  std::printf("  recorded %llu messages (%llu bytes), %llu events dropped\n",
              static_cast<unsigned long long>(counts.messages), static_cast<unsigned long long>(counts.bytes_written),
              static_cast<unsigned long long>(dropped));
  std::printf(
      "  allocations on the loop thread: without %llu, with %llu (the in-memory pipe's); the recording's own: %lld\n",
      static_cast<unsigned long long>(plain_allocs), static_cast<unsigned long long>(recorded_allocs),
      static_cast<long long>(recorded_allocs) - static_cast<long long>(plain_allocs));
  return closed && recorded_allocs <= plain_allocs ? 0 : 1;
}
