// local_station: the operator's side. Parses options, builds the device, controller and link,
// runs the fixed-rate loop until --duration or SIGINT/SIGTERM, writes local.csv and
// local_summary.json.
#include <spdlog/spdlog.h>

#include <chrono>
#include <memory>
#include <cmath>

#include "telemanip/common/units.hpp"
#include "telemanip/common/cli.hpp"
#include "telemanip/common/clock.hpp"
#include "telemanip/common/config_error.hpp"
#include "telemanip/common/fixed_rate_loop.hpp"
#include "telemanip/common/periodic_reporter.hpp"
#include "telemanip/common/run_files.hpp"
#include "telemanip/common/realtime.hpp"
#include "telemanip/common/snapshot.hpp"
#include "telemanip/common/stop_signal.hpp"
#include "telemanip/local/local_options.hpp"
#include "telemanip/local/local_console.hpp"
#include "telemanip/console/console_options.hpp"
#include "telemanip/local/simulated_haptic_device.hpp"
#include "telemanip/protocol/security_options.hpp"
#include "telemanip/protocol/udp_transport.hpp"

using namespace telemanip;

namespace {


int run(int argc, char** argv) {
  CLI::App app{"local_station: haptic device + P+d controller (operator side)", "local_station"};
  enable_config_file(app);
  std::string remote, bind = "0.0.0.0:0", delay = "none", log_dir = ".";
  double duration_s = 60.0, rate_hz = 1000.0;
  bool rt = false;
  protocol::SecurityOptions sec;
  local::LocalControlOptions ctl;
  app.add_option("--remote", remote, "remote station ADDR:PORT");
  app.add_option("--bind", bind, "local ADDR:PORT to bind (port 0 = any)")->capture_default_str();
  protocol::add_security_options(app, sec);
  app.add_option("--delay", delay, "delay shim on the outgoing (local->remote) direction: SPEC, see README")
      ->capture_default_str();
  app.add_option("--duration", duration_s, "run time [s]; 0 = until SIGINT/SIGTERM")->capture_default_str();
  app.add_option("--log-dir", log_dir, "where local.csv and local_summary.json go")->capture_default_str();
  app.add_option("--rate-hz", rate_hz, "control loop and command rate [Hz]")->capture_default_str();
  app.add_flag("--rt", rt, "ask for SCHED_FIFO + mlockall (says whether it got them)");
  bool tick_receive = false;
  app.add_flag("--tick-receive", tick_receive,
               "read the socket once per loop tick instead of waking on it (less CPU, up to one period more latency)");
  local::add_local_control_options(app, ctl);
  console::ConsoleCli console_cli;
  console::add_console_options(app, console_cli);
  if (int rc = parse_command_line(app, argc, argv); rc >= 0) return rc;

  if (protocol::run_keygen_if_asked(sec)) return 0;
  // Everything is checked before anything is created, so a bad start leaves nothing behind.
  if (remote.empty()) throw ConfigError("--remote ADDR:PORT is required");
  const Endpoint remote_ep = parse_endpoint(remote);
  const Endpoint bind_ep = parse_endpoint(bind, true);
  if (!(rate_hz >= 10.0 && rate_hz <= 20000.0)) throw ConfigError("--rate-hz must be in [10, 20000]");
  if (!(duration_s >= 0.0)) throw ConfigError("--duration must be >= 0");
  const auto delay_spec = protocol::parse_channel_spec(delay);
  protocol::ChannelModel outgoing(delay_spec, 1);
  const std::size_t shim_slots = protocol::shim_capacity_for(rate_hz, outgoing);
  local::validate_local_control_options(ctl, outgoing.max_delay_s());
  auto profile = local::OperatorProfile::from_name_or_file(ctl.operator_profile);
  auto key = protocol::resolve_key(sec, "local_station");
  const auto console_options =
      console::finish_console_options(console_cli, key ? key->data() : nullptr, key ? key->size() : 0);
  protocol::UdpTransport transport(bind_ep, remote_ep);
  const double dt_s = 1.0 / rate_hz;
  local::SimulatedHapticDevice device(std::move(profile), ctl.station.controller.fk_scale);
  local::validate_wall_passivity(ctl, device, dt_s);
  prepare_log_dir(log_dir);
  if (device.configure(dt_s) != local::DeviceStatus::kOk || device.activate() != local::DeviceStatus::kOk) {
    throw ConfigError("haptic device failed to configure/activate");
  }
  protocol::Authenticator auth(key);
  protocol::wipe_key(key);  // the Authenticator holds the only copy now
  // A HELLO is resent once its WELCOME is overdue by the delay bounds; a session silent for
  // two such intervals is re-keyed (seamlessly: it stays live until the new one is).
  protocol::HandshakeConfig handshake;
  handshake.hello_retry_ns = protocol::hello_retry_for(ctl.station.tbar_l_s + ctl.station.tbar_r_s);
  handshake.rekey_after_silence_ns = 2 * handshake.hello_retry_ns;
  protocol::LocalLink link(auth, protocol::random_session_id(), std::move(outgoing), transport, false, shim_slots,
                           handshake);
  const RunFiles files = claim_run_files(log_dir, "local");  // never over an earlier run
  CsvRecorder recorder(files.csv, local::local_csv_columns());
  local::LocalStation station(ctl.station, device, link, &recorder);

  spdlog::info("local_station: device '{}', operator '{}', remote {}, bind port {}, delay '{}', {} Hz, {}",
               device.name(), ctl.operator_profile, remote_ep.to_string(), transport.local_port(), delay,
               rate_hz, auth.secure() ? "sealed (PSK handshake, ChaCha20-Poly1305)" : "INSECURE");
  const auto stab = local::check_delay_stability(ctl.station.controller.d, ctl.station.controller.p,
                                                 ctl.station.tbar_l_s, ctl.station.tbar_r_s);
  spdlog::info("condition (3): d = {} > (Tbar_l + Tbar_r) p / 2 = {:.3f}: margin {:.3f}{}", ctl.station.controller.d,
               stab.required_d, stab.margin, stab.ok ? "" : " (FAILS: --allow-unsafe-gains)");
  // The console (off unless --console): its own thread reads this view, which the loop publishes.
  Snapshot<local::LocalConsoleView> console_view;
  const local::LocalConsoleConfig console_config{ctl.station.controller, ctl.station.tbar_l_s, ctl.station.tbar_r_s,
                                                 rate_hz};
  std::unique_ptr<console::ConsoleServer> console_server;
  if (console_options) {
    console_server = std::make_unique<console::ConsoleServer>(
        *console_options, local::local_console_hello(console_config), [&] {
          return local::local_console_frame(console_view.read(), console_config, realtime_now_ns() - monotonic_now_ns());
        });
    spdlog::info("console: {}", console_server->url());
  }
  if (rt) {
    const auto r = request_realtime(80);
    spdlog::info("--rt: {}", r.detail);
  }
  install_stop_signal_handlers();

  // The loop publishes this every tick and never logs; the helper threads read it.
  struct LoopView {
    local::LocalStatus status;
    std::uint64_t controller_faults = 0;
    std::uint64_t sessions = 0;
    std::uint64_t session_id = 0;
    std::uint64_t hellos_sent = 0;
  };
  Snapshot<LoopView> snapshot;
  snapshot.publish(LoopView{});
  PeriodicReporter status_line(std::chrono::milliseconds(1000), [&] {
    const auto s = snapshot.read().status;
    spdlog::info("[local] t {:6.1f}/{:.0f} s  gamma_l {:+7.2f} deg  gamma_r {:+7.2f} deg  B {}  tau {:+.3f} Nm  "
                 "RTT {:.3f} s  link {}  grasp {}",
                 s.t_s, duration_s, s.gamma_l_rad * kRadToDeg, s.gamma_r_rad * kRadToDeg, s.b ? 1 : 0,
                 s.tau_device_nm, s.rtt_s, local::to_string(s.link), static_cast<int>(s.grasp_state));
  });

  MonotonicClock clock;
  FixedRateLoop loop(clock, static_cast<std::int64_t>(1e9 / rate_hz));
  const std::int64_t start_ns = clock.now_ns();
  const std::int64_t end_ns = duration_s > 0 ? start_ns + s_to_ns(duration_s) : INT64_MAX;
  // State changes, logged within 20 ms of the tick that made them (off the loop thread).
  LoopView seen;
  PeriodicReporter event_log(std::chrono::milliseconds(20), [&] {
    const LoopView v = snapshot.read();
    if (v.status.link != seen.status.link) spdlog::warn("link state -> {}", local::to_string(v.status.link));
    if (v.controller_faults != seen.controller_faults) {
      spdlog::error("SAFE STATE: the controller produced a non-finite value; device torque 0, nothing sent, "
                    "integrator restarted ({} so far)", v.controller_faults);
    }
    if (v.sessions != seen.sessions) {
      spdlog::info("session {:016x} with the remote is live (handshakes sent {})", v.session_id, v.hellos_sent);
    }
    seen = v;
  });
  FdReadinessWaiter socket_waiter(transport.native_fd(), clock);
  loop.start();
  while (!stop_requested()) {
    // Between ticks the loop wakes on the socket: a datagram is checked and stamped when it
    // arrives, and its value is used at the next step.
    const std::int64_t tick_ns =
        tick_receive ? loop.wait_next()
                     : loop.wait_next(socket_waiter, [&](std::int64_t now) { return link.receive_pending(now); });
    if (tick_ns >= end_ns) break;
    station.step(clock.now_ns(), dt_s);
    snapshot.publish(LoopView{station.status(), station.controller_faults(), link.receiver().counters().sessions_adopted,
                              link.receiver().session_id(), link.channel().counters().hellos_sent});
    if (console_server) {
      console_view.publish(local::LocalConsoleView{tick_ns, station.start_ns(), station.status(), link.receiver().newest(),
                                                   link.receiver().counters(), station.link_lost_events(),
                                                   station.controller_faults()});
    }
  }
  event_log.stop();
  status_line.stop();
  device.write(0.0);
  device.deactivate();
  const double ran_s = ns_to_s(clock.now_ns() - start_ns);
  RunOutcome outcome{stop_requested() ? "signal" : "duration", {}};
  if (link.receiver().counters().accepted == 0) outcome.failures.push_back("the link never came up");
  if (station.device_errors() > 0) outcome.failures.push_back(fmt::format("{} device errors", station.device_errors()));
  if (station.controller_faults() > 0) {
    outcome.failures.push_back(fmt::format("{} non-finite controller faults", station.controller_faults()));
  }
  JsonObject summary = station.summary(loop.lateness(), loop.overruns(), ran_s);
  if (console_server) summary.add("console", console_server->summary());
  console_server.reset();
  return finish_run("local_station", files, recorder, summary, outcome, ran_s, loop.lateness().percentile_us(0.99));
}

}  // namespace

int main(int argc, char** argv) {
  return run_guarded("local_station", [&] { return run(argc, argv); });
}
