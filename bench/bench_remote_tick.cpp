// Wall time of one remote servo tick (MuJoCo step with the object held by 6 pad pieces per
// finger, tactile frames at 30 Hz, the Checker every 50 ms) while the operator sweeps the
// object back and forth: p50 / p99 / max over the ticks. Usage: bench_remote_tick [OBJECT] [SECONDS]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "telemanip/common/units.hpp"

#include "../tests/remote/remote_harness.hpp"

int main(int argc, char** argv) {
  using namespace telemanip;
  const std::string object = argc > 1 ? argv[1] : "box40";
  const double seconds = argc > 2 ? std::atof(argv[2]) : 20.0;
  test::RemoteHarness h(object);
  if (!h.acquire(10.0)) {
    std::fprintf(stderr, "bench_remote_tick: grasp of %s not acquired\n", object.c_str());
    return 1;
  }
  const double t0 = h.now_s();
  const auto sweep = [&](double t) { return 8.0 * kDegToRad * std::sin(2.0 * kPi * (t - t0) / 8.0); };
  std::vector<double> us;
  us.reserve(static_cast<std::size_t>(seconds * 1000.0) + 1);
  while (h.now_s() < t0 + seconds) {
    h.command(sweep);
    const auto a = std::chrono::steady_clock::now();
    h.station_tick();
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - a).count());
  }
  std::sort(us.begin(), us.end());
  const auto at = [&](double q) {
    return us[std::min(us.size() - 1, static_cast<std::size_t>(q * static_cast<double>(us.size())))];
  };
  std::printf("remote servo tick, %s held, %.0f s of sweeps: p50 %.1f us, p99 %.1f us, max %.1f us (%zu ticks)\n",
              object.c_str(), seconds, at(0.5), at(0.99), us.back(), us.size());
  return 0;
}
