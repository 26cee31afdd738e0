#include "telemanip/common/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace telemanip {

RealtimeResult request_realtime(int priority) {
  RealtimeResult r;
  sched_param param{};
  param.sched_priority = priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  r.fifo = rc == 0;
  r.detail =
      r.fifo ? "SCHED_FIFO prio " + std::to_string(priority) : std::string("no SCHED_FIFO (") + std::strerror(rc) + ")";
  r.mlocked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
  r.detail += r.mlocked ? ", memory locked" : std::string(", no mlockall (") + std::strerror(errno) + ")";
  return r;
}

void run_as_normal_thread() {
  sched_param param{};
  param.sched_priority = 0;
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &param);
}

void run_as_background_thread(int niceness) {
  run_as_normal_thread();
  setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), niceness);
}

}  // namespace telemanip
