#!/usr/bin/python3
"""--foxglove ADDR:PORT (issue #28): both real programs serve their channels live over the
Foxglove WebSocket protocol, and the protocol's reference client (@foxglove/ws-protocol under
Node, tools/foxglove_check.mjs) connects, subscribes to every channel and receives each one.
Every advertised schema is a jsonschema object; the /local and /remote row messages it receives
equal the CSV rows of the same instants, and /local/device's 1 kHz messages carry the same
device angle and torque as the CSV rows at those ticks. A client without the token is refused
(401), a non-loopback --foxglove without a key stops the program with one line, and the runner
refuses --foxglove without --realtime. Skipped (exit 77) where Node or the client is missing."""
import bisect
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
from test_stations import LOCAL, REMOTE, BUILD, listening_port, wait_for_match  # noqa: E402
import testmain  # noqa: E402

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
SIM = os.path.join(BUILD, "sim", "telemanip_sim")
CHECK = os.path.join(ROOT, "tools", "foxglove_check.mjs")
HAVE_CLIENT = shutil.which("node") is not None and os.path.isdir(
    os.path.join(ROOT, "tools", "node", "node_modules", "@foxglove", "ws-protocol"))


def watch(url, seconds, keep):
    r = subprocess.run(["node", CHECK, url, str(seconds), ",".join(keep)], capture_output=True, text=True,
                       timeout=seconds + 60)
    return r.returncode, json.loads(r.stdout.strip().splitlines()[-1])


@unittest.skipUnless(HAVE_CLIENT, "node or @foxglove/ws-protocol (tools/node) missing: run scripts/install_deps.sh")
class Foxglove(unittest.TestCase):
    def assert_rows_match_csv(self, messages, csv_path, topic):
        rows = {round(r["t_s"] * 1e6): r for r in scenario.read_csv(csv_path)}
        self.assertGreater(len(messages), 10, topic)
        for _, msg in messages:
            row = rows[round(msg["t_s"] * 1e6)]
            for name, value in row.items():
                if isinstance(value, float) and math.isnan(value):
                    self.assertNotIn(name, msg)
                else:
                    self.assertAlmostEqual(msg[name], value, delta=1e-9 * max(1.0, abs(value)), msg=f"{topic} {name}")

    def test_both_programs_serve_every_channel_to_the_reference_client(self):
        with tempfile.TemporaryDirectory(prefix="telemanip_foxglove_") as d:
            key = os.path.join(d, "k.key")
            subprocess.run([LOCAL, "--keygen", key], check=True, stdout=subprocess.DEVNULL)
            rlog, llog = os.path.join(d, "remote.log"), os.path.join(d, "local.log")
            remote = subprocess.Popen([REMOTE, "--key-file", key, "--bind", "127.0.0.1:0", "--duration", "0",
                                       "--log-dir", d, "--foxglove", "127.0.0.1:0"],
                                      stdout=open(rlog, "w"), stderr=subprocess.STDOUT)
            local = None
            try:
                port = listening_port(rlog, remote)
                remote_url = wait_for_match(rlog, r"foxglove: (\S+)", remote).group(1)
                local = subprocess.Popen([LOCAL, "--key-file", key, "--remote", f"127.0.0.1:{port}", "--operator",
                                          "sine", "--duration", "9", "--log-dir", d, "--foxglove", "127.0.0.1:0"],
                                         stdout=open(llog, "w"), stderr=subprocess.STDOUT)
                local_url = wait_for_match(llog, r"foxglove: (\S+)", local).group(1)
                wait_for_match(rlog, r"grasp .*holding|HOLDING|holding", remote)
                rc_r, got_remote = watch(remote_url, 3, ["/remote"])
                rc_l, got_local = watch(local_url, 3, ["/local", "/local/device"])
                rc_bad, refused = watch(remote_url.split("?")[0], 1, [])
                local.wait(timeout=60)
            finally:
                if local and local.poll() is None:
                    local.kill()
                remote.send_signal(2)
                remote.wait(timeout=30)
            self.assertEqual((rc_r, rc_l), (0, 0), (got_remote, got_local))
            self.assertEqual(got_remote["server"], "remote_station")
            self.assertEqual(got_local["server"], "local_station")
            for got in (got_remote, got_local):
                for topic, ch in got["channels"].items():
                    self.assertTrue(ch["schemaOk"], topic)
                    self.assertEqual(ch["encoding"], "json")
            for topic in ("/remote", "/remote/tactile", "/remote/decision", "/remote/joints", "/remote/command_received",
                          "/remote/feedback_sent", "/remote/command_taken", "/remote/truth"):
                self.assertGreater(got_remote["counts"][topic], 0, topic)
            for topic in ("/local", "/local/device", "/local/controller", "/local/command_sent",
                          "/local/feedback_received"):
                self.assertGreater(got_local["counts"][topic], 0, topic)
            # 1 kHz live: about 3 s of device ticks
            self.assertGreater(got_local["counts"]["/local/device"], 2000)
            self.assert_rows_match_csv(got_remote["kept"]["/remote"], os.path.join(d, "remote.csv"), "/remote")
            self.assert_rows_match_csv(got_local["kept"]["/local"], os.path.join(d, "local.csv"), "/local")
            # The device channel at the CSV rows' instants (the CSV's t_s has 9 digits: 0.1 ms
            # here; the ticks are 1 ms apart): the same angle and torque.
            device = sorted((int(m["t_ns"]) * 1e-9, m) for _, m in got_local["kept"]["/local/device"])
            times = [t for t, _ in device]
            matched = 0
            for row in scenario.read_csv(os.path.join(d, "local.csv")):
                i = bisect.bisect_left(times, row["t_s"])
                # A late tick and the one that catches up can fall within 0.3 ms of each other
                # (a loaded machine): a row near two ticks is ambiguous and is not compared.
                near = [j for j in (i - 2, i - 1, i, i + 1) if 0 <= j < len(times) and abs(times[j] - row["t_s"]) < 3e-4]
                if len(near) != 1 or abs(times[near[0]] - row["t_s"]) >= 1.5e-4:
                    continue
                m = device[near[0]][1]
                matched += 1
                self.assertAlmostEqual(m["q_l_rad"], row["q_l_rad"], delta=1e-8)
                self.assertAlmostEqual(m["tau_device_nm"], row["tau_device_nm"], delta=1e-8)
            self.assertGreater(matched, 100)
            self.assertEqual(rc_bad, 1)
            self.assertIn("401", refused["error"])
            with open(os.path.join(d, "remote_summary.json")) as f:
                fox = json.load(f)["foxglove"]
            self.assertGreaterEqual(fox["clients_accepted"], 1)
            self.assertEqual(fox["unauthorized"], 1)
            self.assertGreater(fox["messages_sent"], 0)
            print(f"\nremote: {sum(got_remote['counts'].values())} messages in 3 s, local: "
                  f"{sum(got_local['counts'].values())}")

    def test_bad_foxglove_options_stop_the_program_at_start(self):
        r = subprocess.run([REMOTE, "--insecure", "--bind", "127.0.0.1:0", "--duration", "1", "--foxglove",
                            "0.0.0.0:0"], capture_output=True, text=True, timeout=60)
        self.assertEqual(r.returncode, 2)
        self.assertIn("--foxglove 0.0.0.0:0 is not a loopback address", r.stderr)
        with tempfile.TemporaryDirectory() as d:
            r = subprocess.run([SIM, "--quiet", "--duration", "1", "--out", d, "--foxglove", "127.0.0.1:0"],
                               capture_output=True, text=True, timeout=60)
        self.assertEqual(r.returncode, 2)
        self.assertIn("--foxglove needs --realtime", r.stderr)


if __name__ == "__main__":
    testmain.main()
