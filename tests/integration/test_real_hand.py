#!/usr/bin/python3
"""Integration: the code a lab runs on a real SDH2. local_station <-> remote_station --hand sdh2
<-> hand_emulator (the SDH2's ASCII protocol and the DSACON32m's binary one at 115200 baud,
backed by the MuJoCo hand), in the paper scenario, judged by the emulator's truth. Over ptys
with the cable pulled while holding and 10 % corrupted tactile frames, over TCP with the
tactile line pulled, and over ptys with the pinch motors stuck for 4 s while the hand turns. Figures from tools/real_hand_run.py (the same the README quotes)."""
import concurrent.futures
import os
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "tools"))
import testmain  # noqa: E402
import real_hand_run  # noqa: E402


# The three runs, each its own emulator, remote and local on their own ptys and ports. They
# run at the same time (each set is ~10 % of a core), so the suite waits ~70 s instead of ~200 s;
# each test judges its own run.
RUNS = {
    # Emulator time: the local starts ~5 s in; the cable is pulled in the hold at 8 deg,
    # 10 % of the tactile frames are corrupted (CRC) during the first push.
    "pty": ("pty", ("14:sdh2:close:1.5", "20:dsa:crc:6:0.1")),
    "tcp": ("tcp", ("16:dsa:close:1.5",)),
    # Emulator time: the pinch motors refuse to move for 4 s while the operator turns the
    # object from 0 to 8 deg (the setpoint runs on without them).
    "stuck": ("pty", ("9:sdh2:refuse:4",)),
}


def run_and_measure(out, transport, faults):
    r = real_hand_run.run(out, transport, faults=faults)
    f = real_hand_run.figures(out)
    f.update(r)
    return f


class RealHand(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="telemanip_real_hand_")
        with concurrent.futures.ThreadPoolExecutor(len(RUNS)) as pool:
            cls.runs = {name: pool.submit(run_and_measure, os.path.join(cls.tmp.name, name), *spec)
                        for name, spec in RUNS.items()}

    def figures_of(self, name):
        return self.runs[name].result()  # re-raises the run's own error in its test

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def check_held(self, f, hold_end_bound_deg, what):
        """Grip in band, every hold ending within the bound, nothing dropped, clean exits."""
        self.assertGreaterEqual(f["grip_in_band"], 0.98, "true grip outside f_d +- 1.5 N too often")
        for e in f["hold_end_errors_deg"]:
            self.assertLess(abs(e), hold_end_bound_deg, f"gamma^r {e:+.2f} deg from gamma^l at the end of a hold{what}")
        self.assertFalse(f["dropped"], "object dropped (emulator truth)")
        # Frames older than 100 ms are refused (counted in tactile_frames_stale); on a loaded
        # machine some are, by design: the bars here are what the object and operator get.
        self.assertEqual(f["local_rc"], 0)
        self.assertEqual(f["remote_rc"], 0)

    def check_paper_bars(self, f):
        # The bars --hand sim meets today (tests/integration/test_contact_truth.py).
        self.assertEqual(f["b_episodes_per_push"], 1.0, "B episodes per push beyond reach")
        self.check_held(f, 1.0, "")

    def check_fault_recovered(self, fault):
        self.assertIsNotNone(fault["latched_after_s"], f"{fault}: never latched")
        self.assertLessEqual(fault["latched_after_s"], 0.1, "fault latched later than 100 ms")
        # One round trip (loopback, no delay) plus 100 ms.
        self.assertLessEqual(fault["operator_saw_after_s"], 0.15, "the operator's status did not show the fault")
        self.assertIsNotNone(fault["rearmed_after_s"], "never re-armed after the reconnect")
        self.assertLess(fault["joint_jump_at_rearm_deg"], 1.0, "the fingers jumped at the re-arm")
        self.assertLess(fault["true_angle_jump_at_rearm_deg"], 1.0, "the object jumped at the re-arm")

    def test_paper_scenario_over_ptys_with_a_pulled_cable_and_corrupted_frames(self):
        f = self.figures_of("pty")
        self.check_paper_bars(f)
        pulled = [x for x in f["faults"] if x["kind"] == "close"]
        self.assertEqual(len(pulled), 1)
        self.check_fault_recovered(pulled[0])
        self.assertEqual(f["driver"]["sdh2"]["faults"], 1, "a hand fault beside the pulled cable (a motor taken for stuck?)")
        dsa = f["driver"]["dsa"]
        self.assertGreater(dsa["crc_errors"] + dsa["frame_errors"], 10, "the corrupted frames were not counted")
        self.assertEqual(f["checker_slots_without_new_frame"] + f["checker_iterations"] > 0, True)
        self.assertLessEqual(f["checker_iterations"], dsa["frames"], "more Checker decisions than tactile frames")

    def test_paper_scenario_over_tcp_with_the_tactile_line_pulled(self):
        f = self.figures_of("tcp")
        self.check_paper_bars(f)
        pulled = [x for x in f["faults"] if x["kind"] == "close"]
        self.assertEqual(len(pulled), 1)
        self.check_fault_recovered(pulled[0])
        self.assertEqual(f["driver"]["sdh2"]["faults"], 0, "an SDH2 fault with only the tactile line pulled")

    def test_stuck_motors_while_turning_end_without_a_lunge(self):
        f = self.figures_of("stuck")
        # The paper's bars hold across the stuck motors: the station took no rotation step while
        # the fingers were behind their targets, so the freed motors had at most behind_deg to go
        # (before, the targets ran on while the motors stood, and the freed fingers lunged after
        # them: holds ended 15 and 28 deg off in 2 of 6 runs, 5.6 deg in one CI run).
        self.check_paper_bars(f)
        self.assertGreater(f["checker_iterations_waiting_for_hand"], 0, "the station never waited for the stuck fingers")
        stuck = [x for x in f["faults"] if x["kind"] == "refuse"]
        self.assertEqual(len(stuck), 1)
        self.assertIsNotNone(stuck[0]["latched_after_s"], "motors that did not move were never noticed")
        self.assertIsNotNone(stuck[0]["rearmed_after_s"], "never re-armed after the stuck motors")
        self.assertLess(stuck[0]["joint_jump_at_rearm_deg"], 1.0, "the fingers jumped at the re-arm")
        self.assertLess(stuck[0]["true_angle_jump_at_rearm_deg"], 1.0, "the object jumped at the re-arm")
        with open(os.path.join(self.tmp.name, "stuck", "remote.log")) as log:
            self.assertIn("does not follow", log.read())


if __name__ == "__main__":
    testmain.main()
