#pragma once
// The local station's run when the device owns the clock (OpenHaptics): the device's servo
// callback calls the station's step once per frame, and the main thread only watches. When
// the callback is gone (it returned done on an HD error, or stopped being called for longer
// than the device's stall time) the main thread tells the device (forces off, the fault
// latched) and runs the same step on its own 1 kHz clock, so the link is told at once (the
// command's device-fault flag: the remote holds) and the operator can re-arm; after a re-arm
// the device takes its clock back. One thread steps at a time (a seq_cst hand-over). A servo
// thread that is runnable but not running (stolen time on a VM) gets up to 50 ms of grace.
#include <sys/types.h>

#include <atomic>
#include <cstdint>

#include "telemanip/common/clock.hpp"
#include "telemanip/common/fixed_rate_loop.hpp"
#include "telemanip/common/latency_histogram.hpp"
#include "telemanip/common/station_loop.hpp"
#include "telemanip/local/servo_clocked_device.hpp"

namespace telemanip::local {

class DeviceClockedRun {
 public:
  DeviceClockedRun(const StationRunOptions& o, std::int64_t period_ns, ServoClockedDevice& device);

  // As RealtimeStationRun::attach, but the transport never yields after a send: a send
  // happens on the device's servo thread.
  template <typename Link, typename Transport>
  void attach(Link& link, Transport& transport) {
    static const MonotonicClock send_clock;
    link.stamp_with(send_clock);
    transport.set_yield_after_send(false);
  }

  // step(tick_ns, now_ns), on the servo thread or on the main thread's clock, until
  // --duration or a stop signal.
  template <typename Step>
  void run(Step& step) {
    run_erased([](void* s, std::int64_t tick_ns, std::int64_t now_ns) { (*static_cast<Step*>(s))(tick_ns, now_ns); },
               const_cast<void*>(static_cast<const void*>(&step)));
  }

  double ran_s() const { return ns_to_s(end_ns_ - start_ns_); }
  // The main thread's clock (while the callback was gone): wake-up lateness and overruns.
  const LatencyHistogram& lateness() const { return main_lateness_; }
  std::uint64_t overruns() const { return loop_.overruns(); }
  // The device's clock: the interval between two servo steps [ns].
  const LatencyHistogram& servo_period() const { return servo_period_; }
  std::uint64_t servo_steps() const { return servo_steps_.load(); }
  std::uint64_t main_steps() const { return main_steps_; }
  std::uint64_t callbacks_lost() const { return callbacks_lost_; }
  // Stalls past the device's stall time with the servo thread runnable (not given a CPU):
  // given up to 50 ms before they count as a lost callback.
  std::uint64_t servo_starved() const { return servo_starved_; }
  // From the last servo frame to the main thread's noticing that the callback was gone [ns].
  const LatencyHistogram& loss_detection() const { return loss_detection_; }

 private:
  using StepFn = void (*)(void*, std::int64_t, std::int64_t);
  void run_erased(StepFn step, void* context);
  static void servo_tick(void* self, std::int64_t now_ns);
  void take_clock_from_device(std::int64_t now_ns, std::int64_t last_frame_ns, bool still_scheduled);

  MonotonicClock clock_;
  FixedRateLoop loop_;  // the main thread's: the watch, and the station's clock while the callback is gone
  double duration_s_;
  ServoClockedDevice& device_;
  StepFn step_ = nullptr;
  void* step_context_ = nullptr;
  std::atomic<bool> main_owns_{false};   // the main thread steps; a servo tick returns at once
  std::atomic<bool> servo_busy_{false};  // a servo tick is inside step
  std::int64_t last_servo_ns_ = 0;       // servo thread only
  std::atomic<std::uint64_t> servo_steps_{0};
  std::atomic<pid_t> servo_tid_{0};  // the servo thread (its first tick), for the watch
  std::uint64_t servo_starved_ = 0;
  std::uint64_t main_steps_ = 0, callbacks_lost_ = 0;
  LatencyHistogram servo_period_{1'000};  // 1 us bins
  LatencyHistogram main_lateness_;
  LatencyHistogram loss_detection_{10'000};  // 10 us bins
  std::int64_t start_ns_ = 0, end_ns_ = 0;
};

}  // namespace telemanip::local
