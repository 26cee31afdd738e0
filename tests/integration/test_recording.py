#!/usr/bin/python3
"""--record FILE.mcap (issue #28) on the runner and on both real programs: each recording reads
in the specification's reference reader (@mcap/core under Node, tools/mcap_check.mjs: streamed
with every chunk CRC checked, and through its indexes), holds one message per CSV row on
/local and /remote, and its last message carries the values of the CSV's last row; the run's
schema is its "run" metadata. Every event stream is whole: one message per Checker iteration
on /remote/tactile, /remote/joints and /remote/decision, per datagram received and message
sent on the link channels, per 1 kHz tick on /local/device, against the stations' own counts.
telemanip_replay re-makes every recorded decision exactly, on the runner (the default object,
and a hard one of friction 0.25 under the reach operator, which slips, learns its cone and
re-bases) and on the real programs; with --mu changed it shows decisions that differ.
Skipped (exit 77) where Node or the reference reader is missing."""
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(__file__))
import scenario  # noqa: E402
from test_stations import LOCAL, REMOTE, BUILD, listening_port  # noqa: E402
import testmain  # noqa: E402

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
SIM = os.path.join(BUILD, "sim", "telemanip_sim")
REPLAY = os.path.join(BUILD, "remote_station", "telemanip_replay")
PLOT_RUN = os.path.join(ROOT, "tools", "plot_run.py")
LAYOUT = os.path.join(ROOT, "docs", "layouts", "telemanip.foxglove-layout.json")
# Not a shipped object: a 36 mm box of friction 0.25, below the Checker's assumed 0.4, that
# slides under the reach operator (issue #24's hard case).
SLIPPERY_BOX = """description = "36 mm box, friction 0.25 (a test object)"
shape = "box"
size_mm = [36.0, 36.0, 36.0]
mass_kg = 0.08
friction = 0.25
"""
CHECK = os.path.join(ROOT, "tools", "mcap_check.mjs")
HAVE_READER = shutil.which("node") is not None and os.path.isdir(os.path.join(ROOT, "tools", "node", "node_modules",
                                                                              "@mcap"))


def replay(path, *options):
    """telemanip_replay's summary (JSON) of path with options."""
    with tempfile.NamedTemporaryFile(suffix=".json") as f:
        r = subprocess.run([REPLAY, path, "--summary", f.name, "--show", "3", *options], capture_output=True, text=True,
                           timeout=300)
        if r.returncode != 0:
            raise AssertionError(f"telemanip_replay failed: {r.stdout} {r.stderr}")
        print(r.stdout.strip())
        with open(f.name) as j:
            return json.load(j)


def reference_read(path):
    r = subprocess.run(["node", CHECK, path], capture_output=True, text=True, timeout=120)
    if r.returncode != 0:
        raise AssertionError(f"the reference reader refused {path}: {r.stdout} {r.stderr}")
    return json.loads(r.stdout)


@unittest.skipUnless(HAVE_READER, "node or @mcap/core (tools/node) missing: run scripts/install_deps.sh")
class Recording(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="telemanip_recording_")

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def assert_rows_recorded(self, read, topic, csv_path):
        rows = scenario.read_csv(csv_path)
        self.assertEqual(read["topics"][topic], len(rows), f"{topic}: messages against CSV rows")
        last, row = read["last"][topic], rows[-1]
        for name, value in row.items():
            if isinstance(value, float) and math.isnan(value):
                self.assertNotIn(name, last)  # JSON has no NaN: left out
            else:
                self.assertAlmostEqual(last[name], value, delta=1e-9 * max(1.0, abs(value)), msg=f"{topic} {name}")

    def test_the_runner_records_both_stations_rows(self):
        out = os.path.join(self.tmp.name, "runner")
        path = os.path.join(out, "run.mcap")
        os.makedirs(out)
        subprocess.run([SIM, "--quiet", "--duration", "20", "--out", out, "--record", path], check=True, timeout=300)
        read = reference_read(path)
        self.assert_rows_recorded(read, "/local", os.path.join(out, "local.csv"))
        self.assert_rows_recorded(read, "/remote", os.path.join(out, "remote.csv"))
        self.assertEqual(sorted(read["metadata"]), ["options", "remote_config", "run", "summaries"])
        # Written back as a run folder, the recording is the run's files byte for byte, and
        # plot_run.py reads it like a folder.
        exported = os.path.join(self.tmp.name, "runner_export")
        subprocess.run([REPLAY, path, "--export", exported, "--show", "0"], check=True, stdout=subprocess.DEVNULL,
                       timeout=120)
        for name in ("local.csv", "remote.csv", "local_schema.json", "remote_schema.json", "local_summary.json",
                     "remote_summary.json"):
            with open(os.path.join(out, name), "rb") as a, open(os.path.join(exported, name), "rb") as b:
                self.assertEqual(a.read(), b.read(), name)
        r = subprocess.run([REPLAY, path, "--export", exported], capture_output=True, text=True, timeout=120)
        self.assertEqual(r.returncode, 2)  # never over existing files
        self.assertIn("never overwrites", r.stderr)
        plotted = subprocess.run(["/usr/bin/python3", PLOT_RUN, path, "--no-figures"], capture_output=True, text=True,
                                 timeout=120, env={**os.environ, "TELEMANIP_BUILD": BUILD})
        self.assertEqual(plotted.returncode, 0, plotted.stderr)
        self.assertTrue(os.path.exists(os.path.join(out, "run_run", "summary.json")))
        self.assertTrue(read["indexed_agree"])
        self.assertEqual(read["statistics_messages"], read["messages"])
        # An existing file is never overwritten: the program stops at start with one line.
        r = subprocess.run([SIM, "--quiet", "--duration", "1", "--out", out + "2", "--record", path],
                           capture_output=True, text=True, timeout=60)
        self.assertEqual(r.returncode, 2)
        self.assertIn("--record", r.stderr)
        print(f"\nrunner: {read['messages']} messages in {read['chunks']} chunks, {os.path.getsize(path)} bytes for "
              f"20 s; CSVs {os.path.getsize(os.path.join(out, 'local.csv')) + os.path.getsize(os.path.join(out, 'remote.csv'))} bytes")

    def assert_remote_events_whole(self, read, summary):
        topics = read["topics"]
        iterations = summary["checker_iterations"]
        for topic in ("/remote/tactile", "/remote/joints", "/remote/decision"):
            self.assertEqual(topics[topic], iterations, topic)
        self.assertEqual(topics["/remote/command_received"], summary["packets"]["command_datagrams"])
        self.assertEqual(topics["/remote/feedback_sent"], summary["packets"]["feedback_sealed"])
        self.assertGreater(topics["/remote/command_taken"], 0)
        self.assertEqual(summary["recording"]["events_dropped"], 0)

    def assert_local_events_whole(self, read, summary, ticks):
        topics = read["topics"]
        self.assertEqual(topics["/local/device"], ticks)
        self.assertEqual(topics["/local/controller"], ticks)
        self.assertEqual(topics["/local/command_sent"], summary["packets"]["commands_sealed"])
        self.assertEqual(topics["/local/feedback_received"], summary["packets"]["feedback_datagrams"])
        self.assertEqual(summary["recording"]["events_dropped"], 0)

    def assert_layout_resolves(self, read):
        """Every series and image of the shipped layout names a topic of the recording and a field
        of that topic's messages."""
        with open(LAYOUT) as f:
            layout = json.load(f)
        paths = [p["value"] for c in layout["configById"].values() for p in c.get("paths", [])]
        self.assertGreater(len(paths), 10)
        for p in paths:
            topic, _, field = p.rpartition(".")
            self.assertIn(topic, read["last"], p)
            self.assertIn(field, read["last"][topic], p)
        self.assertGreater(read["topics"]["/remote/pads_image"], 0)
        self.assertEqual(read["last"]["/remote/pads_image"]["width"], 13)

    def assert_replays_exactly(self, path, summary):
        r = replay(path)
        self.assertEqual(r["iterations"], summary["checker_iterations"])
        self.assertEqual(r["iteration_gaps"], 0)
        self.assertEqual(r["unreadable_messages"], 0)
        self.assertEqual(r["iterations_differing"], 0, r["differing_fields"])
        return r

    def run_recorded(self, name, *options, duration=20):
        out = os.path.join(self.tmp.name, name)
        path = os.path.join(out, "run.mcap")
        os.makedirs(out)
        subprocess.run([SIM, "--quiet", "--duration", str(duration), "--out", out, "--record", path, *options],
                       check=True, timeout=300)
        summaries = []
        for station in ("local", "remote"):
            with open(os.path.join(out, f"{station}_summary.json")) as f:
                summaries.append(json.load(f))
        return path, reference_read(path), summaries[0], summaries[1]

    def test_the_runner_records_every_stream_and_replays_every_decision(self):
        path, read, local, remote = self.run_recorded("streams")
        self.assert_remote_events_whole(read, remote)
        self.assert_local_events_whole(read, local, 20 * 1000)
        self.assertEqual(read["topics"]["/remote/truth"], remote["checker_iterations"])  # simulation: the truth too
        self.assertGreaterEqual(read["topics"]["/remote/grasp_state"], 3)  # closing (the first), raising, holding
        self.assertEqual(read["last"]["/remote/grasp_state"]["name"], "holding")
        self.assert_replays_exactly(path, remote)
        self.assert_layout_resolves(read)
        # Options changed: an assumed friction of 0.2 narrows the cone, and the replay says
        # which decisions would have been B = 1 (or not) on the states the run went through.
        changed = replay(path, "--mu", "0.2")
        self.assertEqual(changed["iterations"], remote["checker_iterations"])
        self.assertGreater(changed["b_differing"], 0)
        self.assertIn("alpha_rad", changed["differing_fields"])

    def test_a_sliding_grasp_with_a_wave_port_replays_every_decision(self):
        obj = os.path.join(self.tmp.name, "box36_mu025.toml")
        with open(obj, "w") as f:
            f.write(SLIPPERY_BOX)
        path, read, local, remote = self.run_recorded("sliding", "--object", obj, "--operator", "reach", "--controller",
                                                      "wave", "--seed", "7")
        self.assert_remote_events_whole(read, remote)
        self.assert_local_events_whole(read, local, 20 * 1000)
        # The hard case is hard: the detector fired, so the replay re-made the slip's B, the
        # learned cone and the re-based estimate too.
        self.assertGreater(remote["grasp"]["slip"]["alarms"], 0)
        self.assert_replays_exactly(path, remote)

    def test_both_real_programs_record_their_rows(self):
        d = os.path.join(self.tmp.name, "stations")
        os.makedirs(d)
        key = os.path.join(d, "k.key")
        subprocess.run([LOCAL, "--keygen", key], check=True, stdout=subprocess.DEVNULL)
        rlog = os.path.join(d, "remote.log")
        remote = subprocess.Popen([REMOTE, "--key-file", key, "--bind", "127.0.0.1:0", "--object", "ellipsoid_25x18",
                                   "--duration", "0", "--log-dir", d, "--record", os.path.join(d, "remote.mcap")],
                                  stdout=open(rlog, "w"), stderr=subprocess.STDOUT)
        try:
            port = listening_port(rlog, remote)
            subprocess.run([LOCAL, "--key-file", key, "--remote", f"127.0.0.1:{port}", "--operator", "hold",
                            "--duration", "6", "--log-dir", d, "--record", os.path.join(d, "local.mcap")],
                           check=True, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT, timeout=60)
        finally:
            remote.send_signal(2)
            remote.wait(timeout=30)
        self.assertEqual(remote.returncode, 0)
        local_read = reference_read(os.path.join(d, "local.mcap"))
        remote_read = reference_read(os.path.join(d, "remote.mcap"))
        self.assert_rows_recorded(local_read, "/local", os.path.join(d, "local.csv"))
        self.assert_rows_recorded(remote_read, "/remote", os.path.join(d, "remote.csv"))
        with open(os.path.join(d, "local_summary.json")) as f:
            local_summary = json.load(f)
        with open(os.path.join(d, "remote_summary.json")) as f:
            remote_summary = json.load(f)
        self.assert_local_events_whole(local_read, local_summary, local_summary["station_steps"])
        self.assert_remote_events_whole(remote_read, remote_summary)
        self.assert_replays_exactly(os.path.join(d, "remote.mcap"), remote_summary)


if __name__ == "__main__":
    testmain.main()
