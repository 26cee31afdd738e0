#include "telemanip/common/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace telemanip {

RealtimeResult request_realtime(int priority) {
  RealtimeResult r;
  // Memory first, priority after: mlockall faults in every page the process has mapped (7.5 ms
  // for remote_station here, more when sanitized), and at SCHED_FIFO that time is taken from
  // every other real-time thread on the CPU (another station's loop, a haptic servo thread).
  r.mlocked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
  const int mlock_errno = errno;
  sched_param param{};
  param.sched_priority = priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  r.fifo = rc == 0;
  r.detail =
      r.fifo ? "SCHED_FIFO prio " + std::to_string(priority) : std::string("no SCHED_FIFO (") + std::strerror(rc) + ")";
  r.detail += r.mlocked ? ", memory locked" : std::string(", no mlockall (") + std::strerror(mlock_errno) + ")";
  return r;
}

void set_precise_timer_slack() {
  ::prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
}

namespace {
// The kernel's struct sched_attr (uapi linux/sched/types.h, which clashes with glibc's
// sched_param when included; glibc 2.36 has no wrapper for sched_setattr).
struct KernelSchedAttr {
  std::uint32_t size;
  std::uint32_t sched_policy;
  std::uint64_t sched_flags;
  std::int32_t sched_nice;
  std::uint32_t sched_priority;
  std::uint64_t sched_runtime;  // SCHED_OTHER: the custom slice [ns]; 0 = the default
  std::uint64_t sched_deadline;
  std::uint64_t sched_period;
  std::uint32_t sched_util_min;
  std::uint32_t sched_util_max;
};
}  // namespace

bool request_fair_slice(std::int64_t slice_ns) {
  if (sched_getscheduler(0) != SCHED_OTHER) return false;
  errno = 0;
  const int nice = getpriority(PRIO_PROCESS, static_cast<id_t>(gettid()));
  if (errno != 0) return false;
  KernelSchedAttr attr{};
  attr.size = sizeof attr;
  attr.sched_policy = SCHED_OTHER;
  attr.sched_nice = nice;
  attr.sched_runtime = static_cast<std::uint64_t>(slice_ns);
  if (syscall(SYS_sched_setattr, 0, &attr, 0U) != 0) return false;
  KernelSchedAttr got{};
  if (syscall(SYS_sched_getattr, 0, &got, static_cast<unsigned>(sizeof got), 0U) != 0) return false;
  return got.sched_runtime == static_cast<std::uint64_t>(slice_ns);
}

LoopThreadSetup prepare_loop_thread(bool rt) {
  LoopThreadSetup s;
  if (rt) {
    const RealtimeResult r = request_realtime(80);
    s.fifo = r.fifo;
    s.detail = "--rt: " + r.detail;
  }
  if (!s.fifo) {
    s.short_slice = request_fair_slice(kLoopFairSliceNs);
    s.detail += std::string(s.detail.empty() ? "" : "; ") +
                (s.short_slice ? "SCHED_OTHER with a 100 us slice (its wake-ups preempt longer-slice work)"
                               : "SCHED_OTHER, default slice (this kernel takes no custom slice)");
  }
  set_precise_timer_slack();  // the socket wait ends at the deadline itself (FdReadinessWaiter)
  return s;
}

void run_as_normal_thread() {
  // Linux's default slack (0 would mean the creator's slack, which may be the loop's 1 ns).
  constexpr unsigned long kDefaultTimerSlackNs = 50'000;
  ::prctl(PR_SET_TIMERSLACK, kDefaultTimerSlackNs, 0UL, 0UL, 0UL);
  sched_param param{};
  param.sched_priority = 0;
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &param);
}

void run_as_background_thread(int niceness) {
  run_as_normal_thread();
  setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), niceness);
}

}  // namespace telemanip
