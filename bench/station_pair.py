"""Both real stations at 1 kHz for a while, under /usr/bin/time, with extra options on each:
the benchmarks that measure what an option costs the real programs (console_bench.py,
recording_bench.py) run pairs of these side by side. Python stdlib only."""
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tools"))
from program_logs import wait_for  # noqa: E402


def cpu_pct(time_file):
    u, s, e = map(float, open(time_file).read().split()[-3:])
    return 100 * (u + s) / e


def median(values):
    v = sorted(values)
    return v[len(v) // 2] if len(v) % 2 else 0.5 * (v[len(v) // 2 - 1] + v[len(v) // 2])


def run_pair(build, seconds, d, local_extra=(), remote_extra=(), during=None):
    """Runs the pair in directory d (created); during(local_log, remote_log) is called once
    both are up and returns a function called when the local has finished. Returns
    {"local": (lateness p50, p99 [us], CPU [% of a core]), "remote": (...), "local_summary",
    "remote_summary"}."""
    key = os.path.join(os.path.dirname(d), "k.key")
    if not os.path.exists(key):
        subprocess.run([f"{build}/local_station/local_station", "--keygen", key], check=True, stdout=subprocess.DEVNULL)
    os.makedirs(d)
    rlog, llog = os.path.join(d, "remote.log"), os.path.join(d, "local.log")
    remote = subprocess.Popen(["/usr/bin/time", "-f", "%U %S %e", "-o", f"{d}/remote.time",
                               f"{build}/remote_station/remote_station", "--key-file", key, "--bind", "127.0.0.1:0",
                               "--object", "ellipsoid_25x18", "--duration", "0", "--log-dir", d, *remote_extra],
                              stdout=open(rlog, "w"), stderr=subprocess.STDOUT)
    port = wait_for(rlog, r"listening on [^ ,]+:(\d+)").group(1)
    local = subprocess.Popen(["/usr/bin/time", "-f", "%U %S %e", "-o", f"{d}/local.time",
                              f"{build}/local_station/local_station", "--key-file", key, "--remote",
                              f"127.0.0.1:{port}", "--operator", "sine", "--duration", str(seconds), "--log-dir", d,
                              *local_extra], stdout=open(llog, "w"), stderr=subprocess.STDOUT)
    finish = during(llog, rlog) if during else None
    local.wait()
    if finish:
        finish()
    # The station is the child of /usr/bin/time, which ignores SIGINT.
    subprocess.run(["pkill", "-INT", "-P", str(remote.pid)], check=False)
    remote.wait()
    lsum = json.load(open(f"{d}/local_summary.json"))
    rsum = json.load(open(f"{d}/remote_summary.json"))
    return {"local": (lsum["loop"]["lateness_p50_us"], lsum["loop"]["lateness_p99_us"], cpu_pct(f"{d}/local.time")),
            "remote": (rsum["loop"]["lateness_p50_us"], rsum["loop"]["lateness_p99_us"], cpu_pct(f"{d}/remote.time")),
            "local_summary": lsum, "remote_summary": rsum}
