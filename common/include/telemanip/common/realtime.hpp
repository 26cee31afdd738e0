#pragma once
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

// Puts the calling thread back to SCHED_OTHER. Helper threads (status line, event log, CSV
// writer) call it first: a thread inherits its creator's policy, and only the loop itself may
// run at real-time priority.
void run_as_normal_thread();
// Like run_as_normal_thread, and below the loops even when they are SCHED_OTHER too: this
// thread gets nice `niceness` (Linux nice is per thread), so its work waits for theirs.
void run_as_background_thread(int niceness);

}  // namespace telemanip
