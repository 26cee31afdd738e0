#!/usr/bin/python3
"""Integration: every teleoperation scheme (--controller) in the paper scenario on the
virtual-time runner, over channel seeds: the must-holds of issues #16 and #30."""
import concurrent.futures
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(__file__))
import testmain  # noqa: E402
import scenario  # noqa: E402

BUILD = os.environ.get("TELEMANIP_BUILD", os.path.join(os.path.dirname(__file__), "..", "..", "build"))
SIM = os.path.join(BUILD, "sim", "telemanip_sim")


class Controllers(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="telemanip_controllers_")

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_every_controller_holds_and_tracks_within_1_deg_at_the_end_of_the_paper_scenario(self):
        # Issues #16 and #30: each scheme behind --controller, at its defaults and the paper's
        # delay, on every shipped object and over channel seeds 1..SEEDS (one seed is a sample of
        # the delay's randomness, not a result): held, not flagged, and at the end within 1 deg
        # both of the true angle (|gamma^l - truth|, the remote's truth) and of what the operator
        # is shown (|gamma^r - gamma^l|: wave's drift and TDPA's stall showed only there).
        # TELEMANIP_RUNNER_SEEDS lowers the count (the sanitizer pass, which looks for memory
        # errors, not for the channel's worst case). Two runs at a time.
        # `wave` is not asserted unflagged: it rings at the walls on some seeds (7 of its 80 runs
        # here, 4 before the drift correction; README "Controllers": the shared wall spring and
        # no impedance matching); its flagged count is printed.
        # The objects whose faces must slide (box_polished, prism_smooth: mu 0.3) are not here: a
        # slip re-bases gamma^r by a step, which wave rings on and which leaves pd-damping and
        # model 1.0-1.6 deg from the true angle at the end (README "Known limits"); the paper's
        # P+d is judged on them in test_contact_truth.py.
        seeds = int(os.environ.get("TELEMANIP_RUNNER_SEEDS", "10"))
        sliding = {"box_polished", "prism_smooth"}
        shipped = sorted(f[:-5] for f in os.listdir(os.path.join(os.path.dirname(__file__), "..", "..",
                                                                  "remote_station", "objects"))
                         if f.endswith(".toml") and f[:-5] not in sliding)
        runs = [(c, obj, seed) for c in ("pd-damping", "wave", "tdpa", "model") for obj in shipped
                for seed in range(1, seeds + 1)]

        def run(c, obj, seed):
            out = os.path.join(self.tmp.name, f"ctl_{c}_{obj}_{seed}")
            subprocess.run([SIM, "--quiet", "--object", obj, "--operator", "paper", "--controller", c,
                            "--seed", str(seed), "--out", out], check=True, stdout=subprocess.DEVNULL, timeout=300)
            figures = self.controller_run_figures(c, out, check_schema=seed == 1)
            shutil.rmtree(out)  # 320 runs: keep the figures, not the CSVs
            return figures

        with concurrent.futures.ThreadPoolExecutor(2) as pool:
            results = list(pool.map(lambda r: run(*r), runs))
        worst = {}
        flagged = {}
        for (c, obj, seed), fig in zip(runs, results):
            flagged[c] = flagged.get(c, 0) + int(fig["unstable"])
            with self.subTest(controller=c, object=obj, seed=seed):
                self.assertFalse(fig["dropped"], "object dropped")
                if c != "wave":
                    self.assertFalse(fig["unstable"], fig["stability"])
                self.assertLess(fig["vs_true_deg"], 1.0, f"final |gamma^l - true| {fig['vs_true_deg']:.2f} deg")
                self.assertLess(fig["r_minus_l_deg"], 1.0, f"final |gamma^r - gamma^l| {fig['r_minus_l_deg']:.2f} deg")
                self.assertGreater(fig["remote_rows"], 200)
            w = worst.setdefault(c, [0.0, ""])
            if fig["r_minus_l_deg"] > w[0]:
                worst[c] = [fig["r_minus_l_deg"], f"{obj} seed {seed}"]
        for c, (deg, where) in worst.items():
            print(f"  {c}: worst final |gamma^r - gamma^l| {deg:.2f} deg ({where}) over {seeds} seeds; "
                  f"{flagged[c]} runs flagged", file=sys.stderr)

    def controller_run_figures(self, controller, out, check_schema):
        lsum, rsum = scenario.summaries(out)
        remote = scenario.read_csv(os.path.join(out, "remote.csv"))  # 20 Hz; the local's 200 Hz rows are not needed
        self.assertEqual(lsum["controller"], controller)
        if check_schema:
            # Every summary figure the schema documents is in the summary, and defined once.
            for side, summary in (("local", lsum), ("remote", rsum)):
                with open(os.path.join(out, f"{side}_schema.json")) as f:
                    documented = json.load(f)["summary"]
                self.assertGreater(len(documented), 5)
                self.assertEqual(len({d["path"] for d in documented}), len(documented))
                for d in documented:
                    node = summary
                    for key in d["path"].split("."):
                        self.assertIn(key, node, f"{side}: {d['path']} documented but not in the summary")
                        node = node[key]
        # (No wall is asserted: with the `paper` operator the round objects' reach is beyond its
        # pushes under some schemes; the scenario profile's test above has one.)
        return {"dropped": rsum["grasp"]["object_dropped"], "unstable": lsum["stability"]["unstable"],
                "stability": lsum["stability"], "remote_rows": len(remote),
                "vs_true_deg": abs(rsum["grasp"]["truth"]["tracking_vs_true_final_rad"]) * scenario.RAD_TO_DEG,
                "r_minus_l_deg": abs(lsum["final_gamma_r_rad"] - lsum["final_gamma_l_rad"]) * scenario.RAD_TO_DEG}


if __name__ == "__main__":
    testmain.main()
