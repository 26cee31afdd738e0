#!/usr/bin/python3
"""Integration: the Python operator client (clients/python, written from docs/PROTOCOL.md)
against the real remote_station over keyed UDP on localhost: issue #31's must-hold. The sine
example runs 30 s at 200 Hz; every command must be accepted, the remote's gamma^l must be the
value of the command it held at each row, and every feedback must decode."""
import bisect
import csv
import json
import math
import os
import subprocess
import sys
import tempfile
import time
import unittest

sys.path.insert(0, os.path.dirname(__file__))
import testmain  # noqa: E402
import scenario  # noqa: E402
from test_stations import listening_port  # noqa: E402

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
BUILD = os.environ.get("TELEMANIP_BUILD", os.path.join(ROOT, "build"))
REMOTE = os.path.join(BUILD, "remote_station", "remote_station")
SINE = os.path.join(ROOT, "clients", "python", "examples", "sine_operator.py")
sys.path.insert(0, os.path.join(ROOT, "clients", "python"))  # imported by the tests, after setUp's nacl check
DURATION_S, RATE_HZ = 30.0, 200.0


class PythonClient(unittest.TestCase):
    def setUp(self):
        try:
            import nacl  # noqa: F401
        except ImportError:
            self.skipTest("python3-nacl is not installed")
        self.tmp = tempfile.TemporaryDirectory(prefix="telemanip_pyclient_")
        self.addCleanup(self.tmp.cleanup)
        self.key = os.path.join(self.tmp.name, "link.key")
        subprocess.run([REMOTE, "--keygen", self.key], check=True, stdout=subprocess.DEVNULL)

    def start_remote(self, run, bind="127.0.0.1:0"):
        """A keyed remote_station logging into its own folder; returns (process, folder, port)."""
        folder = os.path.join(self.tmp.name, run)
        os.makedirs(folder)
        log = os.path.join(folder, "remote.log")
        with open(log, "w") as out:
            proc = subprocess.Popen([REMOTE, "--key-file", self.key, "--bind", bind, "--object", "box40", "--duration",
                                     "0", "--log-dir", folder], stdout=out, stderr=subprocess.STDOUT)
        return proc, folder, listening_port(log, proc)

    @staticmethod
    def stop(remote):
        remote.send_signal(2)
        remote.wait(timeout=20)

    def test_the_sine_example_is_accepted_whole_and_followed_exactly(self):
        remote, d, port = self.start_remote("sine")
        try:
            client = subprocess.run([sys.executable, SINE, "--remote", f"127.0.0.1:{port}", "--key-file", self.key,
                                     "--rate-hz", str(RATE_HZ), "--duration", str(DURATION_S), "--log",
                                     os.path.join(d, "sent.csv")],
                                    capture_output=True, text=True, timeout=DURATION_S + 60)
        finally:
            self.stop(remote)
        self.assertEqual(client.returncode, 0, client.stderr)
        with open(os.path.join(d, "sent.csv")) as f:
            rows = list(csv.DictReader(f))
        sent = [(int(r["monotonic_ns"]), float(r["gamma_rad"])) for r in rows if r["kind"] == "command"]
        feedback = [r for r in rows if r["kind"] == "feedback"]
        counters = client.stdout.strip().splitlines()[-1]
        with open(os.path.join(d, "remote_summary.json")) as f:
            packets = json.load(f)["packets"]
        # Every command the client sent was accepted, and nothing was rejected either way.
        self.assertGreater(len(sent), 0.9 * DURATION_S * RATE_HZ)
        self.assertEqual(packets["command_accepted"], len(sent), packets)
        self.assertEqual(packets["command_rejected"], 0, packets)
        self.assertNotIn("rejected_", counters)
        # Feedback decoded every time: the remote's 100/s while the client listened.
        self.assertGreater(len(feedback), 0.9 * DURATION_S * 100)
        self.assertTrue(all(r["grasp_state"] in ("idle", "closing", "raising-force", "holding", "LOST")
                            for r in feedback))
        # The remote's gamma^l at each row is the value of a command it held: the row's time
        # minus its command_age is the send time of the newest command received (CLOCK_MONOTONIC,
        # the client's clock on this host). The Checker's gamma^l was taken at a channel tick
        # (Delta_r3 = 10 ms) after the previous row and at or before this one: a row's grid
        # moves after a stall but the channel's catches up, so one of its ticks always lies
        # between two rows 50 ms apart. So the value is one of the commands sent after the
        # previous row's newest and up to this row's newest, whatever the load did to the
        # ticks; a value garbled, stale or of another command fails.
        remote_rows = scenario.read_csv(os.path.join(d, "remote.csv"))  # floats, header checked
        times = [t for t, _ in sent]
        slack_ns = 1e5  # 0.1 ms: the CSV's 9 digits of t_s
        errors, previous_newest_ns = [], None
        for r in remote_rows:
            age = r["command_age_s"]
            if not math.isfinite(age):
                continue
            newest_sent_ns = (r["t_s"] - age) * 1e9
            hi = bisect.bisect_right(times, newest_sent_ns + slack_ns)
            lo = 0 if previous_newest_ns is None else bisect.bisect_left(times, previous_newest_ns - slack_ns)
            previous_newest_ns = newest_sent_ns
            if hi == 0 or hi > len(times) - 1:
                continue  # before the first command or after the last
            errors.append(min(abs(r["gamma_l_rx_rad"] - v) for _, v in sent[lo:hi]))
        self.assertGreater(len(errors), 0.9 * DURATION_S * 20)  # the remote's 20 rows/s
        worst_deg = math.degrees(max(errors))
        print(f"  {len(sent)} commands accepted, {len(feedback)} feedback decoded, gamma_l worst error "
              f"{worst_deg:.2e} deg over {len(errors)} rows", file=sys.stderr)
        # Equal to the CSV's 9 significant digits (1e-9 rad of a 0.17 rad amplitude); one
        # command's step of the sine is 0.04 deg.
        self.assertLess(worst_deg, 1e-6)

    def test_a_restarted_remote_asks_for_a_new_session_and_the_client_re_keys(self):
        # Section 5: the new remote holds no session, answers the client's data with a RETRY,
        # and the client's next HELLO makes a new session; its commands are accepted again.
        from telemanip_client import OperatorClient, read_key_file

        def drive(client, seconds):
            end = time.monotonic() + seconds
            while time.monotonic() < end:
                client.poll()
                client.send(0.05)
                time.sleep(0.005)

        first, _, port = self.start_remote("first")
        client = OperatorClient(("127.0.0.1", port), read_key_file(self.key))
        try:
            drive(client, 2.0)
            self.assertTrue(client.live)
            old_session = client.keys.session_id
            self.stop(first)
            second, second_dir, _ = self.start_remote("second", f"127.0.0.1:{port}")
            try:
                drive(client, 3.0)
            finally:
                self.stop(second)
        finally:
            client.close()
        self.assertEqual(client.counters["retries_accepted"], 1, client.counters)
        self.assertNotEqual(client.keys.session_id, old_session)
        self.assertEqual(client.counters["welcomes_accepted"], 2)
        with open(os.path.join(second_dir, "remote_summary.json")) as f:
            packets = json.load(f)["packets"]
        self.assertEqual(packets["handshake"]["retries_sent"], 1, packets)
        self.assertGreater(packets["command_accepted"], 300)  # the new session carried commands
        self.assertEqual(client.stream_session, client.keys.session_id)  # its feedback came back under it

    def test_a_client_of_another_wire_version_is_refused_cleanly(self):
        # Two implementations of different wire versions: the remote counts the HELLO as
        # bad_version and answers nothing; the client never gets a session (it reports so).
        from telemanip_client import OperatorClient, read_key_file, wire
        remote, d, port = self.start_remote("other_version")
        version, wire.VERSION = wire.VERSION, wire.VERSION + 1
        try:
            client = OperatorClient(("127.0.0.1", port), read_key_file(self.key), hello_retry_s=0.2)
            deadline = time.monotonic() + 1.5
            while time.monotonic() < deadline:
                client.poll()
                time.sleep(0.01)
            self.assertFalse(client.live)
            self.assertFalse(client.send(0.1))
            hellos = client.counters["hellos_sent"]
            client.close()
        finally:
            wire.VERSION = version
            self.stop(remote)
        with open(os.path.join(d, "remote_summary.json")) as f:
            packets = json.load(f)["packets"]
        self.assertGreaterEqual(hellos, 2)
        self.assertEqual(packets["rejected_by_reason"]["bad_version"], hellos, packets)
        self.assertEqual(packets["handshake"]["hellos_accepted"], 0)


if __name__ == "__main__":
    testmain.main()
