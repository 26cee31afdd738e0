// remote_station: the robot's side. Parses options, builds the hand (the simulated SDH2 with
// its object, or a real SDH2 with its DSACON32m), the Checker and the link, runs the 1 kHz
// servo loop until --duration or SIGINT/SIGTERM, writes remote.csv and remote_summary.json.
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <optional>

#include "telemanip/common/clock.hpp"
#include "telemanip/common/command_line.hpp"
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
#include "telemanip/console/foxglove_server.hpp"
#include "telemanip/console/station_console.hpp"
#include "telemanip/protocol/scheme_ports.hpp"
#include "telemanip/protocol/security_options.hpp"
#include "telemanip/protocol/udp_transport.hpp"
#include "telemanip/recording/mcap_recording.hpp"
#include "telemanip/remote/remote_assembly.hpp"
#include "telemanip/remote/remote_console.hpp"
#include "telemanip/remote/remote_options.hpp"
#include "telemanip/remote/remote_recording.hpp"
#include "telemanip/remote/remote_telemetry.hpp"
#if TELEMANIP_WITH_SIM_HAND
#include "telemanip/sim/simulated_remote.hpp"
#endif

using namespace telemanip;

namespace {

struct Options {
  std::string bind = "0.0.0.0:47001", peer;
  double tbar_r_s = 0.65;
  double tbar_l_s = 0.65;
  bool allow_unsafe_gains = false;
  StationRunOptions run;
  protocol::SecurityOptions sec;
  std::string record;
  remote::RemoteControlOptions ctl;
  console::ConsoleCli console;
  console::FoxgloveCli foxglove;
  remote::RealHandOptions real;
#if TELEMANIP_WITH_SIM_HAND
  sim::SimulatedHandOptions sim;
#endif
};

void add_options(OptionTable& t, Options& o) {
  t.group("remote_station");
  t.text("--bind", o.bind, "ADDR:PORT", "address to listen on (port 0: any free port; the log says which)");
  t.text("--peer", o.peer, "ADDR:PORT", "send feedback here (default: the sender of the newest valid command)");
  add_station_run_options(t, o.run, "remote->local", "remote");
  t.number("--tbar-r", o.tbar_r_s, "s", Range::at_least(0),
           "bound of this station's outgoing delay *T^r that the local station's condition (3) assumes");
  t.number("--tbar-l", o.tbar_l_s, "s", Range::at_least(0),
           "bound of the incoming delay *T^l: a command delayed more than this beyond the session's smallest "
           "delay is refused (too_late; 0: off)");
  t.flag("--allow-unsafe-gains", o.allow_unsafe_gains, "start even if --delay can exceed --tbar-r");
  t.group("run").text(
      "--record", o.record, "FILE.mcap",
      "record the run in an MCAP file (never overwritten): every stream (the rows, the datagrams, the tactile "
      "frames, the Checker's decisions, the grasp state), the configuration and the summary; "
      "telemanip_replay re-runs the Checker on it");
  protocol::add_security_options(t, o.sec, protocol::Role::kResponder);
  remote::add_remote_control_options(t, o.ctl);
  protocol::add_scheme_port_options(t, o.ctl.station.ports);
  t.group("hand");
  t.text("--hand", o.real.kind, "sim|sdh2",
         "sim: the MuJoCo hand (default) | sdh2: a real SDH2 with its DSACON32m pads");
  t.text("--hand-config", o.real.config_file, "FILE.toml",
         "the SDH2's configuration: axes, signs, currents, pregrasp, pads, calibration (see README 'On a real SDH2')");
  t.text("--sdh2-port", o.real.sdh2_port, "DEV|tcp:HOST:PORT",
         "the SDH2's line (overrides the file; e.g. /dev/ttyUSB0)");
  t.text("--dsa-port", o.real.dsa_port, "DEV|tcp:HOST:PORT",
         "the DSACON32m's line (overrides the file; e.g. /dev/ttyUSB1)");
#if TELEMANIP_WITH_SIM_HAND
  sim::add_simulated_hand_options(t, o.sim);
#endif
  console::add_console_options(t, o.console);
  console::add_foxglove_options(t, o.foxglove);
}

// The hand the options name; a build without the simulated hand says so in one line.
remote::RemoteParts prepare_hand(const Options& o) {
  if (o.real.kind != "sim") return remote::prepare_real_remote(o.ctl, o.real);
#if TELEMANIP_WITH_SIM_HAND
  return sim::prepare_simulated_remote(o.ctl, o.sim);
#else
  throw ConfigError(
      "--hand sim: this remote_station was built without the simulated hand (TELEMANIP_REMOTE_SIM_HAND=OFF)");
#endif
}

// The loop publishes this every tick and never logs; the helper threads read it.
struct LoopView {
  remote::RemoteStatus status;
  std::uint64_t safe_stops = 0;
  std::uint64_t sessions = 0;
  std::uint64_t session_id = 0;
  protocol::PeerAddress peer;
};

// The 1 Hz status line, and state changes logged within 20 ms of the tick that made them,
// both off the loop thread.
struct Reporters {
  Reporters(const Snapshot<LoopView>& snapshot, double duration_s)
      : status_line(std::chrono::milliseconds(1000),
                    [&snapshot, duration_s] {
                      const auto s = snapshot.read().status;
                      spdlog::info(
                          "[remote] t {:6.1f}/{:.0f} s  gamma_l {:+7.2f} deg  gamma_r {:+7.2f} deg{}  "
                          "B {}{}  f_k {:4.2f} N  d_k {:4.1f} mm  mu_hat {:.2f}  grasp {}{}{}{}",
                          s.t_s, duration_s, s.gamma_l_rad * kRadToDeg, s.gamma_r_rad * kRadToDeg,
                          // The true angle only where a simulator knows it.
                          std::isnan(s.gamma_true_rad)
                              ? std::string()
                              : fmt::format("  true {:+6.2f} deg", s.gamma_true_rad * kRadToDeg),
                          s.b ? 1 : 0, s.b ? fmt::format(" ({})", to_string(s.b_cause)) : "", s.f_k_n, s.d_k_mm,
                          s.mu_hat, protocol::to_string(s.grasp),
                          (s.flags & protocol::kFlagCommandTimeout) ? "  WATCHDOG: no command" : "",
                          s.operator_device_fault ? "  OPERATOR DEVICE FAULT: holding" : "",
                          s.hand_fault ? fmt::format("  HAND FAULT: {}", s.hand_fault_reason) : "");
                    }),
        event_log(std::chrono::milliseconds(20), [this, &snapshot] { log_changes(snapshot.read()); }) {}

  void log_changes(const LoopView& v) {
    if (v.status.grasp != seen.status.grasp) spdlog::info("grasp -> {}", protocol::to_string(v.status.grasp));
    if (v.status.hand_faults != seen.status.hand_faults) {
      spdlog::error("HAND FAULT: {}; the fingers hold where they are (never power off while holding)",
                    v.status.hand_fault_reason);
    } else if (!v.status.hand_fault && seen.status.hand_fault) {
      spdlog::info("hand re-armed: the last setpoint is posted again; resuming");
    }
    if (v.status.stale_frames != seen.status.stale_frames) {
      spdlog::warn("tactile frame older than the bound: the Checker did not decide on it ({} so far)",
                   v.status.stale_frames);
    }
    if (v.status.mu_hat < seen.status.mu_hat) {
      spdlog::warn("slip: the object slid against the pads; friction learned mu_hat {:.2f}", v.status.mu_hat);
    }
    if (v.safe_stops != seen.safe_stops) {
      spdlog::error(
          "SAFE STOP: the Checker produced a non-finite setpoint; the hand keeps the last finite one "
          "({} so far)",
          v.safe_stops);
    }
    if (v.sessions != seen.sessions) {
      spdlog::info("operator session {:016x} from {} is live", v.session_id, protocol::UdpTransport::to_string(v.peer));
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

// A remote that no operator reached has not failed: it waited, holding nothing.
RunOutcome outcome_of(const remote::RemoteStation& station) {
  RunOutcome outcome{stop_requested() ? "signal" : "duration", {}};
  if (station.hand_errors() > 0) outcome.failures.push_back(fmt::format("{} hand errors", station.hand_errors()));
  if (station.safe_stops() > 0) {
    outcome.failures.push_back(fmt::format("{} non-finite safe stops", station.safe_stops()));
  }
  return outcome;
}

using RemoteConsole = console::StationConsole<remote::RemoteConsoleView, remote::RemoteConsoleConfig>;

// The real-time part: the servo loop until --duration or a signal, then the hand released and
// the station's summary for finish_run().
RunResult loop_until_done(const Options& o, remote::RemoteParts& parts, protocol::RemoteLink& link,
                          protocol::UdpTransport& transport, remote::RemoteStation& station, RemoteConsole& console,
                          const console::FoxgloveServer* foxglove) {
  RealtimeStationRun realtime(o.run, s_to_ns(remote::kServoPeriodS), transport.native_fd());
  realtime.attach(link, transport);
  Snapshot<LoopView> snapshot;
  snapshot.publish(LoopView{});
  Reporters reporters(snapshot, o.run.duration_s);
  realtime.run(
      [&](std::int64_t now) { return link.receive_on_wakeup(now); },
      [&](std::int64_t tick_ns, std::int64_t now_ns) {
        remote::step_remote(parts, station, now_ns);
        snapshot.publish(LoopView{station.status(), station.safe_stops(), link.receiver().counters().sessions_adopted,
                                  link.receiver().session_id(), transport.peer_address()});
        console.publish([&] {
          return remote::RemoteConsoleView{tick_ns,
                                           station.start_ns(),
                                           station.status(),
                                           station.last_reading(),
                                           link.receiver().counters(),
                                           station.safe_stops(),
                                           station.hand_errors()};
        });
      });
  reporters.stop();
  parts.hand->deactivate();
  JsonObject summary = station.summary(realtime.lateness(), realtime.overruns(), realtime.ran_s());
  console.add_summary_to(summary);
  if (foxglove) summary.add("foxglove", foxglove->summary());
  return {std::move(summary), outcome_of(station), realtime.ran_s(), realtime.lateness().percentile_us(0.99)};
}

// Assembly: everything is checked before anything is created, so a bad start leaves nothing
// behind; then the loop until --duration or a signal; then the summary.
int run(int argc, char** argv) {
  CommandLine cli{"remote_station: Checker + SDH2 hand, simulated or real (robot side)", "remote_station"};
  Options o;
#if !TELEMANIP_WITH_SIM_HAND
  o.real.kind = "sdh2";  // a build for real hands only
#endif
  OptionTable table;
  add_options(table, o);
  cli.add(table);
  if (int rc = cli.parse(argc, argv); rc >= 0) return rc;
  if (protocol::run_keygen_if_asked(o.sec)) return 0;

  const Endpoint bind_ep = parse_endpoint(o.bind, true);  // port 0: any free port, printed below
  std::optional<Endpoint> peer_ep;
  if (!o.peer.empty()) peer_ep = parse_endpoint(o.peer);
  const auto delay_spec = protocol::parse_channel_spec(o.run.delay);
  check_delay_bounds({{"delay", protocol::ChannelModel(delay_spec, 2).max_delay_s(), "tbar-r", o.tbar_r_s}},
                     o.allow_unsafe_gains);
  remote::RemoteParts parts = prepare_hand(o);
  auto key = protocol::resolve_key(o.sec, "remote_station");
  const protocol::KeyWipeGuard wipe_key_on_exit(key);
  const auto console_options =
      console::finish_console_options(o.console, key ? key->data() : nullptr, key ? key->size() : 0);
  const auto foxglove_options = console::finish_foxglove_options(o.foxglove, key ? key->data() : nullptr,
                                                                 key ? key->size() : 0, "remote_station");
  protocol::UdpTransport transport(bind_ep, peer_ep);
  prepare_log_dir(o.run.log_dir);

  protocol::Authenticator auth(key);
  protocol::wipe_key(key);  // the Authenticator holds the only copy now
  // A re-keyed session's predecessor opens for one handshake retry interval; a session silent
  // for as long as the local station waits before re-keying on its own is dead at both ends
  // and is wiped (not at the watchdog's timeout: an outage that long must not cost a handshake).
  protocol::HandshakeConfig handshake = protocol::handshake_config(o.sec, protocol::Role::kResponder);
  handshake.hello_retry_ns = protocol::hello_retry_for(o.tbar_l_s + o.tbar_r_s);
  handshake.retire_after_silence_ns = 2 * handshake.hello_retry_ns;
  protocol::RemoteLink link(auth, protocol::random_session_id(), protocol::ChannelModel(delay_spec, 2), transport,
                            !peer_ep.has_value(), protocol::kDefaultShimCapacity, handshake);
  // Condition (3) is proven for delays up to the bound only: later commands are lost, not used.
  link.receiver().set_delay_bound(o.tbar_l_s);
  const RunFiles files = claim_run_files(o.run.log_dir, "remote");             // never over an earlier run
  const auto foxglove = console::open_foxglove(foxglove_options);              // outlives the recording feeding it
  const auto recording = recording::open_recording(o.record, foxglove.get());  // outlives the recorder tapping into it
  CsvRecorder recorder(files.csv, column_names<remote::RemoteRow>());
  auto station_ptr = remote::make_remote(parts, link, &recorder);
  remote::RemoteStation& station = *station_ptr;
  write_telemetry_schema<remote::RemoteRow>(files.schema, files.csv,
                                            remote::remote_schema_context(station, parts.object_name));
  const auto columns = column_specs<remote::RemoteRow>();
  const recording::RecordedRows rows[] = {{"/remote", columns, recorder, files.schema}};
  recording::record_rows(recording.get(), "remote_station", rows, table.resolved());
  remote::record_remote_events(recording.get(), station);
  spdlog::info("remote_station: {} with {}, listening on {}, delay '{}', estimator {}, {}", parts.hand->name(),
               parts.object_description, Endpoint{bind_ep.address, transport.local_port()}.to_string(), o.run.delay,
               remote::to_string(o.ctl.station.estimator),
               auth.secure() ? "sealed (PSK handshake, ChaCha20-Poly1305)" : "INSECURE");

  RemoteConsole console(console_options,
                        {parts.object_name, station.f_d_n(), station.force_band_n(), station.alpha_rad(), o.tbar_r_s},
                        remote::remote_console_hello, remote::remote_console_frame);
  const int rc = finish_run("remote_station", files, recorder,
                            loop_until_done(o, parts, link, transport, station, console, foxglove.get()));
  return recording::close_station_recording("remote_station", recording.get(), o.record, files.summary, rc);
}

}  // namespace

int main(int argc, char** argv) {
  return run_guarded("remote_station", [&] { return run(argc, argv); });
}
