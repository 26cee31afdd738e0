#!/usr/bin/python3
"""Integration: the virtual-time runner over shipped objects and every delay model, and
its determinism. The runs of a test go two at a time (each is one core's work)."""
import concurrent.futures
import filecmp
import os
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(__file__))
import testmain  # noqa: E402
import scenario  # noqa: E402

BUILD = os.environ.get("TELEMANIP_BUILD", os.path.join(os.path.dirname(__file__), "..", "..", "build"))
SIM = os.path.join(BUILD, "sim", "telemanip_sim")
# Every assertion under every delay model, on objects with faces (line contacts) and without.
OBJECTS = ["box40", "box_heavy", "prism_hex", "ellipsoid_25x18", "sphere_r15", "cylinder_r20"]


def two_at_a_time(fn, calls):
    """fn(*args) for each args of calls, two at a time; their results in calls' order."""
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        return list(pool.map(lambda args: fn(*args), calls))


class Runner(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="telemanip_sim_")
        cls.profile = os.path.join(cls.tmp.name, "profile.csv")
        scenario.write_profile(cls.profile)
        cls.trace = os.path.join(cls.tmp.name, "trace.csv")
        with open(cls.trace, "w") as f:
            f.write("t_s,delay_s\n0,0.1\n5,0.4\n10,0.2\n15,0.6\n20,0.3\n")
        cls.delays = {
            "none": "none",
            "constant": "constant:delay=0.3",
            "bounded": "paper",
            "trace": f"trace:file={cls.trace}",
            "jitter": "jitter:min=0.0,max=0.3",  # reorders: the receivers keep the newest
            "lossy": "bounded:min=0.1,max=0.5,slew=0.5,loss=0.2,dup=0.1",
            # 2 s outages at 6-8, 14-16 and 22-24 s: during the reachable move and the push;
            # tracking must recover by the end of the hold, the wall must still be felt.
            "outages": "constant:delay=0.1,outage_every=8,outage_for=2",
        }

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def sim(self, out, obj, delay, seed=1):
        subprocess.run([SIM, "--quiet", "--object", obj, "--operator", self.profile, "--delay-l2r", delay,
                        "--delay-r2l", delay, "--duration", str(scenario.DURATION_S), "--seed", str(seed),
                        "--out", out], check=True, stdout=subprocess.DEVNULL, timeout=120)

    def test_objects_and_delay_models(self):
        runs = [(os.path.join(self.tmp.name, f"{obj}_{name}"), obj, spec, name) for obj in OBJECTS
                for name, spec in self.delays.items()]
        two_at_a_time(self.sim, [run[:3] for run in runs])
        for out, obj, _, name in runs:
            with self.subTest(object=obj, delay=name):
                scenario.check_run(self, out)

    def test_every_shipped_object_is_held_and_walls_under_the_paper_delay(self):
        shipped = sorted(f[:-5] for f in os.listdir(os.path.join(os.path.dirname(__file__), "..", "..",
                                                                  "remote_station", "objects")) if f.endswith(".toml"))
        self.assertGreaterEqual(len(shipped), 6)
        outs = [os.path.join(self.tmp.name, f"all_{obj}") for obj in shipped]
        two_at_a_time(self.sim, [(out, obj, "paper") for out, obj in zip(outs, shipped)])
        for out, obj in zip(outs, shipped):
            with self.subTest(object=obj):
                local, remote, _, rsum = scenario.load(out)
                hold = [r for r in remote if r["grasp_state"] == scenario.holding(os.path.join(out, "remote.csv"))]
                self.assertGreater(len(hold), 200, "grasp not acquired and held")
                self.assertFalse(any(r["object_dropped"] for r in remote), "object dropped")
                self.assertTrue(any(r["b"] == 1 for r in remote), "no wall on the push beyond reach")
                in_band = rsum["grasp"]["truth"]["grip_within_fd_1p5_fraction"]
                self.assertGreaterEqual(in_band, 0.98, f"true grip in band {100 * in_band:.1f}%")
                # The paper's gains and delay: the stability detector flags nothing.
                lsum = scenario.load(out)[2]
                self.assertFalse(lsum["stability"]["unstable"], lsum["stability"])

    @staticmethod
    def ringing_while_the_operator_holds_deg(local):
        """Largest gamma^l peak-to-peak over 2 s windows in which the operator's target stays
        put, from 0.5 s after it last moved: the loop's own motion, measured from the CSV
        independently of the detector. (The first 0.5 s is the settling of the push, with a
        wall's impact where the push meets one: which window that falls in moves with the
        instant the wall is met, 20-150 ms between contact models; a loop that rings goes on
        ringing after it.)"""
        worst = 0.0
        for start in range(100, len(local), 100):
            win = local[start - 100:start + 400]  # 0.5 s before and the 2 s window, at 200 rows/s
            targets = [r["gamma_target_rad"] for r in win]
            if len(win) < 500 or max(targets) - min(targets) > 1e-6:
                continue
            win = win[100:]
            gl = [r["gamma_l_rad"] for r in win]
            worst = max(worst, (max(gl) - min(gl)) * scenario.RAD_TO_DEG)
        return worst

    def run_gains(self, out, obj, gains):
        subprocess.run([SIM, "--quiet", "--object", obj, "--operator", "paper", "--allow-unsafe-gains", *gains,
                        "--delay-l2r", "constant:delay=0.65", "--delay-r2l", "constant:delay=0.65", "--duration", "40",
                        "--out", out], check=True, stdout=subprocess.DEVNULL, timeout=120)
        local, _, lsum, _ = scenario.load(out)
        return lsum, self.ringing_while_the_operator_holds_deg(local)

    def test_the_stability_detector_flags_runs_that_ring_and_not_runs_that_hold(self):
        # A stiff coupling with p 160x beyond condition (3) at a 1.3 s round trip rings with
        # growing amplitude while the operator holds still; the detector must say so. The
        # paper's coupling with d half of what condition (3) asks holds still: condition (3) is
        # sufficient, and conservative here (the operator's hand and the rate-limited remote
        # damp the loop), so that run must not be flagged, nor may it ring.
        objects = ("box40", "prism_hex")
        gains = {"ring": ["--k", "60", "--p", "50", "--d", "0.2"], "hold": ["--d", "0.65"]}
        keys = [(obj, kind) for obj in objects for kind in gains]
        calls = [(os.path.join(self.tmp.name, f"{kind}_{obj}"), obj, gains[kind]) for obj, kind in keys]
        figures = dict(zip(keys, two_at_a_time(self.run_gains, calls)))
        for obj in objects:
            with self.subTest(object=obj, gains="k60 p50 d0.2"):
                lsum, ringing = figures[obj, "ring"]
                self.assertGreater(ringing, 10.0, "the run built to ring did not ring")
                self.assertTrue(lsum["stability"]["unstable"], lsum["stability"])
                self.assertLess(lsum["metrics"]["energy"]["operator_work_min_j"], -1.0, "an unstable run gave no energy back")
            with self.subTest(object=obj, gains="d0.65"):
                lsum, ringing = figures[obj, "hold"]
                self.assertLess(ringing, 2.0)
                self.assertFalse(lsum["stability"]["unstable"], lsum["stability"])

    def test_same_seed_identical_csvs_other_seed_differs(self):
        a, b, c = (os.path.join(self.tmp.name, n) for n in ("det_a", "det_b", "det_c"))
        delay = "jitter:min=0,max=0.3,loss=0.1"
        two_at_a_time(self.sim, [(a, "box40", delay), (b, "box40", delay), (c, "box40", delay, 2)])
        for name in ("local.csv", "remote.csv"):
            self.assertTrue(filecmp.cmp(os.path.join(a, name), os.path.join(b, name), shallow=False), name)
        self.assertFalse(filecmp.cmp(os.path.join(a, "local.csv"), os.path.join(c, "local.csv"), shallow=False))


if __name__ == "__main__":
    testmain.main()
