#include "telemanip/common/station_loop.hpp"

#include <spdlog/spdlog.h>

#include "telemanip/common/realtime.hpp"

namespace telemanip {

void add_station_run_options(OptionTable& t, StationRunOptions& o, const std::string& direction,
                             const std::string& stem) {
  t.text("--delay", o.delay, "SPEC", "delay shim on the outgoing (" + direction + ") direction, see README");
  t.number("--duration", o.duration_s, "s", Range::at_least(0), "run time; 0 = until SIGINT/SIGTERM");
  t.text("--log-dir", o.log_dir, "DIR", "where " + stem + ".csv, its schema and " + stem + "_summary.json go");
  t.flag("--rt", o.rt, "ask for SCHED_FIFO + mlockall (says whether it got them)");
  t.flag("--tick-receive", o.tick_receive,
         "read the socket once per loop tick instead of waking on it (less CPU, up to one period more latency)");
  t.flag("--no-yield-after-send", o.no_yield_after_send,
         "keep the CPU after a send (by default a station yields it, so that a peer station on the same host "
         "takes the datagram at once)");
}

RealtimeStationRun::RealtimeStationRun(const StationRunOptions& o, std::int64_t period_ns, int socket_fd)
    : loop_(clock_, period_ns), socket_(socket_fd, clock_), duration_s_(o.duration_s), tick_receive_(o.tick_receive) {
  const LoopThreadSetup setup = prepare_loop_thread(o.rt);
  // Yielding after a send is safe only where it cannot hand a slice to other work: under
  // SCHED_FIFO it yields to the same priority alone, and with the short fair slice the loop's
  // deadline moves by 100 us only. Without either, a yield on a loaded host costs whole ticks.
  yield_after_send_ = !o.no_yield_after_send && (setup.fifo || setup.short_slice);
  spdlog::info("loop thread: {}; {}", setup.detail,
               yield_after_send_ ? "yields the CPU after each send" : "keeps the CPU after a send");
  install_stop_signal_handlers();
}

}  // namespace telemanip
