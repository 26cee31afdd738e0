#include "telemanip/local/device_clocked_run.hpp"

#include <spdlog/spdlog.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>

#include <thread>

#include "telemanip/common/realtime.hpp"
#include "telemanip/common/stop_signal.hpp"

namespace telemanip::local {

namespace {
// A servo thread that is runnable but has not been given a CPU (a VM's stolen time, a host
// overloaded) is late, not gone: it is given this long before it counts as stopped. A servo
// that sleeps or waits (a hung driver) counts as stopped after the device's stall time.
constexpr std::int64_t kStarvedServoGraceNs = 50'000'000;

// The thread's state letter in /proc (R running or runnable, S sleeping, D waiting on I/O...).
bool thread_runnable(pid_t tid) {
  if (tid <= 0) return false;
  char path[64];
  std::snprintf(path, sizeof path, "/proc/self/task/%d/stat", static_cast<int>(tid));
  std::FILE* f = std::fopen(path, "r");
  if (!f) return false;
  char buf[256] = {};
  const std::size_t n = std::fread(buf, 1, sizeof buf - 1, f);
  std::fclose(f);
  const char* close = std::strrchr(buf, ')');  // "tid (comm) S ...": comm may hold spaces
  return n > 0 && close && close[1] == ' ' && close[2] == 'R';
}
}  // namespace

DeviceClockedRun::DeviceClockedRun(const StationRunOptions& o, std::int64_t period_ns, ServoClockedDevice& device)
    : loop_(clock_, period_ns), duration_s_(o.duration_s), device_(device) {
  // The main thread only watches while the device clocks; it runs the station itself only
  // while the callback is gone, and then as the real-time loop would (--rt applies to it).
  const LoopThreadSetup setup = prepare_loop_thread(o.rt);
  spdlog::info("device-clocked run: the servo callback steps the station; main thread: {}", setup.detail);
  install_stop_signal_handlers();
}

void DeviceClockedRun::servo_tick(void* self, std::int64_t now_ns) {
  auto* run = static_cast<DeviceClockedRun*>(self);
  run->servo_busy_.store(true);
  if (run->main_owns_.load()) {  // the main thread has taken the clock: this frame is not ours
    run->servo_busy_.store(false);
    return;
  }
  if (run->last_servo_ns_ > 0) {
    run->servo_period_.record(now_ns - run->last_servo_ns_);
  } else {
    run->servo_tid_.store(static_cast<pid_t>(::syscall(SYS_gettid)));  // once: the watch reads its state
  }
  run->last_servo_ns_ = now_ns;
  run->step_(run->step_context_, now_ns, now_ns);
  run->servo_steps_.fetch_add(1, std::memory_order_relaxed);
  run->servo_busy_.store(false);
}

// The hand-over: main_owns_ first, then wait out a servo tick already inside step (seq_cst on
// both sides: a tick either sees main_owns_ or is seen busy).
void DeviceClockedRun::take_clock_from_device(std::int64_t now_ns, std::int64_t last_frame_ns, bool still_scheduled) {
  main_owns_.store(true);
  while (servo_busy_.load()) std::this_thread::yield();
  device_.servo_lost(still_scheduled ? "the servo callback stopped being called (the driver hung)"
                                     : "the servo callback ended");
  ++callbacks_lost_;
  loss_detection_.record(now_ns - last_frame_ns);
}

void DeviceClockedRun::run_erased(StepFn step, void* context) {
  step_ = step;
  step_context_ = context;
  start_ns_ = clock_.now_ns();
  const std::int64_t end_ns = duration_s_ > 0 ? start_ns_ + s_to_ns(duration_s_) : INT64_MAX;
  bool device_clocks = device_.start_servo(&DeviceClockedRun::servo_tick, this);
  if (!device_clocks) take_clock_from_device(start_ns_, start_ns_, false);
  std::uint64_t frames_seen = device_.servo_frames();
  std::int64_t last_frame_ns = start_ns_;
  bool in_grace = false;
  loop_.start();
  while (!stop_requested()) {
    const std::int64_t tick_ns = loop_.wait_next();
    const std::int64_t now_ns = clock_.now_ns();
    if (now_ns >= end_ns) break;
    if (device_clocks) {
      // A frame since the last look, or a look that is itself late (the whole VM stalled:
      // the servo may not have had its turn yet): the callback is alive as of now.
      const auto frames = device_.servo_frames();
      if (frames != frames_seen || now_ns - tick_ns > loop_.period_ns()) {
        frames_seen = frames;
        last_frame_ns = now_ns;
      }
      const bool scheduled = device_.servo_scheduled();
      const std::int64_t stale_ns = now_ns - last_frame_ns;
      bool stopped = false;
      if (stale_ns <= device_.stall_ns()) {
        in_grace = false;
      } else if (stale_ns > kStarvedServoGraceNs || !thread_runnable(servo_tid_.load())) {
        stopped = true;
      } else if (!in_grace) {
        in_grace = true;  // runnable, waiting for a CPU: late, not gone (yet)
        ++servo_starved_;
      }
      if (!scheduled || stopped) {
        take_clock_from_device(now_ns, last_frame_ns, scheduled);
        device_clocks = false;
      }
    }
    if (!device_clocks) {
      main_lateness_.record(now_ns - tick_ns);
      step_(step_context_, tick_ns, now_ns);
      ++main_steps_;
      if (device_.wants_servo()) {  // re-armed: the device's clock again
        main_owns_.store(false);
        frames_seen = device_.servo_frames();
        last_frame_ns = now_ns;
        device_clocks = device_.start_servo(&DeviceClockedRun::servo_tick, this);
        if (!device_clocks) take_clock_from_device(now_ns, now_ns, false);
      }
    }
  }
  end_ns_ = clock_.now_ns();
  main_owns_.store(true);
  while (servo_busy_.load()) std::this_thread::yield();
  device_.stop_servo();
}

}  // namespace telemanip::local
