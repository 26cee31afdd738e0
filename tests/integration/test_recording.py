#!/usr/bin/python3
"""--record FILE.mcap (issue #28, its first part) on the runner and on both real programs: each
recording reads in the specification's reference reader (@mcap/core under Node,
tools/mcap_check.mjs: streamed with every chunk CRC checked, and through its indexes), holds
one message per CSV row on /local and /remote, and its last message carries the values of the
CSV's last row; the run's schema is its "run" metadata. Skipped (exit 77) where Node or the
reference reader is missing."""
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
CHECK = os.path.join(ROOT, "tools", "mcap_check.mjs")
HAVE_READER = shutil.which("node") is not None and os.path.isdir(os.path.join(ROOT, "tools", "node", "node_modules",
                                                                              "@mcap"))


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
        self.assertEqual(read["metadata"], ["run"])
        self.assertTrue(read["indexed_agree"])
        self.assertEqual(read["statistics_messages"], read["messages"])
        # An existing file is never overwritten: the program stops at start with one line.
        r = subprocess.run([SIM, "--quiet", "--duration", "1", "--out", out + "2", "--record", path],
                           capture_output=True, text=True, timeout=60)
        self.assertEqual(r.returncode, 2)
        self.assertIn("--record", r.stderr)
        print(f"\nrunner: {read['messages']} messages in {read['chunks']} chunks, {os.path.getsize(path)} bytes for "
              f"20 s; CSVs {os.path.getsize(os.path.join(out, 'local.csv')) + os.path.getsize(os.path.join(out, 'remote.csv'))} bytes")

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
        self.assert_rows_recorded(reference_read(os.path.join(d, "local.mcap")), "/local", os.path.join(d, "local.csv"))
        self.assert_rows_recorded(reference_read(os.path.join(d, "remote.mcap")), "/remote",
                                  os.path.join(d, "remote.csv"))


if __name__ == "__main__":
    testmain.main()
