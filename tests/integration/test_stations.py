#!/usr/bin/python3
"""Integration: both real binaries on localhost over UDP (short runs, small delays)."""
import concurrent.futures
import os
import re
import subprocess
import sys
import tempfile
import time
import unittest

sys.path.insert(0, os.path.dirname(__file__))
import testmain  # noqa: E402
import scenario  # noqa: E402

BUILD = os.environ.get("TELEMANIP_BUILD", os.path.join(os.path.dirname(__file__), "..", "..", "build"))
LOCAL = os.path.join(BUILD, "local_station", "local_station")
REMOTE = os.path.join(BUILD, "remote_station", "remote_station")


def wait_for_match(path, pattern, proc, timeout_s=15.0):
    """The first match of the regular expression in the program's log at path, waiting for the
    program to print it (it fails at once if the program exits first)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(f"process exited early: {open(path).read()}")
        with open(path) as f:
            m = re.search(pattern, f.read())
        if m:
            return m
        time.sleep(0.05)
    raise TimeoutError(f"{pattern!r} not in {path}")


def wait_for_line(path, text, proc, timeout_s=15.0):
    wait_for_match(path, re.escape(text), proc, timeout_s)


def stop(local, remote):
    """Ends a test's stations whatever happened: the local if still running, the remote cleanly."""
    if local is not None and local.poll() is None:
        local.kill()
    remote.send_signal(2)
    remote.wait(timeout=20)


def listening_port(log_path, proc):
    """Waits for the remote's start line and returns the port it bound (given port 0, the kernel
    picks a free one: no race with other tests for a port chosen in advance)."""
    return int(wait_for_match(log_path, r"listening on [^ ,]+:(\d+)", proc).group(1))


def run_pair(run_dir, local_key, remote_key, duration_s, delay_l, delay_r, operator, object_name="ellipsoid_25x18",
             local_args=()):
    rlog = open(os.path.join(run_dir, "remote.log"), "w")
    remote = subprocess.Popen([REMOTE, "--key-file", remote_key, "--bind", "127.0.0.1:0", "--delay", delay_r,
                               "--object", object_name, "--duration", "0", "--log-dir", run_dir],
                              stdout=rlog, stderr=subprocess.STDOUT)
    try:
        port = listening_port(os.path.join(run_dir, "remote.log"), remote)
        with open(os.path.join(run_dir, "local.log"), "w") as llog:
            local = subprocess.run([LOCAL, "--key-file", local_key, "--remote", f"127.0.0.1:{port}", "--delay", delay_l,
                                    "--operator", operator, "--duration", str(duration_s), "--log-dir", run_dir,
                                    *local_args],
                                   stdout=llog, stderr=subprocess.STDOUT, timeout=duration_s + 30)
    finally:
        remote.send_signal(2)
        remote.wait(timeout=20)
        rlog.close()
    return remote.returncode, local.returncode


class Stations(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="telemanip_it_")
        cls.key = os.path.join(cls.tmp.name, "good.key")
        cls.other_key = os.path.join(cls.tmp.name, "other.key")
        subprocess.run([LOCAL, "--keygen", cls.key], check=True, stdout=subprocess.DEVNULL)
        subprocess.run([REMOTE, "--keygen", cls.other_key], check=True, stdout=subprocess.DEVNULL)
        cls.profile = os.path.join(cls.tmp.name, "profile.csv")
        scenario.write_profile(cls.profile)
        # The runs are independent pairs on their own ports (a few % of a core each): they run
        # at once, as the PHANTOM test's do, and each test judges its own.
        runs = {
            "good": (cls.key, cls.key, scenario.DURATION_S, "constant:delay=0.05", "constant:delay=0.05", cls.profile),
            "wrong": (cls.other_key, cls.key, 3, "none", "none", "hold"),
        }
        for controller in ("wave", "tdpa"):
            runs[controller] = (cls.key, cls.key, 20, "constant:delay=0.1", "constant:delay=0.1", "paper", "box40",
                                ("--controller", controller))
        with concurrent.futures.ThreadPoolExecutor(len(runs)) as pool:
            cls.runs = {name: pool.submit(cls.run_in_dir, name, *args) for name, args in runs.items()}

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    @classmethod
    def run_in_dir(cls, name, *args):
        """run_pair in the run's own folder; returns (the exit codes, the folder)."""
        run_dir = os.path.join(cls.tmp.name, name)
        os.makedirs(run_dir)
        return run_pair(run_dir, *args), run_dir

    def test_paper_behaviour_over_udp_with_right_key(self):
        rc, run_dir = self.runs["good"].result()
        self.assertEqual(rc, (0, 0))
        local, remote, lsum, rsum = scenario.check_run(self, run_dir)
        self.assertEqual(rsum["packets"]["command_rejected"], 0)
        self.assertEqual(lsum["packets"]["feedback_rejected"], 0)
        # Loopback loses nothing: every command the local sent arrived (but the few in flight at
        # the end). How many it sent depends on the machine (a loaded one skips late ticks).
        sent = lsum["packets"]["commands_sent"]
        self.assertGreater(sent, 0.5 * scenario.DURATION_S * 1000)
        self.assertGreaterEqual(rsum["packets"]["command_accepted"], sent - 200)
        # Round trip measured from the echo fields: 2 x 50 ms plus the 10 ms channel period.
        self.assertGreater(lsum["round_trip_T_l_plus_T_r"]["p50_s"], 0.095)
        self.assertLess(lsum["round_trip_T_l_plus_T_r"]["p50_s"], 0.125)

    def test_the_wave_and_tdpa_ports_run_over_udp(self):
        # The schemes whose remote half is more than a follower: their port values cross the
        # real link (wire v3) and the remote's port runs on what arrives.
        for controller, kind in (("wave", 1), ("tdpa", 2)):
            with self.subTest(controller=controller):
                rc, run_dir = self.runs[controller].result()
                self.assertEqual(rc, (0, 0))
                lsum, rsum = scenario.summaries(run_dir)
                self.assertEqual(lsum["controller"], controller)
                self.assertEqual(rsum["packets"]["command_rejected"], 0)
                self.assertEqual(lsum["packets"]["feedback_rejected"], 0)
                self.assertEqual(lsum["port"]["kind"], kind)
                self.assertEqual(rsum["port"]["kind"], kind)
                self.assertFalse(rsum["grasp"]["object_dropped"])
                self.assertGreater(lsum["port"]["energy_in_j"], 0.0)
                if controller == "tdpa":
                    # The local's input energy arrived (the newest, cumulative: at most what was sent).
                    received = rsum["port"]["local_energy_in_received_j"]
                    self.assertGreater(received, 0.5 * lsum["port"]["energy_in_j"])
                    self.assertLessEqual(received, lsum["port"]["energy_in_j"] + 1e-12)
                else:
                    self.assertGreater(rsum["port"]["energy_out_j"], 0.0)

    def test_wrong_key_every_datagram_rejected(self):
        rc, run_dir = self.runs["wrong"].result()
        _, remote, lsum, rsum = scenario.load(run_dir)
        # The local station's run failed (exit 3, said in its summary); the remote only waited.
        self.assertEqual(rc, (0, 3))
        self.assertEqual(lsum["outcome"]["failures"], "the link never came up")
        self.assertTrue(rsum["outcome"]["clean"])
        p = rsum["packets"]
        # With the wrong key the handshake never completes: the local station sends HELLOs only
        # (every one refused by its MAC, no state kept) and not a single command.
        self.assertGreaterEqual(p["command_datagrams"], 2)
        self.assertEqual(p["command_accepted"], 0)
        self.assertEqual(p["command_rejected"], p["command_datagrams"])
        self.assertEqual(p["rejected_by_reason"]["bad_mac"], p["command_datagrams"])
        self.assertEqual(p["handshake"]["hellos_accepted"], 0)
        self.assertEqual(lsum["packets"]["handshake"]["hellos_sent"], p["command_datagrams"])
        self.assertGreater(lsum["packets"]["no_session"], 2000)
        self.assertEqual(lsum["packets"]["commands_sent"], lsum["packets"]["handshake_sent"])
        self.assertEqual(lsum["packets"]["feedback_accepted"], 0)  # it never learned where to reply
        self.assertTrue(all(r["gamma_l_rx_rad"] == 0 for r in remote))


if __name__ == "__main__":
    testmain.main()
