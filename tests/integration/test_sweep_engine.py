#!/usr/bin/python3
"""Integration: the sweep engine on this machine's cores and on a real Dask cluster on
localhost (a `dask scheduler` and two `dask worker` processes, started and stopped here). A
point's CSVs are the same bytes wherever it ran, and a rerun resumes from the points done."""
import json
import os
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import testmain  # noqa: E402

TOOLS = os.path.join(HERE, "..", "..", "tools")
sys.path.insert(0, TOOLS)
import sweep_engine  # noqa: E402

BUILD = os.environ.get("TELEMANIP_BUILD", os.path.join(HERE, "..", "..", "build"))
SIM = os.path.abspath(os.path.join(BUILD, "sim", "telemanip_sim"))
POINTS = [{"object": obj, "operator": "steps", "delay-l2r": delay, "delay-r2l": delay, "duration": 6, "seed": seed}
          for obj in ("box40", "prism_hex") for delay in ("none", "paper") for seed in (1, 2)]


try:
    import distributed  # noqa: F401  (Debian python3-distributed)
    HAVE_DASK = True
except ImportError:
    HAVE_DASK = False


class SweepEngine(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        os.environ["TELEMANIP_SIM"] = SIM
        cls.tmp = tempfile.TemporaryDirectory(prefix="telemanip_engine_")
        cls.local = sweep_engine.run_points(POINTS, os.path.join(cls.tmp.name, "local"), jobs=2)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_every_point_ran_and_left_its_hashes(self):
        self.assertEqual(len(self.local.ran), len(POINTS))
        for r in self.local.results.values():
            self.assertEqual(r["exit_code"], 0, r)
            self.assertEqual(len(r["csv_sha256"]["local.csv"]), 64)
            self.assertFalse(r["unstable"], r)
        # Different seeds of the same jittery point differ; the engine does not mix them up.
        hashes = {json.dumps(r["point"], sort_keys=True): r["csv_sha256"]["remote.csv"] for r in self.local.results.values()}
        # The seed also drives the texel noise (on by default), so even the 'none' points differ by seed.
        self.assertEqual(len(set(hashes.values())), len(POINTS))

    def test_a_rerun_resumes_from_the_points_done(self):
        out = os.path.join(self.tmp.name, "resume")
        first = sweep_engine.run_points(POINTS[:3], out, jobs=2)
        self.assertEqual(len(first.ran), 3)
        with open(os.path.join(out, "points.jsonl"), "a") as f:
            f.write('{"id": "cut-by-a-ki')  # a line cut by a killed run is ignored
        again = sweep_engine.run_points(POINTS, out, jobs=2)
        self.assertEqual(sorted(r["id"] for r in again.ran),
                         sorted(sweep_engine.point_id(p) for p in POINTS[3:]))
        for pid, r in again.results.items():
            self.assertEqual(r["csv_sha256"], self.local.results[pid]["csv_sha256"])

    @unittest.skipUnless(HAVE_DASK, "python3-distributed is not installed (scripts/install_deps.sh installs it)")
    def test_a_dask_cluster_gives_the_same_bytes(self):
        with sweep_engine.LocalDaskCluster(2, os.path.join(self.tmp.name, "dask")) as cluster:
            on_dask = sweep_engine.run_points(POINTS, os.path.join(self.tmp.name, "on_dask"), scheduler=cluster.address)
        self.assertEqual(len(on_dask.ran), len(POINTS))
        self.assertEqual(on_dask.slots, 2)
        for pid, r in on_dask.results.items():
            self.assertEqual(r["exit_code"], 0, r)
            self.assertEqual(r["csv_sha256"], self.local.results[pid]["csv_sha256"], r["point"])
        print(f"\npoints/s: local {self.local.points_per_s():.2f} ({self.local.where}), "
              f"dask {on_dask.points_per_s():.2f} ({on_dask.where}); engine overhead per point: "
              f"local {100 * self.local.overhead_fraction():.1f} %, dask {100 * on_dask.overhead_fraction():.1f} %")


if __name__ == "__main__":
    testmain.main()
