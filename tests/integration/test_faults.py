#!/usr/bin/python3
"""Faults with the real binaries: kill -9 of either station mid-run and its restart."""
import concurrent.futures
import json
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
import unittest

sys.path.insert(0, os.path.dirname(__file__))
import testmain  # noqa: E402
import scenario  # noqa: E402
from test_stations import LOCAL, REMOTE, listening_port, stop, wait_for_line  # noqa: E402

DELAY = "constant:delay=0.05"


class Faults(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="telemanip_faults_")
        cls.key = os.path.join(cls.tmp.name, "k.key")
        subprocess.run([LOCAL, "--keygen", cls.key], check=True, stdout=subprocess.DEVNULL)
        # The two faults are independent pairs on their own ports (a few % of a core each): they
        # run at once, as the PHANTOM test's runs do; each test judges its own run.
        with concurrent.futures.ThreadPoolExecutor(2) as pool:
            cls.runs = {"remote_kill": pool.submit(cls.kill_and_restart_remote, "remote_kill"),
                        "local_kill": pool.submit(cls.kill_and_restart_local, "local_kill")}

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    @classmethod
    def remote(cls, run_dir, port=0, name="remote.log"):
        """Starts the remote (port 0: a free one) and returns it with the port it bound."""
        log = os.path.join(run_dir, name)
        p = subprocess.Popen([REMOTE, "--key-file", cls.key, "--bind", f"127.0.0.1:{port}", "--delay", DELAY,
                              "--object", "ellipsoid_25x18", "--duration", "0", "--log-dir", run_dir],
                             stdout=open(log, "w"), stderr=subprocess.STDOUT)
        return p, listening_port(log, p)

    @staticmethod
    def wait_until_holding(run_dir, remote):
        # The remote's status line says when the grasp is acquired; a fixed sleep would not.
        wait_for_line(os.path.join(run_dir, "remote.log"), "grasp holding", remote, timeout_s=60)

    @classmethod
    def local(cls, run_dir, port, duration_s, operator="hold", name="local.log"):
        return subprocess.Popen([LOCAL, "--key-file", cls.key, "--remote", f"127.0.0.1:{port}", "--delay", DELAY,
                                 "--operator", operator, "--duration", str(duration_s), "--log-dir", run_dir],
                                stdout=open(os.path.join(run_dir, name), "w"), stderr=subprocess.STDOUT)

    @classmethod
    def kill_and_restart_remote(cls, name):
        """The remote killed once the grasp holds and restarted on its port 4 s later. Returns
        (the run's folder, when it was killed, when the new one listened: CLOCK_MONOTONIC s)."""
        run_dir = os.path.join(cls.tmp.name, name)
        os.makedirs(run_dir)
        remote, port = cls.remote(run_dir)
        # The operator holds at 5 deg (inside the ellipsoid's reach), so the coupling carries a
        # torque when the link is lost and when it comes back: the torque-step check below
        # then judges a real transition, not a device resting at 0 Nm.
        profile = os.path.join(run_dir, "to_5deg.csv")
        with open(profile, "w") as f:
            f.write(f"t_s,gamma_target_rad\n0,0\n3,{5 * math.pi / 180}\n")
        local = cls.local(run_dir, port, 20, operator=profile)
        try:
            cls.wait_until_holding(run_dir, remote)
            killed_at = time.monotonic_ns() / 1e9  # CLOCK_MONOTONIC, as t_s in the CSVs
            remote.send_signal(signal.SIGKILL)
            remote.wait()
            time.sleep(4)
            remote, _ = cls.remote(run_dir, port, "remote2.log")  # the same port, a new session
            listening_at = time.monotonic_ns() / 1e9
            local.wait(timeout=40)
        finally:
            stop(local, remote)
        return run_dir, killed_at, listening_at

    def test_remote_killed_and_restarted(self):
        run_dir, killed_at, listening_at = self.runs["remote_kill"].result()
        rows = scenario.read_csv(os.path.join(run_dir, "local.csv"))
        lost = [r for r in rows if r["t_s"] > killed_at and r["link_ok"] == 0]
        self.assertTrue(lost, "LINK_LOST never reported")
        # Within the 1 s timeout (+ the 50 ms the last feedback was in flight, + a 5 ms log row,
        # + 50 ms for the VM's scheduling stalls of the test itself: a loaded 2-core machine).
        self.assertLess(lost[0]["t_s"] - killed_at, 1.0 + 0.05 + 0.005 + 0.05)
        back = [r for r in rows if r["t_s"] > lost[0]["t_s"] and r["link_ok"] == 1]
        self.assertTrue(back, "the local station never resumed")
        # The restarted remote holds no session: it answers the first command with a RETRY and
        # the local station re-keys at once - one round trip (2 x 50 ms) plus the RETRY's rate,
        # not a timeout.
        self.assertLess(back[0]["t_s"] - listening_at, 1.0)
        # The operator feels no jolt when the link is lost or comes back: the P+d integrator
        # (theta) carries the torque through both, so no step between consecutive rows exceeds a
        # quarter of the largest torque of the run (a controller that zeroes the torque on
        # LINK_LOST steps by the whole holding torque and fails this).
        steps = [abs(b["tau_device_nm"] - a["tau_device_nm"]) for a, b in zip(rows, rows[1:])]
        largest = max(abs(r["tau_device_nm"]) for r in rows)
        self.assertGreater(largest, 0.02, "no torque to judge: the operator never loaded the coupling")
        self.assertLess(max(steps), 0.25 * largest, f"torque step {max(steps):.4f} Nm against {largest:.4f} Nm held")
        with open(os.path.join(run_dir, "local_summary.json")) as f:
            lsum = json.load(f)
        self.assertEqual(lsum["packets"]["sessions_adopted"], 2)
        self.assertGreaterEqual(lsum["packets"]["handshake"]["retries_accepted"], 1)
        # Nothing lost in silence: the killed remote's CSV reaches to within 0.2 s of the kill
        # (flushed at every drain), the restarted one wrote the next set instead of over it.
        first = scenario.read_csv(os.path.join(run_dir, "remote.csv"))
        self.assertGreater(first[-1]["t_s"], killed_at - 0.2, "the killed remote's CSV lost its tail")
        self.assertFalse(os.path.exists(os.path.join(run_dir, "remote_summary.json")))  # kill -9: no summary
        second = scenario.read_csv(os.path.join(run_dir, "remote.1.csv"))
        self.assertGreater(second[0]["t_s"], killed_at)
        with open(os.path.join(run_dir, "remote_summary.1.json")) as f:
            self.assertEqual(json.load(f)["outcome"], {"end": "signal", "clean": True, "failures": "", "exit_code": 0})
        print(f"\nremote restart: link back {back[0]['t_s'] - listening_at:.3f} s after the new remote listened")
        self.assertGreaterEqual(lsum["link_lost_events"], 1)
        self.assertIn("LINK_LOST", open(os.path.join(run_dir, "local.log")).read())

    @classmethod
    def kill_and_restart_local(cls, name):
        """The local killed after a second of control, restarted 31 s later for 8 s. Returns (the
        run's folder, when it was killed, when it was restarted: CLOCK_MONOTONIC s)."""
        run_dir = os.path.join(cls.tmp.name, name)
        os.makedirs(run_dir)
        remote, port = cls.remote(run_dir)
        local = cls.local(run_dir, port, 60)
        profile = os.path.join(run_dir, "to_8deg.csv")
        with open(profile, "w") as f:
            f.write(f"t_s,gamma_target_rad\n0,0\n1,{8 * math.pi / 180}\n")
        try:
            cls.wait_until_holding(run_dir, remote)
            time.sleep(1)  # a second of control before the kill
            local.send_signal(signal.SIGKILL)
            killed_at = time.monotonic_ns() / 1e9
            local.wait()
            time.sleep(31)
            restarted_at = time.monotonic_ns() / 1e9
            local = cls.local(run_dir, port, 8, profile, "local2.log")
            local.wait(timeout=40)
        finally:
            stop(local, remote)
        return run_dir, killed_at, restarted_at

    def test_local_killed_watchdog_holds_then_control_resumes(self):
        run_dir, killed_at, restarted_at = self.runs["local_kill"].result()
        remote_csv = os.path.join(run_dir, "remote.csv")
        rows, schema = scenario.read_csv(remote_csv), scenario.schema(remote_csv)
        held = [r for r in rows if killed_at + 1.1 <= r["t_s"] <= restarted_at]
        self.assertGreater(held[-1]["t_s"] - held[0]["t_s"], 29.0)
        self.assertTrue(all(r["watchdog"] == 1 for r in held), "watchdog flag missing while no command arrives")
        self.assertTrue(all(r["grasp_state"] == schema.level("grasp_state", "holding") for r in held))
        self.assertFalse(any(r["object_dropped"] for r in held))
        in_band = sum(schema.in_force_band(r["fk_n"]) for r in held) / len(held)
        self.assertGreaterEqual(in_band, 0.99, "force not regulated while the watchdog holds")
        after = [r for r in rows if r["t_s"] > restarted_at]
        self.assertTrue(any(r["watchdog"] == 0 for r in after), "control did not resume")
        # The object moves toward the new command no faster than one Checker step per iteration.
        dgamma = schema.parameters["dgamma_rad"]
        steps = [abs(b["gamma_steps_rad"] - a["gamma_steps_rad"]) for a, b in zip(after, after[1:])]
        self.assertLessEqual(max(steps), dgamma + 1e-9)
        self.assertGreater(after[-1]["gamma_steps_rad"], held[-1]["gamma_steps_rad"] + 10 * dgamma)


if __name__ == "__main__":
    testmain.main()
