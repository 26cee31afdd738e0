// Loop timing side by side in one process: the real local station loop (simulated device,
// controller, UDP link, telemetry ring) on one thread and a bare clock_nanosleep
// absolute-deadline loop on another, both at 1 kHz for the same seconds.
// Usage: bench_loop [--seconds 30] [--rt] [--bare-only]
// --bare-only: only the bare loop (run beside the real station programs by bench/run_bench.sh).
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <time.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <thread>

#include "sealed_link_to_sink.hpp"
#include "telemanip/common/clock.hpp"
#include "telemanip/common/fixed_rate_loop.hpp"
#include "telemanip/common/latency_histogram.hpp"
#include "telemanip/common/realtime.hpp"
#include "telemanip/local/local_assembly.hpp"
#include "telemanip/local/local_telemetry.hpp"
#include "telemanip/protocol/udp_transport.hpp"
#include "telemanip/sim/simulated_local.hpp"

using namespace telemanip;

namespace {
void maybe_rt(bool rt) {
  if (!rt) return;
  sched_param p{};
  p.sched_priority = 80;
  pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
}

void print(const char* name, const LatencyHistogram& h) {
  std::printf("%-14s p50 %7.1f us  p99 %7.1f us  p99.9 %7.1f us  max %8.1f us  (n=%llu)\n", name, h.percentile_us(0.5),
              h.percentile_us(0.99), h.percentile_us(0.999), h.max_us(), static_cast<unsigned long long>(h.count()));
}
}  // namespace

int main(int argc, char** argv) {
  double seconds = 30;
  bool rt = false, bare_only = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--rt")) rt = true;
    if (!std::strcmp(argv[i], "--bare-only")) bare_only = true;
    if (!std::strcmp(argv[i], "--seconds") && i + 1 < argc) seconds = std::atof(argv[++i]);
  }
  if (rt && mlockall(MCL_CURRENT | MCL_FUTURE) != 0) std::perror("mlockall");
  LatencyHistogram bare_hist;
  std::thread bare([&] {
    maybe_rt(rt);
    timespec next{};
    clock_gettime(CLOCK_MONOTONIC, &next);
    const std::int64_t n = static_cast<std::int64_t>(seconds * 1000);
    for (std::int64_t i = 0; i < n; ++i) {
      next.tv_nsec += 1'000'000;
      if (next.tv_nsec >= 1'000'000'000) {
        next.tv_nsec -= 1'000'000'000;
        ++next.tv_sec;
      }
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
      timespec now{};
      clock_gettime(CLOCK_MONOTONIC, &now);
      bare_hist.record((now.tv_sec - next.tv_sec) * 1'000'000'000 + (now.tv_nsec - next.tv_nsec));
    }
  });
  if (bare_only) {
    bare.join();
    std::printf("bare 1 kHz loop for %.0f s, %s: p50 %.1f us p99 %.1f us max %.1f us\n", seconds,
                rt ? "SCHED_FIFO 80 + mlockall" : "SCHED_OTHER", bare_hist.percentile_us(0.5),
                bare_hist.percentile_us(0.99), bare_hist.max_us());
    return 0;
  }
  LatencyHistogram station_hist;
  std::thread station_thread([&] {
    prepare_loop_thread(rt);  // as the station programs' loop thread: also its slice and timer slack
    bench::SealedLinkToSink net;
    protocol::LocalLink& link = net.link;
    local::LocalControlOptions options;
    options.operator_profile = "sine";
    local::LocalParts parts = sim::prepare_simulated_local(options);
    CsvRecorder recorder("/dev/null", column_names<local::LocalRow>());
    auto station_ptr = local::make_local(parts, link, &recorder);
    local::LocalStation& station = *station_ptr;
    MonotonicClock clock;
    FixedRateLoop loop(clock, kNsPerMs);
    FdReadinessWaiter socket_waiter(net.transport.native_fd(), clock);
    loop.start();
    const std::int64_t n = static_cast<std::int64_t>(seconds * 1000);
    for (std::int64_t i = 0; i < n; ++i) {
      loop.wait_next(socket_waiter, [&](std::int64_t now) { return link.receive_on_wakeup(now); });
      local::step_local(parts, station, clock.now_ns());
    }
    station_hist = loop.lateness();
  });
  bare.join();
  station_thread.join();
  std::printf("1 kHz loops side by side for %.0f s, %s\n", seconds, rt ? "SCHED_FIFO 80 + mlockall" : "SCHED_OTHER");
  print("bare loop", bare_hist);
  print("local station", station_hist);
  std::printf("ratio p99 station/bare %.2f, p50 %.2f\n",
              station_hist.percentile_us(0.99) / bare_hist.percentile_us(0.99),
              station_hist.percentile_us(0.5) / bare_hist.percentile_us(0.5));
  return 0;
}
