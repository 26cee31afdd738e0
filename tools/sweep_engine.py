#!/usr/bin/python3
"""Runs telemanip_sim over a list of points, on this machine's cores or on a Dask cluster.

A point is a dict of runner options ({"object": "box40", "delay-l2r": "constant:delay=0.65",
"k": 15, ...}, each key a telemanip_sim long option). Its id is the SHA-256 of its canonical
JSON, so a point is the same point wherever it runs. run_point() runs it in a scratch folder
and returns a small result: the summaries' figures the maps need, the SHA-256 of local.csv and
remote.csv (the runner is deterministic for a point: the hashes must agree wherever it ran),
and how long the point took. run_points() keeps every result as one line of
OUT/points.jsonl, appended as each point finishes, and skips the points already there: a rerun
resumes where the last one stopped. Each result names the commit its runner was built from; after
a rebuild that changes results, start a fresh OUT (the resume does not compare commits).

    engine = run_points(points, out_dir)                                   # local cores
    engine = run_points(points, out_dir, scheduler="tcp://HOST:8786")      # a Dask cluster

A Dask worker needs the project installed (the .deb or an install prefix): telemanip_sim on
its PATH or in TELEMANIP_SIM, and this module importable (PYTHONPATH=.../share/telemanip/tools).
"""
import concurrent.futures
import hashlib
import json
import os
import shutil
import socket
import subprocess
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def point_id(point):
    return hashlib.sha256(json.dumps(point, sort_keys=True, separators=(",", ":")).encode()).hexdigest()[:16]


def find_sim():
    """The runner binary on this host: $TELEMANIP_SIM, then the build tree beside these tools
    (a checkout), then the install prefix beside them (share/telemanip/tools -> bin), then PATH."""
    candidates = [os.environ.get("TELEMANIP_SIM"),
                  os.path.join(HERE, "..", "build", "sim", "telemanip_sim"),
                  os.path.join(HERE, "..", "..", "..", "bin", "telemanip_sim"),
                  shutil.which("telemanip_sim")]
    for c in candidates:
        if c and os.access(c, os.X_OK):
            return os.path.abspath(c)
    raise FileNotFoundError("telemanip_sim not found: set TELEMANIP_SIM or install the project")


def sha256_of(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _figures(local_summary, remote_summary):
    """The figures a map cell needs, from the C++ summaries (their one definition)."""
    st, m = local_summary["stability"], local_summary["metrics"]
    truth = remote_summary["grasp"]["truth"]
    return {
        "unstable": st["unstable"],
        "verdict": st["verdict"],
        "tracking_vs_true_rms_rad": truth["tracking_vs_true_rms_rad"],
        "tracking_vs_true_final_rad": truth["tracking_vs_true_final_rad"],
        "free_motion_tau_rms_nm": m["free_motion_tau_rms_nm"],
        "wall_stiffness_felt_nm_per_rad": m["wall"]["stiffness_felt_nm_per_rad"],
        "wall_max_penetration_rad": m["wall"]["max_penetration_rad"],
        "wall_felt_delay_s": m["wall"]["felt_delay_mean_s"],
        "passivity_controller_dissipated_j": local_summary["port"]["passivity_controller_dissipated_j"],
        "operator_work_min_j": m["energy"]["operator_work_min_j"],
        "controller": local_summary["controller"],
        "object_dropped": remote_summary["grasp"]["object_dropped"],
        "true_grip_in_band": truth["grip_within_fd_1p5_fraction"],
        # What the operator is shown against what it commands, at the end (issue #30's figure).
        "final_gamma_r_minus_l_rad": local_summary["final_gamma_r_rad"] - local_summary["final_gamma_l_rad"],
    }


def run_point(point):
    """Runs one point here (a local thread or a Dask worker) and returns its result."""
    started = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="telemanip_point_") as out:
        argv = [find_sim(), "--quiet", "--out", out]
        for key, value in sorted(point.items()):
            if value is True:
                argv.append(f"--{key}")
            elif value is not False and value is not None:
                argv += [f"--{key}", str(value)]
        proc = subprocess.run(argv, capture_output=True, text=True, timeout=3600)
        result = {"id": point_id(point), "point": point, "host": socket.gethostname(), "exit_code": proc.returncode}
        if proc.returncode != 0:
            result["error"] = (proc.stderr or proc.stdout).strip().splitlines()[-1:]
        else:
            with open(os.path.join(out, "local_summary.json")) as f:
                lsum = json.load(f)
            with open(os.path.join(out, "remote_summary.json")) as f:
                rsum = json.load(f)
            result.update(_figures(lsum, rsum))
            with open(os.path.join(out, "local_schema.json")) as f:
                result["commit"] = json.load(f)["commit"]  # the build that produced these bytes
            result["csv_sha256"] = {name: sha256_of(os.path.join(out, name)) for name in ("local.csv", "remote.csv")}
    result["runtime_s"] = time.monotonic() - started
    return result


def load_done(path):
    done = {}
    if os.path.exists(path):
        with open(path) as f:
            for line in f:
                line = line.strip()
                if line:
                    try:
                        r = json.loads(line)
                    except ValueError:
                        continue  # a line cut by a killed run: that point runs again
                    done[r["id"]] = r
    return done


class Engine:
    """What run_points() did: the results by point id and how fast it went."""

    def __init__(self, results, ran, wall_s, slots, where):
        self.results, self.ran, self.wall_s, self.slots, self.where = results, ran, wall_s, slots, where

    def points_per_s(self):
        return len(self.ran) / self.wall_s if self.wall_s > 0 else float("nan")

    def overhead_fraction(self):
        """Time per point beyond the point's own runtime, as a fraction of it: the engine's
        cost (scheduling, transfer, this process), with every slot kept busy."""
        if not self.ran:
            return float("nan")
        mean_runtime = sum(r["runtime_s"] for r in self.ran) / len(self.ran)
        slot_time_per_point = self.wall_s * self.slots / len(self.ran)
        return slot_time_per_point / mean_runtime - 1.0


class LocalDaskCluster:
    """A real Dask cluster on this host, for the tests and the benchmark: `dask scheduler` and
    `workers` `dask worker` processes (one thread each), stopped on exit. The workers import
    this module from these tools and run the runner given by TELEMANIP_SIM (or found here)."""

    def __init__(self, workers, log_dir):
        self.workers, self.log_dir = workers, log_dir
        self.procs, self.logs = [], []

    def __enter__(self):
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            port = s.getsockname()[1]
        self.address = f"tcp://127.0.0.1:{port}"
        env = dict(os.environ, PYTHONPATH=HERE, TELEMANIP_SIM=find_sim())
        os.makedirs(self.log_dir, exist_ok=True)

        def start(name, argv):
            log = open(os.path.join(self.log_dir, name + ".log"), "w")
            self.logs.append(log)
            self.procs.append(subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, env=env))

        start("scheduler", ["dask", "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"])
        for i in range(self.workers):
            start(f"worker{i}", ["dask", "worker", self.address, "--nthreads", "1", "--nworkers", "1",
                                 "--no-dashboard", "--name", f"w{i}", "--local-directory", self.log_dir])
        from distributed import Client
        with Client(self.address, timeout="60s") as client:
            client.wait_for_workers(self.workers, timeout=60)
        return self

    def __exit__(self, *exc):
        for p in reversed(self.procs):
            p.terminate()
        for p in self.procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
        for log in self.logs:
            log.close()
        return False


def run_points(points, out_dir, scheduler=None, jobs=None, progress=None):
    os.makedirs(out_dir, exist_ok=True)
    path = os.path.join(out_dir, "points.jsonl")
    done = load_done(path)
    todo = [p for p in points if point_id(p) not in done]
    ran = []
    started = time.monotonic()
    with open(path, "a") as log:
        def keep(r):
            log.write(json.dumps(r, sort_keys=True) + "\n")
            log.flush()
            done[r["id"]] = r
            ran.append(r)
            if progress:
                progress(r, len(ran), len(todo))

        if scheduler:
            from distributed import Client, as_completed  # Debian python3-distributed
            with Client(scheduler, timeout="30s") as client:
                slots = sum(w["nthreads"] for w in client.scheduler_info()["workers"].values())
                started = time.monotonic()  # the clock starts at the first submission, not the connect
                futures = client.map(run_point, todo, pure=False)
                for future in as_completed(futures):
                    keep(future.result())
            where = f"dask {scheduler}"
        else:
            slots = jobs or os.cpu_count() or 1
            with concurrent.futures.ThreadPoolExecutor(slots) as pool:  # each point is a subprocess
                for future in concurrent.futures.as_completed([pool.submit(run_point, p) for p in todo]):
                    keep(future.result())
            where = f"local, {slots} at once"
    wall_s = time.monotonic() - started
    return Engine({point_id(p): done[point_id(p)] for p in points}, ran, wall_s, slots, where)
