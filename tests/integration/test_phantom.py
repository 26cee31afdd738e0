#!/usr/bin/python3
"""Integration: local_station --device phantom on the HD API double (tests/doubles/hd_api) <->
remote_station over UDP on localhost. The paper scenario side by side with the simulated
device, and the faults the double injects: an HD error, a callback that stops being called and a
handle let go at a wall, each judged by the device's torque (local.csv) and by the object's true
angle at the remote (remote.csv)."""
import concurrent.futures
import json
import os
import pty
import signal
import subprocess
import sys
import tempfile
import time
import unittest

sys.path.insert(0, os.path.dirname(__file__))
import testmain  # noqa: E402
import scenario  # noqa: E402
from test_stations import LOCAL, REMOTE, BUILD, listening_port, wait_for_line  # noqa: E402

LOCAL_HD = os.path.join(BUILD, "tests", "local_station_hd_double")
DEVICES = os.path.join(os.path.dirname(__file__), "..", "devices")
# The servo watch at its default 8 ms (the test of the watch), and at 50 ms for the others:
# this VM stalls a vCPU for > 8 ms about once a minute (phantom_double_vm.toml says more).
PHANTOM_FILE = os.path.join(DEVICES, "phantom_double.toml")
PHANTOM_FILE_VM = os.path.join(DEVICES, "phantom_double_vm.toml")
TORQUE_LIMIT_NM = 1.75  # both files' base.torque_limit_nm


def run_pair(run_dir, key, duration_s, local_cmd, env=None, delay="constant:delay=0.05", operator=None,
             during=None, object_name="ellipsoid_25x18", stdin=None):
    """remote_station and one local (local_cmd: the program and its device options) for
    duration_s; during(local_proc, local_log_path) runs while the local does."""
    os.makedirs(run_dir, exist_ok=True)
    rlog = open(os.path.join(run_dir, "remote.log"), "w")
    remote = subprocess.Popen([REMOTE, "--key-file", key, "--bind", "127.0.0.1:0", "--delay", delay,
                               "--object", object_name, "--duration", "0", "--log-dir", run_dir],
                              stdout=rlog, stderr=subprocess.STDOUT)
    try:
        port = listening_port(os.path.join(run_dir, "remote.log"), remote)
        llog_path = os.path.join(run_dir, "local.log")
        with open(llog_path, "w") as llog:
            local = subprocess.Popen([*local_cmd, "--key-file", key, "--remote", f"127.0.0.1:{port}", "--delay", delay,
                                      "--operator", operator or "paper", "--duration", str(duration_s),
                                      "--log-dir", run_dir],
                                     stdout=llog, stderr=subprocess.STDOUT, env={**os.environ, **(env or {})},
                                     stdin=stdin)
            if during:
                during(local, llog_path)
            local.wait(timeout=duration_s + 30)
    finally:
        remote.send_signal(signal.SIGINT)
        remote.wait(timeout=20)
        rlog.close()
    return remote.returncode, local.returncode


def log_tail(run_dir, n=8):
    with open(os.path.join(run_dir, "local.log")) as f:
        lines = [line for line in f if "[local] t" not in line]
    return "".join(lines[-n:])


def phantom(config=PHANTOM_FILE_VM):
    return [LOCAL_HD, "--device", "phantom", "--phantom-config", config]


def figures(run_dir):
    """The side-by-side figures of a paper-scenario run."""
    with open(os.path.join(run_dir, "local_summary.json")) as f:
        lsum = json.load(f)
    with open(os.path.join(run_dir, "remote_summary.json")) as f:
        rsum = json.load(f)
    truth = rsum["grasp"]["truth"]
    return {"tracking_rms_deg": truth["tracking_vs_true_rms_rad"] * scenario.RAD_TO_DEG,
            "wall_ratio": lsum["tau_l_abs_mean_b1"] / lsum["tau_l_abs_mean_b0"],
            "true_grip_in_band": truth["grip_within_fd_1p5_fraction"],
            "time_with_b_s": lsum["time_with_b_s"]}


def rows_between(rows, t0, t1):
    return [r for r in rows if t0 <= r["t_s"] <= t1]


class PhantomOnTheHdDouble(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="telemanip_phantom_")
        cls.key = os.path.join(cls.tmp.name, "k.key")
        subprocess.run([LOCAL, "--keygen", cls.key], check=True, stdout=subprocess.DEVNULL)
        cls.profile = os.path.join(cls.tmp.name, "profile.csv")
        scenario.write_profile(cls.profile)
        # Every run at once, each pair on its own ports (a pair is ~5 % of a core; the double's
        # servo thread is SCHED_FIFO): the suite waits ~65 s instead of ~200 s. Each test
        # judges its own run.
        runs = {
            "sim": (cls.paper_run, "sim", [LOCAL], None),
            "hd": (cls.paper_run, "hd", phantom(), {"TELEMANIP_HD_DOUBLE": "operator=paper"}),
            "device_fault": (cls.fault_run, "device_fault", "device_fault@8", 3.0),
            "comm_error": (cls.fault_run, "comm_error", "comm_error@8", 3.0, 20, PHANTOM_FILE_VM, "key"),
            "stop_calling": (cls.fault_run, "stop_calling", "stop_calling@8", None, 20, PHANTOM_FILE),
            "release": (cls.fault_run, "release", "release@14", None, 17),
        }
        with concurrent.futures.ThreadPoolExecutor(len(runs)) as pool:
            cls.runs = {name: pool.submit(fn, *args) for name, (fn, *args) in runs.items()}

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    @classmethod
    def paper_run(cls, name, local_cmd, env):
        """The README's paper scenario: the paper operator, the paper delay, box40 (it meets
        walls). Returns (the exit codes, the run's directory)."""
        run_dir = os.path.join(cls.tmp.name, name)
        return run_pair(run_dir, cls.key, 60, local_cmd, env=env, delay="paper", object_name="box40"), run_dir

    def test_paper_scenario_matches_the_simulated_device(self):
        (rc, sim_dir), (hd_rc, hd_dir) = self.runs["sim"].result(), self.runs["hd"].result()
        self.assertEqual(rc, (0, 0), log_tail(sim_dir))
        self.assertEqual(hd_rc, (0, 0), log_tail(hd_dir))
        sim, hd = figures(sim_dir), figures(hd_dir)
        print(f"side by side, simulated device vs HD double: {json.dumps({'sim': sim, 'hd_double': hd})}")
        with open(os.path.join(hd_dir, "local_summary.json")) as f:
            lsum = json.load(f)
        print(f"device clock: {json.dumps(lsum['device_clock'])}")
        self.assertEqual(lsum["device_clock"]["callbacks_lost"], 0)
        self.assertGreater(lsum["device_clock"]["servo_steps"], 55_000)  # the device clocked it all
        self.assertEqual(lsum["device_faults_latched"], 0)
        self.assertLess(abs(hd["tracking_rms_deg"] - sim["tracking_rms_deg"]), 0.10 * sim["tracking_rms_deg"])
        self.assertLess(abs(hd["wall_ratio"] - sim["wall_ratio"]), 0.10 * sim["wall_ratio"])
        self.assertGreaterEqual(hd["true_grip_in_band"], 0.98)
        self.assertGreaterEqual(sim["true_grip_in_band"], 0.98)

    @classmethod
    def fault_run(cls, name, inject, rearm_after_s=None, duration_s=20, config=PHANTOM_FILE_VM, rearm_by="signal"):
        """The scenario profile with `inject` (the double's NAME@SECONDS); SIGUSR1 rearm_after_s
        after the fault is logged. Returns (the local's exit code, local rows, remote rows, local
        summary, remote summary)."""
        run_dir = os.path.join(cls.tmp.name, name)
        # The operator's terminal: the station reads `r` + Enter from it (a pty: it is a tty).
        terminal, station_side = pty.openpty()

        def operate(local, log_path):
            if rearm_after_s is None:
                return
            wait_for_line(log_path, "DEVICE FAULT", local, timeout_s=duration_s)
            time.sleep(rearm_after_s)
            if rearm_by == "key":
                os.write(terminal, b"r\n")
            else:
                local.send_signal(signal.SIGUSR1)

        try:
            rc = run_pair(run_dir, cls.key, duration_s, phantom(config),
                          env={"TELEMANIP_HD_DOUBLE": f"operator={cls.profile};inject={inject}"},
                          operator=cls.profile, during=operate, stdin=station_side)
        finally:
            os.close(terminal)
            os.close(station_side)
        local, remote, lsum, rsum = scenario.load(run_dir)
        with open(os.path.join(run_dir, "local.log")) as f:
            events = [line for line in f if "[local] t" not in line]
        lsum["log_events"] = "".join(events[-12:])  # for the failure messages
        return rc[0], local, remote, lsum, rsum

    def fault_result(self, name):
        """The fault run's rows and summaries, once its remote ended cleanly."""
        rc, local, remote, lsum, rsum = self.runs[name].result()
        self.assertEqual(rc, 0, lsum["log_events"])
        return local, remote, lsum, rsum

    def check_held_then_rearmed(self, local, remote, lsum, rsum, fault_s):
        self.assertEqual(lsum["device_faults_latched"], 1, lsum["log_events"])
        self.assertEqual(lsum["device_rearms"], 1, lsum["log_events"])
        self.assertGreater(rsum["checker_iterations_held_for_operator_device"], 0)
        # Torque 0 from the fault until the operator's act, the device healthy meanwhile.
        off = [r for r in local if r["t_s"] >= local[0]["t_s"] + fault_s + 0.01 and abs(r["tau_device_nm"]) == 0.0]
        self.assertGreater(len(off), 200 * 2.5, "torque was not held at 0 until the re-arm (200 rows/s)")
        # The remote held the object: the true angle moved < 0.3 deg while the operator went on
        # (both stations' rows carry CLOCK_MONOTONIC, one host: one time axis).
        t0 = local[0]["t_s"]
        held = rows_between(remote, t0 + fault_s + 0.3, t0 + fault_s + 2.5)
        angles = [r["gamma_true_rad"] * scenario.RAD_TO_DEG for r in held]
        self.assertLess(max(angles) - min(angles), 0.3, "the object moved while the operator's device was faulted")
        self.assertLessEqual(lsum["max_torque_step_nm"], 0.05 * TORQUE_LIMIT_NM)

    def test_an_hd_error_holds_the_remote_until_the_operator_rearms(self):
        local, remote, lsum, rsum = self.fault_result("device_fault")
        self.check_held_then_rearmed(local, remote, lsum, rsum, 8.0)
        self.assertEqual(lsum["device_clock"]["callbacks_lost"], 1)
        self.assertGreater(lsum["device_clock"]["main_thread_steps"], 2500)

    def test_the_terminal_key_rearms_after_a_comm_error(self):
        local, remote, lsum, rsum = self.fault_result("comm_error")
        self.check_held_then_rearmed(local, remote, lsum, rsum, 8.0)
        self.assertIn("HD_COMM_ERROR", lsum["log_events"])

    def test_a_callback_that_stops_is_noticed_within_10_ms_and_the_remote_holds(self):
        local, remote, lsum, rsum = self.fault_result("stop_calling")
        print(f"callback stopped: detected {lsum['device_clock']['loss_detected_after_max_ms']:.1f} ms after its last "
              f"frame; the remote held for {rsum['checker_iterations_held_for_operator_device']} Checker iterations")
        self.assertEqual(lsum["device_clock"]["callbacks_lost"], 1)
        self.assertLessEqual(lsum["device_clock"]["loss_detected_after_max_ms"], 10.0)
        # Nobody re-arms: the fault stays latched, the remote holds to the end. (A re-arm would
        # be accepted, the device reporting no error, and the callback lost again 5 ms later:
        # the double's scheduler never calls again.)
        self.assertEqual(lsum["device_faults_latched"], 1)
        self.assertGreater(rsum["checker_iterations_held_for_operator_device"], 0)
        t0 = local[0]["t_s"]
        angles = [r["gamma_true_rad"] * scenario.RAD_TO_DEG for r in rows_between(remote, t0 + 8.3, t0 + 19.0)]
        self.assertLess(max(angles) - min(angles), 0.3, "the object moved while the device was gone")

    def test_a_handle_let_go_at_the_wall_fades_the_torque_within_50_ms(self):
        local, remote, lsum, rsum = self.fault_result("release")
        t0 = local[0]["t_s"]
        before = [abs(r["tau_device_nm"]) for r in rows_between(local, t0 + 13.5, t0 + 14.0)]
        self.assertGreater(min(before), 0.1, "not pushing into the wall when the handle was let go")
        around = [(round(r["t_s"] - t0, 3), round(r["q_l_rad"], 4), round(r["tau_device_nm"], 3))
                  for r in rows_between(local, t0 + 13.98, t0 + 14.08)]
        self.assertEqual(lsum["handle_releases_detected"], 1, f"{lsum['log_events']}\n(t, q, tau): {around}")
        self.assertEqual(lsum["device_faults_latched"], 1)
        print(f"handle let go at the wall: (t, q, tau) {around}")
        after = rows_between(local, t0 + 14.05, t0 + 17.0)
        self.assertLess(max(abs(r["tau_device_nm"]) for r in after), 0.1 * max(before))
        # No oscillation: the fading torque keeps its sign until it is gone.
        fading = [r["tau_device_nm"] for r in rows_between(local, t0 + 14.0, t0 + 14.05) if r["tau_device_nm"] != 0.0]
        self.assertTrue(all(v * before[0] >= 0 for v in fading) or all(v > 0 for v in fading) or
                        all(v < 0 for v in fading), f"the torque changed sign while fading: {fading}")


if __name__ == "__main__":
    testmain.main()
