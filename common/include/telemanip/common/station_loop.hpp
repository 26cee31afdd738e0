#pragma once
// The real-time programs' loop, shared by local_station and remote_station: one step per period
// until end_ns or a stop signal (SIGINT/SIGTERM). Between ticks it waits on the socket, so a
// datagram is checked and stamped when it arrives and its value is used at the next step; with
// tick_receive it polls once per tick instead (less CPU, up to one period more latency).
#include <cstdint>
#include <string>

#include "telemanip/common/clock.hpp"
#include "telemanip/common/fixed_rate_loop.hpp"
#include "telemanip/common/option_table.hpp"
#include "telemanip/common/readiness_waiter.hpp"
#include "telemanip/common/stop_signal.hpp"

namespace telemanip {

// The options both stations take for their run: declared once (add_station_run_options).
struct StationRunOptions {
  std::string delay = "none";  // the outgoing direction's delay shim: SPEC
  std::string log_dir = ".";
  double duration_s = 60.0;  // 0 = until SIGINT/SIGTERM
  bool rt = false;
  bool tick_receive = false;
  bool no_yield_after_send = false;
};
// direction: "local->remote" or "remote->local"; stem: "local" or "remote" (the run files).
void add_station_run_options(OptionTable& table, StationRunOptions& o, const std::string& direction,
                             const std::string& stem);

template <typename ReceivePending, typename Step>
void run_station_loop(FixedRateLoop& loop, ReadinessWaiter& socket, bool tick_receive, std::int64_t end_ns,
                      ReceivePending&& receive_pending, Step&& step) {
  loop.start();
  while (!stop_requested()) {
    const std::int64_t tick_ns = tick_receive ? loop.wait_next() : loop.wait_next(socket, receive_pending);
    if (tick_ns >= end_ns) break;
    step(tick_ns);
  }
}

// A station's real-time run, the same for both programs: --rt (SCHED_FIFO 80 + mlockall,
// asked for before the loop starts), SIGINT/SIGTERM handlers, then run_station_loop on the
// monotonic clock until --duration (0: until a signal), waking on socket_fd between ticks.
class RealtimeStationRun {
 public:
  RealtimeStationRun(const StationRunOptions& o, std::int64_t period_ns, int socket_fd);

  // The station's link stamps what it sends on the monotonic clock (when it leaves; a clock
  // that outlives this run, as the link does), and its UDP transport yields the CPU after each
  // send where the constructor found that safe (and not with --no-yield-after-send).
  template <typename Link, typename Transport>
  void attach(Link& link, Transport& transport) {
    static const MonotonicClock send_clock;
    link.stamp_with(send_clock);
    transport.set_yield_after_send(yield_after_send_);
  }

  // step(tick_ns, now_ns) once per period; receive_pending(now_ns) when the socket is readable.
  template <typename ReceivePending, typename Step>
  void run(ReceivePending&& receive_pending, Step&& step) {
    start_ns_ = clock_.now_ns();
    const std::int64_t end_ns = duration_s_ > 0 ? start_ns_ + s_to_ns(duration_s_) : INT64_MAX;
    run_station_loop(loop_, socket_, tick_receive_, end_ns, receive_pending,
                     [&](std::int64_t tick_ns) { step(tick_ns, clock_.now_ns()); });
    end_ns_ = clock_.now_ns();
  }

  double ran_s() const { return ns_to_s(end_ns_ - start_ns_); }
  const LatencyHistogram& lateness() const { return loop_.lateness(); }
  std::uint64_t overruns() const { return loop_.overruns(); }

 private:
  MonotonicClock clock_;
  FixedRateLoop loop_;
  FdReadinessWaiter socket_;
  double duration_s_;
  bool tick_receive_;
  bool yield_after_send_ = false;
  std::int64_t start_ns_ = 0, end_ns_ = 0;
};

}  // namespace telemanip
