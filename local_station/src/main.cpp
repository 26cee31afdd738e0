// local_station: the operator's side. Parses options, builds the device, controller and link,
// runs the fixed-rate loop until --duration or SIGINT/SIGTERM, writes local.csv and
// local_summary.json.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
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
#include "telemanip/local/device_clocked_run.hpp"
#include "telemanip/local/local_assembly.hpp"
#include "telemanip/local/local_console.hpp"
#include "telemanip/local/local_options.hpp"
#include "telemanip/local/local_recording.hpp"
#include "telemanip/local/local_telemetry.hpp"
#include "telemanip/local/pd_controller.hpp"
#include "telemanip/local/pd_damping_controller.hpp"
#include "telemanip/local/rearm_request.hpp"
#include "telemanip/protocol/scheme_ports.hpp"
#include "telemanip/protocol/security_options.hpp"
#include "telemanip/protocol/udp_transport.hpp"
#include "telemanip/recording/mcap_recording.hpp"
#include "telemanip/sim/simulated_local.hpp"
#ifdef TELEMANIP_WITH_PHANTOM
#include "telemanip/devices/phantom/phantom_device.hpp"
#endif

using namespace telemanip;

namespace {

struct DeviceOptions {
  std::string kind = "sim";  // sim | phantom
  std::string name;          // --device-name: the PHANTOM's name in Phantom Configuration
  std::string phantom_config;
  bool reset_encoders = false;
};

struct Options {
  std::string remote, bind = "0.0.0.0:0";
  DeviceOptions device;
  StationRunOptions run;
  protocol::SecurityOptions sec;
  std::string record;
  local::LocalControlOptions ctl;
  console::ConsoleCli console;
  console::FoxgloveCli foxglove;
};

void add_options(OptionTable& t, Options& o) {
  t.group("local_station");
  t.text("--remote", o.remote, "ADDR:PORT", "remote station (required)");
  t.text("--bind", o.bind, "ADDR:PORT", "local address to bind (port 0 = any)");
  t.text("--device", o.device.kind, "sim|phantom",
         "haptic device: sim (the simulated PHANTOM joint, pushed by --operator) | phantom (OpenHaptics; README "
         "'On a real PHANTOM')");
  t.text("--device-name", o.device.name, "NAME",
         "the PHANTOM's name in Phantom Configuration (default device if empty)");
  t.text("--phantom-config", o.device.phantom_config, "FILE.toml",
         "the PHANTOM's configuration: base torque limit, hold pose, safety limits (required with --device phantom)");
  t.flag("--phantom-reset-encoders", o.device.reset_encoders,
         "the arm is held in its reset pose now: reset the encoders (once per power-up)");
  add_station_run_options(t, o.run, "local->remote", "local");
  t.group("run").text(
      "--record", o.record, "FILE.mcap",
      "record the run in an MCAP file (never overwritten): every stream (the rows, the device at 1 kHz, the "
      "controller's port values and energies, the datagrams), the configuration and the summary");
  protocol::add_security_options(t, o.sec, protocol::Role::kInitiator);
  local::add_local_control_options(t, o.ctl);
  protocol::add_scheme_port_options(t, o.ctl.station.controller.ports);
  console::add_console_options(t, o.console);
  console::add_foxglove_options(t, o.foxglove);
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
                  "Nm  RTT {:.3f} s  link {}  grasp {}{}{}",
                  s.t_s, duration_s, s.gamma_l_rad * kRadToDeg, s.gamma_r_rad * kRadToDeg, s.b ? 1 : 0,
                  s.b ? fmt::format(" ({})", protocol::b_cause_name(s.remote_flags)) : "", s.tau_device_nm, s.rtt_s,
                  local::to_string(s.link), protocol::to_string(s.grasp_state),
                  (s.remote_flags & protocol::kFlagHandFault) ? "  HAND FAULT: the remote hand moves nothing" : "",
                  s.device_fault
                      ? fmt::format("  DEVICE FAULT: {} (r + Enter or SIGUSR1 re-arms)", s.device_fault_reason)
                      : "");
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
    if (v.status.device_fault != seen.status.device_fault) {
      if (v.status.device_fault) {
        spdlog::error(
            "DEVICE FAULT: {}: torque 0, the remote holds the object. When the device is ready, re-arm: press r "
            "and Enter here, or kill -USR1 {}",
            v.status.device_fault_reason, ::getpid());
      } else {
        spdlog::info("device re-armed: the torque ramps up");
      }
    }
    if (v.status.rearms_refused != seen.status.rearms_refused) {
      spdlog::warn("re-arm refused, the device is not healthy: {}", v.status.device_fault_reason);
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

// The device and the station's parts on it; throws ConfigError with one line.
local::LocalParts prepare_device(const Options& o) {
  if (o.device.kind == "sim") return sim::prepare_simulated_local(o.ctl);
  if (o.device.kind != "phantom") throw ConfigError("--device must be sim or phantom, not '" + o.device.kind + "'");
#ifdef TELEMANIP_WITH_PHANTOM
  if (o.device.phantom_config.empty()) {
    throw ConfigError("--device phantom needs --phantom-config FILE.toml (devices/phantom/phantom.toml is an example)");
  }
  devices::PhantomOptions po{o.device.name, devices::load_phantom_config(o.device.phantom_config),
                             o.device.reset_encoders};
  local::LocalControlOptions ctl = o.ctl;
  auto& limit = ctl.station.controller.max_device_torque_nm;
  limit = std::min(limit, po.config.torque_limit_nm);  // the file's limit binds the controller too
  return local::prepare_local(ctl, std::make_unique<devices::PhantomDevice>(po));
#else
  throw ConfigError(
      "--device phantom: this local_station was built without the OpenHaptics SDK; install 3D Systems' OpenHaptics "
      "Developer Edition (HD/hd.h, libHD) and rebuild with -DTELEMANIP_PHANTOM=ON (README 'On a real PHANTOM')");
#endif
}

// A clean run, or what made it fail (exit 3).
RunOutcome outcome_of(const local::LocalStation& station, const protocol::LocalLink& link) {
  RunOutcome outcome{stop_requested() ? "signal" : "duration", {}};
  if (link.receiver().counters().accepted == 0) outcome.failures.push_back("the link never came up");
  if (station.device_errors() > 0) {
    outcome.failures.push_back(fmt::format("{} device faults latched ({} re-armed by the operator)",
                                           station.device_errors(), station.rearms()));
  }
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
// The servo callback's figures (device-clocked runs only).
JsonObject device_clock_json(const local::DeviceClockedRun& run) {
  JsonObject o;
  o.add("servo_steps", run.servo_steps())
      .add("main_thread_steps", run.main_steps())
      .add("callbacks_lost", run.callbacks_lost())
      .add("servo_starved_events", run.servo_starved())
      .add("servo_period_p50_us", run.servo_period().percentile_us(0.5))
      .add("servo_period_p99_us", run.servo_period().percentile_us(0.99))
      .add("servo_period_max_us", run.servo_period().max_s() * 1e6)
      .add("loss_detected_after_max_ms", run.loss_detection().max_s() * 1e3);
  return o;
}

RunResult loop_until_done(const Options& o, local::LocalParts& parts, protocol::LocalLink& link,
                          protocol::UdpTransport& transport, local::LocalStation& station, LocalConsole& console,
                          const console::FoxgloveServer* foxglove) {
  const auto period_ns = static_cast<std::int64_t>(1e9 / o.ctl.rate_hz);
  Snapshot<LoopView> snapshot;
  snapshot.publish(LoopView{});
  Reporters reporters(snapshot, o.run.duration_s);
  local::install_rearm_signal();
  local::TerminalRearmKey rearm_key;
  PeriodicReporter rearm_watch(std::chrono::milliseconds(20), [&station] {
    if (local::take_rearm_signal()) station.request_rearm();
  });
  const auto step = [&](std::int64_t tick_ns, std::int64_t now_ns) {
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
  };
  JsonObject summary;
  double ran_s = 0.0, lateness_p99_us = 0.0;
  if (auto* servo = dynamic_cast<local::ServoClockedDevice*>(parts.device.get())) {
    local::DeviceClockedRun run(o.run, period_ns, *servo);
    run.attach(link, transport);
    run.run(step);
    rearm_watch.stop();
    reporters.stop();
    parts.device->deactivate();
    ran_s = run.ran_s();
    lateness_p99_us = run.servo_period().percentile_us(0.99) - 1e-3 * static_cast<double>(period_ns);
    summary = station.summary(run.lateness(), run.overruns(), ran_s);
    summary.add("device_clock", device_clock_json(run));
  } else {
    RealtimeStationRun realtime(o.run, period_ns, transport.native_fd());
    realtime.attach(link, transport);
    realtime.run([&](std::int64_t now) { return link.receive_on_wakeup(now); }, step);
    rearm_watch.stop();
    reporters.stop();
    parts.device->write(0.0);
    parts.device->deactivate();
    ran_s = realtime.ran_s();
    lateness_p99_us = realtime.lateness().percentile_us(0.99);
    summary = station.summary(realtime.lateness(), realtime.overruns(), ran_s);
  }
  console.add_summary_to(summary);
  if (foxglove) summary.add("foxglove", foxglove->summary());
  return {std::move(summary), outcome_of(station, link), ran_s, lateness_p99_us};
}

// Assembly: everything is checked before anything is created, so a bad start leaves nothing
// behind; then the loop until --duration or a signal; then the summary.
int run(int argc, char** argv) {
  CommandLine cli{"local_station: haptic device + P+d controller (operator side)", "local_station"};
  Options o;
  OptionTable table;
  add_options(table, o);
  cli.add(table);
  if (int rc = cli.parse(argc, argv); rc >= 0) return rc;
  if (protocol::run_keygen_if_asked(o.sec)) return 0;

  if (o.remote.empty()) throw ConfigError("--remote ADDR:PORT is required");
  const Endpoint remote_ep = parse_endpoint(o.remote);
  const Endpoint bind_ep = parse_endpoint(o.bind, true);
  protocol::ChannelModel outgoing(protocol::parse_channel_spec(o.run.delay), 1);
  check_delay_bounds({{"delay", outgoing.max_delay_s(), "tbar-l", o.ctl.station.tbar_l_s}}, o.ctl.allow_unsafe_gains);
  local::LocalParts parts = prepare_device(o);
  const std::size_t shim_slots = protocol::shim_capacity_for(o.ctl.rate_hz, outgoing);
  auto key = protocol::resolve_key(o.sec, "local_station");
  const protocol::KeyWipeGuard wipe_key_on_exit(key);
  const auto console_options =
      console::finish_console_options(o.console, key ? key->data() : nullptr, key ? key->size() : 0);
  const auto foxglove_options =
      console::finish_foxglove_options(o.foxglove, key ? key->data() : nullptr, key ? key->size() : 0, "local_station");
  protocol::UdpTransport transport(bind_ep, remote_ep);
  prepare_log_dir(o.run.log_dir);
  protocol::Authenticator auth(key);
  protocol::wipe_key(key);  // the Authenticator holds the only copy now
  // A HELLO is resent once its WELCOME is overdue by the delay bounds; a session silent for
  // two such intervals is re-keyed (seamlessly: it stays live until the new one is).
  protocol::HandshakeConfig handshake = protocol::handshake_config(o.sec, protocol::Role::kInitiator);
  handshake.hello_retry_ns = protocol::hello_retry_for(parts.config.tbar_l_s + parts.config.tbar_r_s);
  handshake.rekey_after_silence_ns = 2 * handshake.hello_retry_ns;
  protocol::LocalLink link(auth, protocol::random_session_id(), std::move(outgoing), transport, false, shim_slots,
                           handshake);
  // Condition (3) is proven for delays up to the bounds only: later feedback is lost, not used
  // (unless the operator started beyond them on purpose).
  if (!o.ctl.allow_unsafe_gains) link.receiver().set_delay_bound(o.ctl.station.tbar_r_s);
  const RunFiles files = claim_run_files(o.run.log_dir, "local");              // never over an earlier run
  const auto foxglove = console::open_foxglove(foxglove_options);              // outlives the recording feeding it
  const auto recording = recording::open_recording(o.record, foxglove.get());  // outlives the recorder tapping into it
  CsvRecorder recorder(files.csv, column_names<local::LocalRow>());
  write_telemetry_schema<local::LocalRow>(files.schema, files.csv,
                                          local::local_schema_context(parts.config, parts.rate_hz));
  const auto columns = column_specs<local::LocalRow>();
  const recording::RecordedRows rows[] = {{"/local", columns, recorder, files.schema}};
  recording::record_rows(recording.get(), "local_station", rows, table.resolved());
  auto station_ptr = local::make_local(parts, link, &recorder);
  local::LocalStation& station = *station_ptr;
  local::record_local_events(recording.get(), station);
  log_start(o, parts, transport, auth);

  const auto& st = parts.config;
  LocalConsole console(console_options, {st.controller, st.tbar_l_s, st.tbar_r_s, o.ctl.rate_hz},
                       local::local_console_hello, local::local_console_frame);
  const int rc = finish_run("local_station", files, recorder,
                            loop_until_done(o, parts, link, transport, station, console, foxglove.get()));
  return recording::close_station_recording("local_station", recording.get(), o.record, files.summary, rc);
}

}  // namespace

int main(int argc, char** argv) {
  return run_guarded("local_station", [&] { return run(argc, argv); });
}
