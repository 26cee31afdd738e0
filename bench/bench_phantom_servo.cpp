// The PHANTOM's servo callback clocking the local station, on the HD API double's 1 kHz
// thread (tests/doubles/hd_api): the interval between two servo steps (its spread is the
// callback's jitter), the station step's cost inside the callback, and every allocation made
// on the servo thread while it ran (a counting operator new; the run fails if there was one).
// The station is the real one: PhantomDevice, the P+d controller, a sealed UDP link, telemetry;
// with --record FILE.mcap also the recording (its events pushed from the servo thread, drained
// by the recording's own thread, which may allocate: only the servo thread is counted).
// Usage: bench_phantom_servo [--seconds 20] [--record FILE.mcap]
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <string>
#include <thread>

#include "hd_double/hd_double.hpp"
#include "sealed_link_to_sink.hpp"
#include "telemanip/common/clock.hpp"
#include "telemanip/common/csv_recorder.hpp"
#include "telemanip/common/latency_histogram.hpp"
#include "telemanip/devices/phantom/phantom_device.hpp"
#include "telemanip/local/device_clocked_run.hpp"
#include "telemanip/local/local_assembly.hpp"
#include "telemanip/local/local_recording.hpp"
#include "telemanip/local/local_telemetry.hpp"

using namespace telemanip;

namespace {
std::atomic<std::thread::id> g_servo_thread{};
std::atomic<std::uint64_t> g_servo_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  if (std::this_thread::get_id() == g_servo_thread.load(std::memory_order_relaxed)) {
    g_servo_allocations.fetch_add(1, std::memory_order_relaxed);
  }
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
  double seconds = 20;
  std::string record;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--seconds") && i + 1 < argc) seconds = std::atof(argv[++i]);
    if (!std::strcmp(argv[i], "--record") && i + 1 < argc) record = argv[++i];
  }
  hd_double::Config double_config;
  double_config.operator_profile = "paper";
  hd_double::configure(double_config);
  devices::PhantomOptions po;
  po.config.torque_limit_nm = 1.75;
  local::LocalControlOptions options;
  local::LocalParts parts = local::prepare_local(options, std::make_unique<devices::PhantomDevice>(po));
  auto& device = dynamic_cast<devices::PhantomDevice&>(*parts.device);
  bench::SealedLinkToSink net;
  protocol::LocalLink& link = net.link;
  CsvRecorder recorder("/dev/null", column_names<local::LocalRow>());
  auto station_ptr = local::make_local(parts, link, &recorder);
  local::LocalStation& station = *station_ptr;
  if (!record.empty()) std::remove(record.c_str());
  const auto recording = recording::open_recording(record);
  local::record_local_events(recording.get(), station);

  StationRunOptions run_options;
  run_options.duration_s = seconds;
  local::DeviceClockedRun run(run_options, kNsPerMs, device);
  run.attach(link, net.transport);
  MonotonicClock clock;
  LatencyHistogram step_cost;
  std::uint64_t steps = 0;
  auto step = [&](std::int64_t, std::int64_t now_ns) {
    if (steps++ == 0) g_servo_thread.store(std::this_thread::get_id());
    const std::int64_t t0 = clock.now_ns();
    local::step_local(parts, station, now_ns);
    step_cost.record(clock.now_ns() - t0);
  };
  run.run(step);
  const std::uint64_t allocations = g_servo_allocations.load();
  bool recorded = true;
  if (recording) {
    recorded = recording->close();
    const auto c = recording->counts();
    std::printf("recorded %llu messages, %llu bytes, %s\n", static_cast<unsigned long long>(c.messages),
                static_cast<unsigned long long>(c.bytes_written), recorded ? "closed" : "FAILED");
  }
  const auto& p = run.servo_period();
  std::printf(
      "PHANTOM servo callback on the HD API double for %.0f s (%llu servo steps, %llu main-thread steps, %llu "
      "callbacks lost)\n",
      seconds, static_cast<unsigned long long>(run.servo_steps()), static_cast<unsigned long long>(run.main_steps()),
      static_cast<unsigned long long>(run.callbacks_lost()));
  std::printf("servo period     p50 %7.1f us  p99 %7.1f us  p99.9 %7.1f us  max %8.1f us  (jitter p99 %+.1f us)\n",
              p.percentile_us(0.5), p.percentile_us(0.99), p.percentile_us(0.999), p.max_us(),
              p.percentile_us(0.99) - 1000.0);
  std::printf("station step     p50 %7.1f us  p99 %7.1f us  max %8.1f us\n", step_cost.percentile_us(0.5),
              step_cost.percentile_us(0.99), step_cost.max_us());
  std::printf("allocations on the servo thread: %llu\n", static_cast<unsigned long long>(allocations));
  return allocations == 0 && run.callbacks_lost() == 0 && recorded ? 0 : 1;
}
