// telemanip_replay FILE.mcap [options]: the remote's Checker, estimator and grasp logic re-run
// offline on a recording (--record of remote_station or telemanip_sim), and where its
// decisions differ from the recorded ones: iteration, field, recorded, replayed. With the
// recorded configuration (the default) a recording of the same build reproduces every
// decision; with options changed (--mu, --fd, --dgamma-deg, --tanh-scale, ... any of the
// remote's control options) or by a changed build it shows what would have been decided.
// --export DIR also writes the recording's rows back as a run folder (export_rows.hpp); a
// recording of a local station has nothing to replay and can only be exported.
// --console ADDR:PORT plays the recording into the operator console at --speed (1x) instead.
// Exit 0 after a replay (whatever it found), 2 on bad options or a file it cannot read.
#include <spdlog/spdlog.h>

#include <cstdio>
#include <fstream>

#include "console_replay.hpp"
#include "export_rows.hpp"
#include "replay.hpp"
#include "telemanip/common/command_line.hpp"
#include "telemanip/common/config_error.hpp"
#include "telemanip/common/json_writer.hpp"
#include "telemanip/common/option_table.hpp"
#include "telemanip/console/console_options.hpp"
#include "telemanip/protocol/scheme_ports.hpp"
#include "telemanip/remote/remote_options.hpp"

using namespace telemanip;

namespace {

struct Options {
  std::string recording;
  std::string diff_csv, summary_json, export_dir;
  int show = 20;
  double speed = 1.0;
  console::ConsoleCli console;
  remote::RemoteControlOptions ctl;
};

void add_options(OptionTable& t, Options& o) {
  t.group("telemanip_replay");
  t.text("--diff", o.diff_csv, "FILE.csv", "write every differing field: iteration,t_s,field,recorded,replayed");
  t.text("--summary", o.summary_json, "FILE.json", "write the replay's figures as JSON");
  t.text("--export", o.export_dir, "DIR",
         "write the recording's rows back as a run folder (local.csv, remote.csv, schemas, summaries) for "
         "tools/plot_run.py");
  t.integer("--show", o.show, "lines", Range::at_least(0), "differences printed (the first ones)");
  t.number("--speed", o.speed, "x", Range::closed(0.05, 100), "--console: times real time the recording is played at");
  remote::add_remote_control_options(t, o.ctl);
  protocol::add_scheme_port_options(t, o.ctl.station.ports);
  console::add_console_options(t, o.console);
}

// The replay's figures, for --summary and the tests.
JsonObject summary_json(const std::string& path, const remote::ReplayResult& r) {
  JsonObject fields;
  for (const auto& [name, n] : r.by_field) fields.add(name, n);
  JsonObject o;
  o.add("recording", path)
      .add("iterations", r.iterations)
      .add("iterations_differing", r.iterations_differing)
      .add("b_differing", r.b_differing)
      .add("first_differing_iteration", r.first_differing_iteration)
      .add("commands_taken", r.commands_taken)
      .add("iteration_gaps", r.iteration_gaps)
      .add("unreadable_messages", r.unreadable)
      .add("differing_fields", fields);
  return o;
}

std::string csv_field(const std::string& s) {
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

int run(int argc, char** argv) {
  CommandLine cli{"telemanip_replay: the remote's decisions re-made from a recording (--record), and where they differ",
                  "telemanip_replay", false};
  Options o;
  // The recorded configuration is every option's default, so the file comes first.
  const bool asks_help = argc < 2 || argv[1][0] == '-';
  bool replayable = false;
  if (!asks_help) {
    o.recording = argv[1];
    if (const auto cfg = remote::recorded_remote_config_if_any(o.recording)) {
      o.ctl.station = *cfg;
      replayable = true;
    }
  }
  OptionTable table;
  add_options(table, o);
  cli.add(table);
  std::string positional;
  cli.positional("recording", positional, "FILE.mcap: a recording of remote_station or telemanip_sim (first)");
  if (int rc = cli.parse(argc, argv); rc >= 0) return rc;
  if (o.recording.empty()) throw ConfigError("telemanip_replay: give the recording first: telemanip_replay FILE.mcap");

  if (const auto console_options = console::finish_console_options(o.console, nullptr, 0)) {
    const auto played = remote::replay_into_console(o.recording, *console_options, o.speed);
    std::printf("telemanip_replay: played %.1f s into the console (%llu views, %llu frames sent)\n", played.played_s,
                static_cast<unsigned long long>(played.frames), static_cast<unsigned long long>(played.frames_sent));
    return 0;
  }
  if (!o.export_dir.empty()) {
    for (const auto& f : remote::export_rows(o.recording, o.export_dir))
      std::printf("telemanip_replay: wrote %s\n", f.c_str());
    if (!replayable) return 0;
  }
  if (!replayable) remote::recorded_remote_config(o.recording);  // says why, in one line
  const auto r = remote::replay_recording(o.recording, o.ctl.station);
  std::printf(
      "telemanip_replay: %llu iterations, %llu with a different decision (B in %llu), %llu commands taken%s\n",
      static_cast<unsigned long long>(r.iterations), static_cast<unsigned long long>(r.iterations_differing),
      static_cast<unsigned long long>(r.b_differing), static_cast<unsigned long long>(r.commands_taken),
      r.iteration_gaps ? fmt::format(", {} iterations missing from the recording", r.iteration_gaps).c_str() : "");
  if (!r.by_field.empty()) {
    std::string fields;
    for (std::size_t i = 0; i < r.by_field.size() && i < 12; ++i)
      fields += fmt::format("{}{} {}", i ? ", " : "", r.by_field[i].first, r.by_field[i].second);
    std::printf("  fields that differ (iterations): %s%s\n", fields.c_str(), r.by_field.size() > 12 ? ", ..." : "");
  }
  int shown = 0;
  for (const auto& d : r.differences) {
    if (shown++ >= o.show) break;
    std::printf("  iteration %llu (t %.3f s)  %s: %s -> %s\n", static_cast<unsigned long long>(d.iteration), d.t_s,
                d.field.c_str(), d.recorded.c_str(), d.replayed.c_str());
  }
  if (!o.diff_csv.empty()) {
    std::ofstream csv(o.diff_csv);
    csv << "iteration,t_s,field,recorded,replayed\n";
    for (const auto& d : r.differences)
      csv << d.iteration << ',' << fmt::format("{:.3f}", d.t_s) << ',' << d.field << ',' << csv_field(d.recorded) << ','
          << csv_field(d.replayed) << '\n';
    if (!csv) throw ConfigError(o.diff_csv + ": cannot be written");
  }
  if (!o.summary_json.empty()) write_text_file_atomically(o.summary_json, summary_json(o.recording, r).str(1) + "\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return run_guarded("telemanip_replay", [&] { return run(argc, argv); });
}
