// telemanip_sim: both stations in one process on a virtual clock. The same LocalStation,
// RemoteStation, controller, Checker, estimator, tactile and MuJoCo hand code as the two
// binaries, built by the same make_local/make_remote, the same link code (sender, shim,
// receiver with AEAD and replay checks) over an in-memory pipe instead of UDP; deterministic
// for a seed and much faster than real time.
#include <spdlog/spdlog.h>

#include <chrono>
#include <memory>
#include <optional>
#include <thread>

#include "telemanip/common/clock.hpp"
#include "telemanip/common/command_line.hpp"
#include "telemanip/common/config_error.hpp"
#include "telemanip/common/json_writer.hpp"
#include "telemanip/common/periodic_reporter.hpp"
#include "telemanip/common/run_files.hpp"
#include "telemanip/common/snapshot.hpp"
#include "telemanip/console/console_options.hpp"
#include "telemanip/console/foxglove_server.hpp"
#include "telemanip/local/local_assembly.hpp"
#include "telemanip/local/local_console.hpp"
#include "telemanip/local/local_recording.hpp"
#include "telemanip/local/local_telemetry.hpp"
#include "telemanip/protocol/memory_transport.hpp"
#include "telemanip/protocol/scheme_ports.hpp"
#include "telemanip/recording/mcap_recording.hpp"
#include "telemanip/remote/remote_assembly.hpp"
#include "telemanip/remote/remote_console.hpp"
#include "telemanip/remote/remote_recording.hpp"
#include "telemanip/remote/remote_telemetry.hpp"
#include "telemanip/sim/simulated_local.hpp"
#include "telemanip/sim/simulated_remote.hpp"

using namespace telemanip;

namespace {

struct Options {
  std::string delay_l2r = "paper", delay_r2l = "paper", out_dir = "sim_out", record;
  double duration_s = 60.0;
  std::uint64_t seed = 1;
  bool quiet = false, realtime = false, profile = false;
  local::LocalControlOptions lctl;
  remote::RemoteControlOptions rctl;
  sim::SimulatedHandOptions hand;
  console::ConsoleCli console;
  console::FoxgloveCli foxglove;
};

void add_options(OptionTable& t, Options& o) {
  t.group("telemanip_sim");
  t.text("--delay-l2r", o.delay_l2r, "SPEC", "channel local->remote (see README)");
  t.text("--delay-r2l", o.delay_r2l, "SPEC", "channel remote->local");
  t.number("--duration", o.duration_s, "s", Range::positive(), "virtual run time");
  t.count("--seed", o.seed, "seed for the channel models (unless a spec sets its own) and tactile noise");
  t.text("--out", o.out_dir, "DIR", "run folder: local.csv, remote.csv, their schemas and both summaries");
  t.text("--record", o.record, "FILE.mcap",
         "record the run in an MCAP file (never overwritten): every stream (the rows, the datagrams, the tactile "
         "frames, the Checker's decisions, the device at 1 kHz), the configuration and the summaries; "
         "telemanip_replay re-runs the Checker on it");
  t.flag("--quiet", o.quiet, "no progress line");
  t.flag("--realtime", o.realtime, "pace the virtual clock at 1x real time (for --console: watch a run as it happens)");
  t.flag("--profile", o.profile,
         "time each part of a step (local station, physics and its MuJoCo stages, remote station) into the summary; "
         "the clock reads cost a few % of the speed");
  local::add_local_control_options(t, o.lctl);
  remote::add_remote_control_options(t, o.rctl);
  sim::add_simulated_hand_options(t, o.hand);
  protocol::add_scheme_port_options(t, o.lctl.station.controller.ports);  // once: both halves take it
  console::add_console_options(t, o.console);
  console::add_foxglove_options(t, o.foxglove);
}

protocol::ChannelSpec seeded(const std::string& text, std::uint64_t seed) {
  auto spec = protocol::parse_channel_spec(text);
  if (!spec.seed_given) spec.seed = seed;
  return spec;
}

// Both stations, their links over one in-memory pipe, and their recorders.
struct Stations {
  Stations(const Options& o, local::LocalParts local, remote::RemoteParts remote, protocol::ChannelModel l2r,
           protocol::ChannelModel r2l, std::size_t shim_slots)
      : local_parts(std::move(local)),
        remote_parts(std::move(remote)),
        auth(fixed_key()),
        local_link(auth, 0x1111, std::move(l2r), pipe.a(), false, shim_slots),
        remote_link(auth, 0x2222, std::move(r2l), pipe.b(), false),
        local_csv(o.out_dir + "/local.csv", column_names<local::LocalRow>(), CsvRecorder::Mode::kSynchronous),
        remote_csv(o.out_dir + "/remote.csv", column_names<remote::RemoteRow>(), CsvRecorder::Mode::kSynchronous),
        local_station(local::make_local(local_parts, local_link, &local_csv)),
        remote_station(remote::make_remote(remote_parts, remote_link, &remote_csv)) {
    // The handshake runs in process before t = 0 (the stations run it over the network):
    // session keys differ run to run, what they carry does not, so runs are reproducible.
    protocol::establish_in_process(local_link.channel(), remote_link.channel(), 0);
    // The delay bounds as the programs enforce them (both off beyond them on purpose).
    if (!o.lctl.allow_unsafe_gains) {
      local_link.receiver().set_delay_bound(o.lctl.station.tbar_r_s);
      remote_link.receiver().set_delay_bound(o.lctl.station.tbar_l_s);
    }
    write_telemetry_schema<local::LocalRow>(o.out_dir + "/local_schema.json", local_csv.path(),
                                            local::local_schema_context(local_parts.config, o.lctl.rate_hz));
    write_telemetry_schema<remote::RemoteRow>(o.out_dir + "/remote_schema.json", remote_csv.path(),
                                              remote::remote_schema_context(*remote_station, remote_parts.object_name));
  }
  // The link code path is the real one, AEAD included, with a fixed key.
  static protocol::Key fixed_key() {
    protocol::Key key{};
    key.fill(0x5a);
    return key;
  }

  local::LocalParts local_parts;
  remote::RemoteParts remote_parts;
  protocol::Authenticator auth;
  protocol::MemoryPipe pipe;
  protocol::LocalLink local_link;
  protocol::RemoteLink remote_link;
  CsvRecorder local_csv, remote_csv;
  std::unique_ptr<local::LocalStation> local_station;
  std::unique_ptr<remote::RemoteStation> remote_station;
};

// The console shows both stations: each WebSocket message is a JSON array of the local and the
// remote message. Virtual time maps to CLOCK_REALTIME from the start (--realtime paces it).
struct BothConsoles {
  BothConsoles(const console::ConsoleOptions& options, const Options& o, const Stations& s, std::int64_t start_ns)
      : local_config{s.local_parts.config.controller, s.local_parts.config.tbar_l_s, s.local_parts.config.tbar_r_s,
                     o.lctl.rate_hz},
        remote_config{s.remote_parts.object_name, s.remote_station->f_d_n(), s.remote_station->force_band_n(),
                      s.remote_station->alpha_rad(), s.local_parts.config.tbar_r_s},
        unix_offset_ns(realtime_now_ns() - start_ns),
        server(options,
               "[" + local::local_console_hello(local_config) + "," + remote::remote_console_hello(remote_config) + "]",
               [this] {
                 return "[" + local::local_console_frame(local_view.read(), local_config, unix_offset_ns) + "," +
                        remote::remote_console_frame(remote_view.read(), remote_config, unix_offset_ns) + "]";
               }) {
    spdlog::info("console: {}", server.url());
  }
  void publish_local(std::int64_t now, const Stations& s) {
    const auto& st = *s.local_station;
    local_view.publish(local::LocalConsoleView{now, st.start_ns(), st.status(), s.local_link.receiver().newest(),
                                               s.local_link.receiver().counters(), st.link_lost_events(),
                                               st.controller_faults()});
  }
  void publish_remote(std::int64_t now, const Stations& s) {
    const auto& st = *s.remote_station;
    remote_view.publish(remote::RemoteConsoleView{now, st.start_ns(), st.status(), st.last_reading(),
                                                  s.remote_link.receiver().counters(), st.safe_stops(),
                                                  st.hand_errors()});
  }

  Snapshot<local::LocalConsoleView> local_view;
  Snapshot<remote::RemoteConsoleView> remote_view;
  const local::LocalConsoleConfig local_config;
  const remote::RemoteConsoleConfig remote_config;
  const std::int64_t unix_offset_ns;
  console::ConsoleServer server;
};

// Wall time per part of a step (--profile) [s].
struct StepProfile {
  double local_s = 0, physics_s = 0, remote_station_s = 0;
};

// Each station ticks on its own period of a virtual clock that starts at 1 s: the local one at
// --rate-hz, the remote's servo at Delta_r1. Returns the wall time it took [s].
double run_virtual_time(const Options& o, Stations& s, BothConsoles* consoles, std::int64_t start,
                        StepProfile* profile) {
  using Clock = std::chrono::steady_clock;
  auto timed = [&](double* acc, auto&& f) {
    if (!profile) return f();
    const auto t0 = Clock::now();
    f();
    *acc += std::chrono::duration<double>(Clock::now() - t0).count();
  };
  const std::int64_t end = start + s_to_ns(o.duration_s);
  const std::int64_t local_period = static_cast<std::int64_t>(1e9 / o.lctl.rate_hz);
  const std::int64_t servo_period = s_to_ns(remote::kServoPeriodS);
  std::int64_t next_local = start, next_servo = start;
  std::atomic<double> progress_s{0.0};
  const auto wall_start = std::chrono::steady_clock::now();
  std::unique_ptr<PeriodicReporter> progress;
  if (!o.quiet) {
    progress = std::make_unique<PeriodicReporter>(std::chrono::milliseconds(1000), [&] {
      spdlog::info("[sim] {:.0f}/{:.0f} s virtual", progress_s.load(), o.duration_s);
    });
  }
  while (true) {
    const std::int64_t now = std::min(next_local, next_servo);
    if (now >= end) break;
    if (o.realtime) std::this_thread::sleep_until(wall_start + std::chrono::nanoseconds(now - start));
    if (now == next_local) {
      timed(profile ? &profile->local_s : nullptr,
            [&] { local::step_local(s.local_parts, *s.local_station, now); });  // the tick, then the device's period
      next_local += local_period;
      if (consoles) consoles->publish_local(now, s);
    }
    if (now == next_servo) {
      // The simulated hand's physics first, then the station (remote::step_remote).
      if (profile) {  // remote::step_remote's two parts, timed apart
        timed(&profile->physics_s, [&] { s.remote_parts.simulation->step(now); });
        timed(&profile->remote_station_s, [&] { s.remote_station->step(now); });
      } else {
        remote::step_remote(s.remote_parts, *s.remote_station, now);
      }
      next_servo += servo_period;
      progress_s.store(ns_to_s(now - start));
      if (consoles) consoles->publish_remote(now, s);
    }
  }
  if (progress) progress->stop();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
}

JsonObject profile_summary(const StepProfile& p, const Stations& s, double wall_s) {
  JsonObject j;
  j.add("wall_s", wall_s).add("local_station_s", p.local_s).add("physics_s", p.physics_s);
  if (const auto* hand = dynamic_cast<const sim::MujocoHand*>(s.remote_parts.simulation)) {
    const auto m = hand->stage_seconds();
    j.add("mujoco_step_s", m.step)
        .add("mujoco_collision_s", m.collision)
        .add("mujoco_make_constraint_s", m.make_constraint)
        .add("mujoco_project_constraint_s", m.project_constraint)
        .add("mujoco_solver_s", m.solver)
        .add("mujoco_kinematics_s", m.kinematics)
        .add("mujoco_velocity_s", m.velocity)
        .add("tactile_and_truth_s", p.physics_s - m.step);  // the hand's own work around mj_step
  }
  j.add("remote_station_s", p.remote_station_s)
      .add("loop_and_console_s", wall_s - p.local_s - p.physics_s - p.remote_station_s);
  return j;
}

void write_summaries(const Options& o, Stations& s, double wall_s, std::optional<JsonObject> console_summary,
                     const StepProfile* profile) {
  s.local_csv.close();
  s.remote_csv.close();
  const LatencyHistogram no_lateness;  // virtual time: every tick is on time
  JsonObject lsum = s.local_station->summary(no_lateness, 0, o.duration_s);
  JsonObject rsum = s.remote_station->summary(no_lateness, 0, o.duration_s);
  JsonObject sim;
  sim.add("virtual_s", o.duration_s)
      .add("wall_s", wall_s)
      .add("x_real_time", o.duration_s / wall_s)
      .add("seed", o.seed);
  if (const auto* hand = dynamic_cast<const sim::MujocoHand*>(s.remote_parts.simulation)) {
    const auto pairs = hand->pad_pair_counts();
    sim.add("pad_pairs_analytic", pairs.analytic).add("pad_pairs_mujoco", pairs.mujoco);
  }
  if (profile) sim.add("profile", profile_summary(*profile, s, wall_s));
  lsum.add("virtual_time", sim);
  rsum.add("virtual_time", sim);
  if (console_summary) lsum.add("console", *console_summary);
  write_text_file_atomically(o.out_dir + "/local_summary.json", lsum.str() + "\n");
  write_text_file_atomically(o.out_dir + "/remote_summary.json", rsum.str() + "\n");
}

int run(int argc, char** argv) {
  CommandLine cli{"telemanip_sim: both stations, the MuJoCo hand and the channel in one process, virtual time",
                  "telemanip_sim"};
  Options o;
  OptionTable table;
  add_options(table, o);
  cli.add(table);
  if (int rc = cli.parse(argc, argv); rc >= 0) return rc;

  protocol::ChannelModel l2r(seeded(o.delay_l2r, o.seed), 1), r2l(seeded(o.delay_r2l, o.seed + 1000), 2);
  check_delay_bounds({{"delay-l2r", l2r.max_delay_s(), "tbar-l", o.lctl.station.tbar_l_s},
                      {"delay-r2l", r2l.max_delay_s(), "tbar-r", o.lctl.station.tbar_r_s}},
                     o.lctl.allow_unsafe_gains);
  o.hand.params.seed = o.seed;
  o.rctl.station.ports = o.lctl.station.controller.ports;
  auto local_parts = sim::prepare_simulated_local(o.lctl);
  auto remote_parts = sim::prepare_simulated_remote(o.rctl, o.hand);
  // No key is configured for the runner: its console is loopback-only and needs no token.
  const auto console_options = console::finish_console_options(o.console, nullptr, 0);
  if (console_options && !o.realtime)
    throw ConfigError("--console needs --realtime (otherwise the run is over in seconds)");
  const auto foxglove_options = console::finish_foxglove_options(o.foxglove, nullptr, 0, "telemanip_sim");
  if (foxglove_options && !o.realtime)
    throw ConfigError("--foxglove needs --realtime (otherwise the run is over in seconds)");
  prepare_log_dir(o.out_dir);
  const std::size_t shim_slots = protocol::shim_capacity_for(o.lctl.rate_hz, l2r);
  const auto foxglove = console::open_foxglove(foxglove_options);              // outlives the recording feeding it
  const auto recording = recording::open_recording(o.record, foxglove.get());  // outlives the recorders tapping into it
  Stations stations(o, std::move(local_parts), std::move(remote_parts), std::move(l2r), std::move(r2l), shim_slots);
  // --record: the same rows as the CSVs, tapped on their way to them, and the schemas beside them.
  const auto local_columns = column_specs<local::LocalRow>();
  const auto remote_columns = column_specs<remote::RemoteRow>();
  const recording::RecordedRows rows[] = {
      {"/local", local_columns, stations.local_csv, o.out_dir + "/local_schema.json"},
      {"/remote", remote_columns, stations.remote_csv, o.out_dir + "/remote_schema.json"}};
  recording::record_rows(recording.get(), "telemanip_sim", rows, table.resolved());
  // Virtual time has no deadline: a full queue waits, so the recording is whole and the same
  // on every run. Paced at real time it drops and counts, like the real programs.
  const auto policy = o.realtime ? EventQueue::FullPolicy::kDrop : EventQueue::FullPolicy::kWait;
  local::record_local_events(recording.get(), *stations.local_station, policy);
  remote::record_remote_events(recording.get(), *stations.remote_station, policy);

  const std::int64_t start = kNsPerSecond;
  std::unique_ptr<BothConsoles> consoles;
  if (console_options) consoles = std::make_unique<BothConsoles>(*console_options, o, stations, start);
  StepProfile profile;
  if (o.profile) sim::MujocoHand::enable_stage_timers();
  const double wall_s = run_virtual_time(o, stations, consoles.get(), start, o.profile ? &profile : nullptr);
  std::optional<JsonObject> console_summary;
  if (consoles) console_summary = consoles->server.summary();
  consoles.reset();
  write_summaries(o, stations, wall_s, console_summary, o.profile ? &profile : nullptr);
  if (foxglove) spdlog::info("telemanip_sim: foxglove {}", foxglove->summary().str());
  if (recording) {
    const std::string summaries[] = {o.out_dir + "/local_summary.json", o.out_dir + "/remote_summary.json"};
    recording::record_summaries(recording.get(), summaries);
    if (!recording->close()) {
      spdlog::error("telemanip_sim: writing the recording {} failed", o.record);
      return kExitRunFailed;
    }
    const auto c = recording->counts();
    spdlog::info("telemanip_sim: recorded {} rows in {} chunks, {} bytes -> {}", c.messages, c.chunks, c.bytes_written,
                 o.record);
  }
  spdlog::info("telemanip_sim: {:.0f} s of '{}' with '{}' in {:.2f} s wall ({:.0f}x real time) -> {}", o.duration_s,
               o.lctl.operator_profile, stations.remote_parts.object_name, wall_s, o.duration_s / wall_s, o.out_dir);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return run_guarded("telemanip_sim", [&] { return run(argc, argv); });
}
