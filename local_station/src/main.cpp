// local_station: the operator's side. Parses options, builds the device, controller and link,
// runs the fixed-rate loop until --duration or SIGINT/SIGTERM, writes local.csv and
// local_summary.json.
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <optional>

#include "telemanip/common/cli.hpp"
#include "telemanip/common/clock.hpp"
#include "telemanip/common/config_error.hpp"
#include "telemanip/common/fixed_rate_loop.hpp"
#include "telemanip/common/periodic_reporter.hpp"
#include "telemanip/common/realtime.hpp"
#include "telemanip/common/run_files.hpp"
#include "telemanip/common/snapshot.hpp"
#include "telemanip/common/station_loop.hpp"
#include "telemanip/common/stop_signal.hpp"
#include "telemanip/common/units.hpp"
#include "telemanip/console/console_options.hpp"
#include "telemanip/console/station_console.hpp"
#include "telemanip/local/local_assembly.hpp"
#include "telemanip/local/local_console.hpp"
#include "telemanip/local/local_options.hpp"
#include "telemanip/local/local_telemetry.hpp"
#include "telemanip/local/pd_controller.hpp"
#include "telemanip/local/pd_damping_controller.hpp"
#include "telemanip/protocol/scheme_ports.hpp"
#include "telemanip/protocol/security_options.hpp"
#include "telemanip/protocol/udp_transport.hpp"
#include "telemanip/sim/simulated_local.hpp"

using namespace telemanip;

namespace {

struct Options {
  std::string remote, bind = "0.0.0.0:0";
  StationRunOptions run;
  protocol::SecurityOptions sec;
  local::LocalControlOptions ctl;
  console::ConsoleCli console;
};

void add_options(OptionTable& t, Options& o) {
  t.group("local_station");
  t.text("--remote", o.remote, "ADDR:PORT", "remote station (required)");
  t.text("--bind", o.bind, "ADDR:PORT", "local address to bind (port 0 = any)");
  add_station_run_options(t, o.run, "local->remote", "local");
  protocol::add_security_options(t, o.sec);
  local::add_local_control_options(t, o.ctl);
  protocol::add_scheme_port_options(t, o.ctl.station.controller.ports);
  console::add_console_options(t, o.console);
}

// The loop publishes this every tick and never logs; the helper threads read it.
struct LoopView {
  local::LocalStatus status;
  std::uint64_t controller_faults = 0;
  std::uint64_t sessions = 0;
  std::uint64_t session_id = 0;
  std::uint64_t hellos_sent = 0;
};

// The 1 Hz status line, and state changes logged within 20 ms of the tick that made them,
// both off the loop thread.
struct Reporters {
  Reporters(const Snapshot<LoopView>& snapshot, double duration_s)
      : status_line(
            std::chrono::milliseconds(1000),
            [&snapshot, duration_s] {
              const auto s = snapshot.read().status;
              spdlog::info(
                  "[local] t {:6.1f}/{:.0f} s  gamma_l {:+7.2f} deg  gamma_r {:+7.2f} deg  B {}{}  tau {:+.3f} "
                  "Nm  RTT {:.3f} s  link {}  grasp {}{}",
                  s.t_s, duration_s, s.gamma_l_rad * kRadToDeg, s.gamma_r_rad * kRadToDeg, s.b ? 1 : 0,
                  s.b ? fmt::format(" ({})", protocol::b_cause_name(s.remote_flags)) : "", s.tau_device_nm, s.rtt_s,
                  local::to_string(s.link), protocol::to_string(s.grasp_state),
                  (s.remote_flags & protocol::kFlagHandFault) ? "  HAND FAULT: the remote hand moves nothing" : "");
            }),
        event_log(std::chrono::milliseconds(20), [this, &snapshot] { log_changes(snapshot.read()); }) {}

  void log_changes(const LoopView& v) {
    if (v.status.link != seen.status.link) spdlog::warn("link state -> {}", local::to_string(v.status.link));
    const bool fault = v.status.remote_flags & protocol::kFlagHandFault;
    if (fault != bool(seen.status.remote_flags & protocol::kFlagHandFault)) {
      if (fault) {
        spdlog::error("HAND FAULT at the remote: the hand holds still; you feel a wall both ways until it re-arms");
      } else {
        spdlog::info("the remote hand re-armed: commands are followed again");
      }
    }
    if (v.controller_faults != seen.controller_faults) {
      spdlog::error(
          "SAFE STATE: the controller produced a non-finite value; device torque 0, nothing sent, "
          "integrator restarted ({} so far)",
          v.controller_faults);
    }
    if (v.sessions != seen.sessions) {
      spdlog::info("session {:016x} with the remote is live (handshakes sent {})", v.session_id, v.hellos_sent);
    }
    seen = v;
  }
  void stop() {
    event_log.stop();
    status_line.stop();
  }

  LoopView seen;
  PeriodicReporter status_line;
  PeriodicReporter event_log;
};

// A clean run, or what made it fail (exit 3).
RunOutcome outcome_of(const local::LocalStation& station, const protocol::LocalLink& link) {
  RunOutcome outcome{stop_requested() ? "signal" : "duration", {}};
  if (link.receiver().counters().accepted == 0) outcome.failures.push_back("the link never came up");
  if (station.device_errors() > 0) outcome.failures.push_back(fmt::format("{} device errors", station.device_errors()));
  if (station.controller_faults() > 0) {
    outcome.failures.push_back(fmt::format("{} non-finite controller faults", station.controller_faults()));
  }
  return outcome;
}

void log_start(const Options& o, const local::LocalParts& parts, const protocol::UdpTransport& transport,
               const protocol::Authenticator& auth) {
  const auto& st = parts.config;
  spdlog::info("local_station: device '{}', operator '{}', remote {}, bind port {}, delay '{}', {} Hz, {}",
               parts.device->name(), parts.operator_profile, o.remote, transport.local_port(), o.run.delay,
               o.ctl.rate_hz, auth.secure() ? "sealed (PSK handshake, ChaCha20-Poly1305)" : "INSECURE");
  const auto& c = st.controller;
  spdlog::info("controller: {}", local::to_string(c.kind));
  if (c.kind == local::ControllerKind::kPd) {
    const auto stab = local::check_delay_stability(c.d, c.p, st.tbar_l_s, st.tbar_r_s);
    spdlog::info("condition (3): d = {} > (Tbar_l + Tbar_r) p / 2 = {:.3f}: margin {:.3f}{}", c.d, stab.required_d,
                 stab.margin, stab.ok ? "" : " (FAILS: --allow-unsafe-gains)");
  } else if (c.kind == local::ControllerKind::kPdDamping) {
    const auto n = local::check_nuno_condition(c.pdd_k_nm_per_rad, c.pdd_b_nms_per_rad, st.tbar_l_s, st.tbar_r_s);
    spdlog::info("Nuno et al. condition: B = {} > K sqrt(Tbar_l^2 + Tbar_r^2) / 2 = {:.3f}{}", c.pdd_b_nms_per_rad,
                 n.required_b, n.ok ? "" : " (FAILS: --allow-unsafe-gains)");
  }
}

using LocalConsole = console::StationConsole<local::LocalConsoleView, local::LocalConsoleConfig>;

// The real-time part: the loop until --duration or a signal, then the device released and the
// station's summary for finish_run().
RunResult loop_until_done(const Options& o, local::LocalParts& parts, protocol::LocalLink& link,
                          protocol::UdpTransport& transport, local::LocalStation& station, LocalConsole& console) {
  RealtimeStationRun realtime(o.run, static_cast<std::int64_t>(1e9 / o.ctl.rate_hz), transport.native_fd());
  realtime.attach(link, transport);
  Snapshot<LoopView> snapshot;
  snapshot.publish(LoopView{});
  Reporters reporters(snapshot, o.run.duration_s);
  realtime.run([&](std::int64_t now) { return link.receive_on_wakeup(now); },
               [&](std::int64_t tick_ns, std::int64_t now_ns) {
                 local::step_local(parts, station, now_ns);
                 snapshot.publish(LoopView{station.status(), station.controller_faults(),
                                           link.receiver().counters().sessions_adopted, link.receiver().session_id(),
                                           link.channel().counters().hellos_sent});
                 console.publish([&] {
                   return local::LocalConsoleView{tick_ns,
                                                  station.start_ns(),
                                                  station.status(),
                                                  link.receiver().newest(),
                                                  link.receiver().counters(),
                                                  station.link_lost_events(),
                                                  station.controller_faults()};
                 });
               });
  reporters.stop();
  parts.device->write(0.0);
  parts.device->deactivate();
  JsonObject summary = station.summary(realtime.lateness(), realtime.overruns(), realtime.ran_s());
  console.add_summary_to(summary);
  return {std::move(summary), outcome_of(station, link), realtime.ran_s(), realtime.lateness().percentile_us(0.99)};
}

// Assembly: everything is checked before anything is created, so a bad start leaves nothing
// behind; then the loop until --duration or a signal; then the summary.
int run(int argc, char** argv) {
  CLI::App app{"local_station: haptic device + P+d controller (operator side)", "local_station"};
  enable_config_file(app);
  Options o;
  OptionTable table;
  add_options(table, o);
  table.add_to(app);
  if (int rc = parse_options(app, table, argc, argv); rc >= 0) return rc;
  if (protocol::run_keygen_if_asked(o.sec)) return 0;

  if (o.remote.empty()) throw ConfigError("--remote ADDR:PORT is required");
  const Endpoint remote_ep = parse_endpoint(o.remote);
  const Endpoint bind_ep = parse_endpoint(o.bind, true);
  protocol::ChannelModel outgoing(protocol::parse_channel_spec(o.run.delay), 1);
  check_delay_bounds({{"delay", outgoing.max_delay_s(), "tbar-l", o.ctl.station.tbar_l_s}}, o.ctl.allow_unsafe_gains);
  local::LocalParts parts = sim::prepare_simulated_local(o.ctl);  // a real device's driver here (#26)
  const std::size_t shim_slots = protocol::shim_capacity_for(o.ctl.rate_hz, outgoing);
  auto key = protocol::resolve_key(o.sec, "local_station");
  const auto console_options =
      console::finish_console_options(o.console, key ? key->data() : nullptr, key ? key->size() : 0);
  protocol::UdpTransport transport(bind_ep, remote_ep);
  prepare_log_dir(o.run.log_dir);
  protocol::Authenticator auth(key);
  protocol::wipe_key(key);  // the Authenticator holds the only copy now
  // A HELLO is resent once its WELCOME is overdue by the delay bounds; a session silent for
  // two such intervals is re-keyed (seamlessly: it stays live until the new one is).
  protocol::HandshakeConfig handshake;
  handshake.hello_retry_ns = protocol::hello_retry_for(parts.config.tbar_l_s + parts.config.tbar_r_s);
  handshake.rekey_after_silence_ns = 2 * handshake.hello_retry_ns;
  protocol::LocalLink link(auth, protocol::random_session_id(), std::move(outgoing), transport, false, shim_slots,
                           handshake);
  // Condition (3) is proven for delays up to the bounds only: later feedback is lost, not used
  // (unless the operator started beyond them on purpose).
  if (!o.ctl.allow_unsafe_gains) link.receiver().set_delay_bound(o.ctl.station.tbar_r_s);
  const RunFiles files = claim_run_files(o.run.log_dir, "local");  // never over an earlier run
  CsvRecorder recorder(files.csv, column_names<local::LocalRow>());
  write_telemetry_schema<local::LocalRow>(files.schema, files.csv,
                                          local::local_schema_context(parts.config, parts.rate_hz));
  auto station_ptr = local::make_local(parts, link, &recorder);
  local::LocalStation& station = *station_ptr;
  log_start(o, parts, transport, auth);

  const auto& st = parts.config;
  LocalConsole console(console_options, {st.controller, st.tbar_l_s, st.tbar_r_s, o.ctl.rate_hz},
                       local::local_console_hello, local::local_console_frame);
  return finish_run("local_station", files, recorder, loop_until_done(o, parts, link, transport, station, console));
}

}  // namespace

int main(int argc, char** argv) {
  return run_guarded("local_station", [&] { return run(argc, argv); });
}
