#!/usr/bin/python3
"""Integration: what the object feels, by the simulator's truth, on every shipped object under
the paper delay. The `reach` operator pushes to +70 and -70 deg of gamma^l and comes back; the
`paper` operator meets the wall at +-25 deg. The bars of the contact issue (README figures come
from tools/contact_audit.py, which computes the same numbers)."""
import os
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(__file__))
import testmain  # noqa: E402
from concurrent.futures import ThreadPoolExecutor

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "tools"))
import contact_audit  # noqa: E402
import slip_audit  # noqa: E402
import slip_grid  # noqa: E402

BUILD = os.environ.get("TELEMANIP_BUILD", os.path.join(HERE, "..", "..", "build"))
SIM = os.path.join(BUILD, "sim", "telemanip_sim")


class ContactTruth(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="telemanip_truth_")
        cls.objects = contact_audit.shipped_objects()
        with ThreadPoolExecutor(2) as pool:
            cls.reach = list(pool.map(
                lambda o: contact_audit.audit_reach(SIM, o, os.path.join(cls.tmp.name, "reach_" + o)), cls.objects))
            cls.wall = list(pool.map(
                lambda o: contact_audit.audit_wall(SIM, o, os.path.join(cls.tmp.name, "paper_" + o)), cls.objects))

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_every_shipped_object_is_audited(self):
        self.assertGreaterEqual(len(self.reach), 10)
        # Objects whose faces must slide (true mu below the Checker's assumed 0.4) are shipped.
        self.assertGreaterEqual(sum(1 for o in self.objects if self.true_mu(o) < 0.4), 3)

    @staticmethod
    def true_mu(obj):
        with open(os.path.join(HERE, "..", "..", "remote_station", "objects", obj + ".toml")) as f:
            for line in f:
                if line.startswith("friction"):
                    return float(line.split("=")[1])
        raise AssertionError(f"{obj}: no friction")

    def test_unknown_friction_judged_by_the_truth(self):
        # Issue #24's bars, on every shipped object under both operators, paper delay, the
        # default texel noise: the object never turns against the command unseen, a slip
        # alarm never fires where friction is ample, nothing jams, nothing is dropped, and a
        # lost object never stays "holding".
        windows = same = 0
        for obj in self.objects:
            for kind in ("reach", "paper"):
                with self.subTest(object=obj, operator=kind):
                    f = slip_audit.slip_figures(os.path.join(self.tmp.name, f"{kind}_{obj}"))
                    self.assertLessEqual(f["opposite_s"], 0.2, "time opposite to the command with B = 0")
                    self.assertEqual(f["jam_s"], 0.0, "B = 1 for more than 1 s after the command came back")
                    self.assertFalse(f["dropped"])
                    self.assertLessEqual(f["gone_s"], 0.2, "holding while the object is gone")
                    self.assertLessEqual(f["events_per_push"], 1, "true slip events in one push direction")
                    if f["true_events"]:
                        self.assertGreaterEqual(f["true_events_detected"] / f["true_events"], 0.95)
                        self.assertLessEqual(f["angle_lost_max_deg"], 1.0, "true angle lost in one slip event")
                    if self.true_mu(obj) >= 1.5 * 0.4:
                        self.assertEqual(f["alarms"], 0, "slip alarm where mu is at least 1.5x --mu")
                    windows += f["windows"]
                    same += f["same_windows"]
        self.assertGreaterEqual(same / windows, 0.95, f"gamma^r moved with the object in {same} of {windows} windows")

    def test_true_grip_measurement_and_contact_points(self):
        for r in self.reach:
            with self.subTest(object=r["object"]):
                self.assertGreaterEqual(r["grip_in_band"], 0.98, "true grip outside f_d +- 1.5 N too often")
                self.assertLessEqual(r["pad_force_rms_n"], 0.3, "pad reading differs from the true pad force")
                self.assertLessEqual(r["contact_p90_mm"], 0.5, "sensed contact point off the true centre of pressure")
                self.assertFalse(r["dropped"], "object dropped")

    def test_pushes_beyond_reach_are_one_clean_wall_and_the_hand_comes_back(self):
        for r in self.reach:
            with self.subTest(object=r["object"]):
                for t, e in zip(contact_audit.REACH_HOLD_ENDS_S, r["hold_end_errors_deg"]):
                    self.assertLess(abs(e), 1.0, f"gamma^r {e:+.2f} deg from gamma^l at the end of the hold at {t} s")
                self.assertLess(r["true_motion_while_b_deg"], 1.0, "the object moved while B = 1")
                self.assertEqual(r["b_episodes_per_push"], 1.0, "B episodes per push beyond reach")

    def test_the_wall_is_felt_in_the_paper_scenario(self):
        met = [w for w in self.wall if w["shortfall_deg"]]
        self.assertTrue(any(w["object"] == "box40" for w in met), "the demo object must meet the wall")
        for w in met:
            with self.subTest(object=w["object"]):
                self.assertGreaterEqual(w["tau_ratio"], 2.0, "mean |tau^l| with B = 1 over B = 0")
                for s in w["shortfall_deg"]:
                    self.assertGreaterEqual(s, 3.0, "gamma^l must stop at least 3 deg short of the target")


# Cells of the slip grid (tools/slip_grid.py: objects that are not shipped) that missed and were
# then fixed, each with the operator and seeds of the runs that showed it, judged by the same
# truth figures.
GRID_CASES = (
    # The follow ratio fitted to levels collapsed after an unseen slip and the detector stood
    # down: 4.75 s opposite to the command, 8.2 deg off at the end.
    ("box44_mu0.5", "paper", (1, 2)),
    # The operator came back and stopped 0.13 deg behind gamma^r: B stayed 1 for 5 s (a jam).
    ("box36_mu0.25", "reach", (1,)),
)


class SlipGridCases(unittest.TestCase):
    def test_the_grid_cases_that_missed_hold_the_bars(self):
        with tempfile.TemporaryDirectory(prefix="telemanip_gridcase_") as tmp:
            paths = {name: path for name, _, path in slip_grid.grid_objects(os.path.join(tmp, "objects"))}
            runs = [(name, operator, seed) for name, operator, seeds in GRID_CASES for seed in seeds]
            with ThreadPoolExecutor(2) as pool:
                figures = list(pool.map(lambda r: slip_grid.run(SIM, paths[r[0]], r[1], "on", r[2],
                                                                os.path.join(tmp, "_".join(map(str, r)))), runs))
            for (name, operator, seed), f in zip(runs, figures):
                with self.subTest(object=name, operator=operator, seed=seed):
                    self.assertLessEqual(f["opposite_s"], 0.2, "time opposite to the command with B = 0")
                    self.assertEqual(f["jam_s"], 0.0, "B = 1 for more than 1 s after the command came back")
                    self.assertFalse(f["dropped"])
                    self.assertLessEqual(f["alarms"], 1, "one slip per grasp teaches the cone")
                    if operator == "paper":  # the paper operator ends at 0, within reach
                        self.assertLess(abs(f["final_error_deg"]), 2.0, "final command minus the true angle")

if __name__ == "__main__":
    testmain.main()
