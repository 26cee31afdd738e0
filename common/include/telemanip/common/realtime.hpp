#pragma once
#include <cstdint>
#include <string>

namespace telemanip {

struct RealtimeResult {
  bool fifo = false;     // SCHED_FIFO granted
  bool mlocked = false;  // mlockall(MCL_CURRENT | MCL_FUTURE) granted
  std::string detail;    // human-readable, e.g. "SCHED_FIFO prio 80, memory locked"
};

// Asks for SCHED_FIFO at `priority` for the calling thread and locks all memory.
// Never fails the program: the caller logs what it got.
RealtimeResult request_realtime(int priority);

// Timers of the calling thread (its ppoll and clock_nanosleep timeouts) fire at their time
// instead of up to 50 us late (Linux's default slack for SCHED_OTHER; SCHED_FIFO has none).
// Threads it creates afterwards inherit it (run_as_normal_thread puts the default back).
void set_precise_timer_slack();

// Asks the fair scheduler for a custom slice for the calling SCHED_OTHER thread (sched_setattr's
// sched_runtime, EEVDF, Linux >= 6.12), keeping its nice. A short slice gives the thread an early
// virtual deadline, so its wake-ups preempt threads on longer slices (a compiler, a browser)
// instead of waiting for them; it gets no more CPU than before. True when the kernel took it
// (read back); older kernels ignore the field.
bool request_fair_slice(std::int64_t slice_ns);

// The station loop's thread, set up once before its loop: with rt, SCHED_FIFO and mlockall
// (request_realtime); otherwise (or where SCHED_FIFO was refused) the shortest fair slice the
// kernel allows, 100 us. A precise timer slack in both cases.
struct LoopThreadSetup {
  bool fifo = false;
  bool short_slice = false;
  std::string detail;  // one log line's worth
};
inline constexpr std::int64_t kLoopFairSliceNs = 100'000;
LoopThreadSetup prepare_loop_thread(bool rt);

// Puts the calling thread back to SCHED_OTHER. Helper threads (status line, event log, CSV
// writer) call it first: a thread inherits its creator's policy, and only the loop itself may
// run at real-time priority.
void run_as_normal_thread();
// Like run_as_normal_thread, and below the loops even when they are SCHED_OTHER too: this
// thread gets nice `niceness` (Linux nice is per thread), so its work waits for theirs.
void run_as_background_thread(int niceness);

}  // namespace telemanip
