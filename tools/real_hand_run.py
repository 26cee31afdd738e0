#!/usr/bin/python3
"""The real-hand path end to end, in real time: hand_emulator (an SDH2 and its DSACON32m on
ptys or TCP, backed by the MuJoCo hand), remote_station --hand sdh2 driving it through the
drivers a lab would run, and local_station with a simulated operator over UDP. Judged by the
emulator's truth (the object's true angle and the pads' true forces are on the emulator's side
of the line), with the bars of the real-hand issue.

Usage: tools/real_hand_run.py [--transport pty|tcp] [--operator paper] [--object box40]
                              [--fault T:DEVICE:KIND[:DURATION[:RATE]] ...] [--out DIR] [--json]
Prints the figures (JSON with --json). tests/integration/test_real_hand.py asserts them."""
import argparse
import bisect
import csv
import json
import os
import re
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import docs_meta  # noqa: E402
import telemetry  # noqa: E402
from telemetry import RAD_TO_DEG  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BUILD = os.environ.get("TELEMANIP_BUILD", os.path.join(ROOT, "build"))
EMULATOR = os.path.join(BUILD, "sim", "hand_emulator")
LOCAL = os.path.join(BUILD, "local_station", "local_station")
REMOTE = os.path.join(BUILD, "remote_station", "remote_station")

# The `paper` profile (sim/haptic/src/operator_profile.cpp): holds inside the reach end at
# these times [s] from the local's start, and it pushes beyond reach three times.
PAPER_HOLD_ENDS_S = (12.0, 26.0, 41.0, 59.5)
PAPER_PUSHES = 3
PAPER_DURATION_S = 60.0
HAND_FAULT_FLAG = 1 << 9  # protocol/messages.hpp kFlagHandFault


def wait_for(path, pattern, proc, timeout_s):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            with open(path) as f:
                raise RuntimeError(f"{path}: the program exited early:\n{f.read()}")
        with open(path) as f:
            m = re.search(pattern, f.read())
        if m:
            return m
        time.sleep(0.05)
    with open(path) as f:
        raise TimeoutError(f"{pattern!r} not in {path}:\n{f.read()}")


def read_plain_csv(path):
    with open(path) as f:
        rows = []
        for r in csv.DictReader(f):
            try:
                rows.append({k: float(v) for k, v in r.items()})
            except (TypeError, ValueError):
                pass  # a partial last line
        return rows


def read_faults(path):
    with open(path) as f:
        return [{"t_s": float(r["t_s"]), "device": r["device"], "kind": r["kind"], "duration_s": float(r["duration_s"])}
                for r in csv.DictReader(f)]


def rss_kb(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            return next(int(line.split()[1]) for line in f if line.startswith("VmRSS:"))
    except (OSError, StopIteration):
        return None


def run(out, transport="pty", operator="paper", duration_s=PAPER_DURATION_S, obj="box40", faults=(), seed=1,
        emulator_args=(), rss_every_s=10.0, station_args=()):
    """Runs the three programs; returns their exit codes and the remote's and the emulator's
    resident memory sampled while the operator ran ([t_s, remote_kb, emulator_kb] rows)."""
    os.makedirs(out, exist_ok=True)
    key = os.path.join(out, "psk.key")
    subprocess.run([LOCAL, "--keygen", key], check=True, stdout=subprocess.DEVNULL)
    if transport == "pty":
        sdh2, dsa = f"pty:{out}/sdh2", f"pty:{out}/dsa"
    else:
        sdh2, dsa = "tcp:127.0.0.1:0", "tcp:127.0.0.1:0"
    elog_path, rlog_path, llog_path = (os.path.join(out, n) for n in ("emulator.log", "remote.log", "local.log"))
    fault_args = [a for f in faults for a in ("--fault", f)]
    with open(elog_path, "w") as elog:
        emu = subprocess.Popen([EMULATOR, "--object", obj, "--sdh2", sdh2, "--dsa", dsa, "--out", os.path.join(out, "emulator"),
                                "--dsa-boot-s", "1.0", "--seed", str(seed), "--dsa-clock-start-ms", "4294960000",
                                *fault_args, *emulator_args], stdout=elog, stderr=subprocess.STDOUT)
    remote = local = None
    rss = []
    try:
        m = wait_for(elog_path, r"SDH2 on (\S+?)(?: \(|,).*DSACON32m on (\S+?)(?: \(|,)", emu, 20)
        sdh2_addr, dsa_addr = m.group(1), m.group(2)
        with open(rlog_path, "w") as rlog:
            remote = subprocess.Popen([REMOTE, "--hand", "sdh2", "--sdh2-port", sdh2_addr, "--dsa-port", dsa_addr,
                                       "--key-file", key, "--bind", "127.0.0.1:0", "--duration", "0",
                                       "--log-dir", os.path.join(out, "run"), *station_args],
                                      stdout=rlog, stderr=subprocess.STDOUT)
        port = int(wait_for(rlog_path, r"listening on [^ ,]+:(\d+)", remote, 30).group(1))
        wait_for(rlog_path, r"grasp -> holding", remote, 30)
        with open(llog_path, "w") as llog:
            local = subprocess.Popen([LOCAL, "--key-file", key, "--remote", f"127.0.0.1:{port}", "--operator", operator,
                                      "--duration", str(duration_s), "--log-dir", os.path.join(out, "run"),
                                      *station_args],
                                     stdout=llog, stderr=subprocess.STDOUT)
            t0 = time.monotonic()
            next_sample = t0
            while local.poll() is None:
                if time.monotonic() > t0 + duration_s + 60:
                    local.kill()
                    raise TimeoutError("local_station did not end")
                if time.monotonic() >= next_sample:
                    rss.append([time.monotonic() - t0, rss_kb(remote.pid), rss_kb(emu.pid)])
                    next_sample += rss_every_s
                time.sleep(0.2)
    finally:
        for p in (remote, emu):
            if p is not None and p.poll() is None:
                p.send_signal(2)
                try:
                    p.wait(timeout=20)
                except subprocess.TimeoutExpired:
                    p.kill()
    return {"out": out, "local_rc": local.returncode if local else None,
            "remote_rc": remote.returncode if remote else None, "rss_kb": rss}


def run_sim_pair(out, operator="paper", duration_s=PAPER_DURATION_S, obj="box40", station_args=()):
    """The same stations with the simulated hand (MuJoCo inside the remote's loop), for the
    side-by-side loop lateness; returns the remote summary's loop block."""
    os.makedirs(out, exist_ok=True)
    key = os.path.join(out, "psk.key")
    subprocess.run([LOCAL, "--keygen", key], check=True, stdout=subprocess.DEVNULL)
    rlog_path = os.path.join(out, "remote.log")
    with open(rlog_path, "w") as rlog:
        remote = subprocess.Popen([REMOTE, "--object", obj, "--key-file", key, "--bind", "127.0.0.1:0",
                                   "--duration", "0", "--log-dir", os.path.join(out, "run"), *station_args],
                                  stdout=rlog, stderr=subprocess.STDOUT)
    try:
        port = int(wait_for(rlog_path, r"listening on [^ ,]+:(\d+)", remote, 30).group(1))
        wait_for(rlog_path, r"grasp -> holding", remote, 30)
        with open(os.path.join(out, "local.log"), "w") as llog:
            subprocess.run([LOCAL, "--key-file", key, "--remote", f"127.0.0.1:{port}", "--operator", operator,
                            "--duration", str(duration_s), "--log-dir", os.path.join(out, "run"), *station_args],
                           stdout=llog, stderr=subprocess.STDOUT, timeout=duration_s + 60)
    finally:
        remote.send_signal(2)
        remote.wait(timeout=20)
    _, remote_side = telemetry.load_run(os.path.join(out, "run"))
    return remote_side.summary["loop"]


def value_at(times, rows, t, key):
    i = bisect.bisect_left(times, t)
    i = min(max(i, 0), len(rows) - 1)
    return rows[i][key]


def figures(out, hold_ends_s=PAPER_HOLD_ENDS_S, pushes=PAPER_PUSHES):
    """The bars' figures of one run folder."""
    local_side, remote_side = telemetry.load_run(os.path.join(out, "run"))
    local, remote, rsum = local_side.rows, remote_side.rows, remote_side.summary
    truth = read_plain_csv(os.path.join(out, "emulator", "emulator_truth.csv"))
    faults = read_faults(os.path.join(out, "emulator", "emulator_faults.csv"))
    truth_t = [r["t_s"] for r in truth]
    fd, band = remote_side.schema.force_band()
    t_local0, t_local1 = local[0]["t_s"], local[-1]["t_s"]
    holding = remote_side.schema.level("grasp_state", "holding")
    hold_rows = [r for r in remote if r["grasp_state"] == holding and t_local0 <= r["t_s"] <= t_local1]
    # The true grip while the station holds (the emulator's truth rows at 100 Hz in that span).
    t_hold0 = min(r["t_s"] for r in remote if r["grasp_state"] == holding)
    grip = [0.5 * (r["f1_true_n"] + r["f2_true_n"]) for r in truth if t_hold0 <= r["t_s"] <= t_local1]
    in_band = sum(abs(g - fd) <= band for g in grip) / len(grip) if grip else 0.0
    # B episodes (gaps under 0.15 s merged) while the operator ran, hand faults not counted.
    episodes, last_b = 0, None
    fault_cause = remote_side.schema.level("b_cause", "hand_fault")
    for r in hold_rows:
        if r["b"] == 1 and r["b_cause"] != fault_cause:
            if last_b is None or r["t_s"] - last_b > 0.15:
                episodes += 1
            last_b = r["t_s"]
    local_t = [r["t_s"] for r in local]
    station_err, true_err = [], []
    for h in hold_ends_s:
        w = [r for r in local if t_local0 + h - 0.5 <= r["t_s"] <= t_local0 + h]
        errs = sorted((r["gamma_l_rad"] - r["gamma_r_rx_rad"]) * RAD_TO_DEG for r in w)
        station_err.append(errs[len(errs) // 2] if errs else float("nan"))
        t = t_local0 + h
        true_err.append((value_at(local_t, local, t, "gamma_l_rad") - value_at(truth_t, truth, t, "gamma_true_rad")) * RAD_TO_DEG)
    f = {
        "grip_in_band": in_band,
        "b_episodes_per_push": episodes / pushes,
        "hold_end_errors_deg": station_err,
        "hold_end_true_errors_deg": true_err,
        "dropped": any(r["object_dropped"] for r in truth),
        "checker_iterations": rsum["checker_iterations"],
        "checker_slots_without_new_frame": rsum["checker_slots_without_new_frame"],
        "checker_iterations_waiting_for_hand": rsum["checker_iterations_waiting_for_hand"],
        "tactile_frames_stale": rsum["tactile_frames_stale"],
        "driver": rsum["hand_driver"],
        "remote_loop_p99_us": rsum["loop"]["lateness_p99_us"],
        "hand_faults": rsum["hand_faults"],
        "faults": [],
    }
    # Each line fault: when the station latched it, when the operator saw it, how the object moved.
    latched, cleared = rsum["hand_fault_latched_at_s"], rsum["hand_fault_cleared_at_s"]
    for x in faults:
        t0 = x["t_s"]
        lat = next((t for t in latched if t >= t0 - 0.01), None)
        seen = next((r["t_s"] for r in local if r["t_s"] >= t0 and int(r["remote_flags"]) & HAND_FAULT_FLAG), None)
        clr = next((t for t in cleared if lat is not None and t > lat), None)
        entry = {"kind": x["kind"], "device": x["device"], "at_s": t0 - t_local0,
                 "latched_after_s": None if lat is None else lat - t0,
                 "operator_saw_after_s": None if seen is None else seen - t0,
                 "rearmed_after_s": None if clr is None else clr - t0}
        if clr is not None:
            # The object and the fingers across the re-arm: no jump (the Checker's own steps
            # move them 0.25 deg per 50 ms at most, so 100 ms either side).
            span = [r for r in truth if clr - 0.1 <= r["t_s"] <= clr + 0.1]
            if span:
                g = [r["gamma_true_rad"] * RAD_TO_DEG for r in span]
                q = [[r[k] * RAD_TO_DEG for r in span] for k in ("q_l1_rad", "q_l2_rad", "q_r1_rad", "q_r2_rad")]
                entry["true_angle_jump_at_rearm_deg"] = max(g) - min(g)
                entry["joint_jump_at_rearm_deg"] = max(max(c) - min(c) for c in q)
        f["faults"].append(entry)
    return f


# The README's runs: the test's two scenarios (tests/integration/test_real_hand.py).
README_RUNS = (
    ("ptys: cable pulled in a hold, 10 % corrupted frames in a push", "pty", ("14:sdh2:close:1.5", "20:dsa:crc:6:0.1")),
    ("TCP: pinch motors stuck 4 s in a turn, then the tactile line pulled", "tcp", ("9:sdh2:refuse:4", "16:dsa:close:1.5")),
)


def measure_for_readme(out, json_path):
    data = {"meta": docs_meta.collect(f"tools/real_hand_run.py --figures {os.path.relpath(json_path, ROOT)}"), "runs": []}
    for i, (label, transport, faults) in enumerate(README_RUNS):
        d = os.path.join(out, transport)
        r = run(d, transport, faults=faults)
        f = figures(d)
        f.update(r)
        f["label"] = label
        if i == 0:
            f["sim_hand_loop"] = run_sim_pair(os.path.join(out, "sim_hand"))
        f.pop("rss_kb", None)
        data["runs"].append(f)
    docs_meta.write_json(json_path, data)


def render(data):
    """The README's table of the real-hand runs (tools/refresh_docs.py --real-hand)."""
    lines = ["| run | true grip in f_d ± 1.5 N | B episodes per push | worst hold-end error (station) | dropped "
             "| fault latched after | operator saw it after | re-armed after | jump at re-arm (object, fingers) "
             "| frame to targets p50 / p99 | remote loop lateness p99 |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for f in data["runs"]:
        x = next((y for y in f["faults"] if y["kind"] == "close"), {})
        d = f["driver"]
        jump = (f"{x.get('true_angle_jump_at_rearm_deg', float('nan')):.2f} / {x.get('joint_jump_at_rearm_deg', float('nan')):.2f} deg"
                if x else "-")
        lines.append(f"| {f['label']} | {100 * f['grip_in_band']:.1f} % | {f['b_episodes_per_push']:g} "
                     f"| {max(abs(e) for e in f['hold_end_errors_deg']):.2f} deg | {'yes' if f['dropped'] else 'no'} "
                     f"| {1e3 * x['latched_after_s']:.0f} ms | {1e3 * x['operator_saw_after_s']:.0f} ms "
                     f"| {x['rearmed_after_s']:.2f} s | {jump} "
                     f"| {d['frame_to_targets_p50_ms']:.0f} / {d['frame_to_targets_p99_ms']:.0f} ms | {f['remote_loop_p99_us']:.0f} us |")
    f0 = data["runs"][0]
    sim = f0["sim_hand_loop"]
    dsa = f0["driver"]["dsa"]
    lines += ["", f"Corrupted frames in the first run: {dsa['crc_errors']} CRC errors and {dsa['frame_errors']} bad frames "
              f"counted and dropped, {f0['checker_iterations']} Checker decisions on {dsa['frames']} frames (never two on one), "
              f"{f0['tactile_frames_stale']} refused as stale. The remote loop's lateness p99 with `--hand sim` in the "
              f"same scenario, without the emulator beside it: {sim['lateness_p99_us']:.0f} us (not the same load; the "
              f"side-by-side comparison under the same load is the next table). Without a stuck motor the targets "
              f"turned the pinch at most {f0['driver']['sdh2']['max_lead_beyond_grip_deg']:.2f} deg further than its axes "
              f"(`behind_deg` is 1 deg), and {f0['checker_iterations_waiting_for_hand']} decisions waited for the hand."]
    for f in data["runs"]:
        stuck = next((y for y in f["faults"] if y["kind"] == "refuse"), None)
        if stuck:
            d = f["driver"]["sdh2"]
            lines += ["", f"Stuck pinch motors in the run \"{f['label']}\": the station stopped stepping once the targets "
                      f"turned the pinch `behind_deg` further than its axes ({f['checker_iterations_waiting_for_hand']} Checker "
                      f"decisions waited for the hand; the largest lead was {d['max_lead_beyond_grip_deg']:.2f} deg), the driver "
                      f"latched \"does not follow\" {stuck['latched_after_s']:.2f} s after the motors stopped and re-armed "
                      f"{stuck['rearmed_after_s']:.2f} s after, {f['hand_faults']} hand faults latched in the run in all; the hold "
                      f"ends above are after the motors moved again."]
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--transport", choices=("pty", "tcp"), default="pty")
    ap.add_argument("--operator", default="paper")
    ap.add_argument("--object", default="box40")
    ap.add_argument("--duration", type=float, default=PAPER_DURATION_S)
    ap.add_argument("--fault", action="append", default=[])
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--figures", metavar="JSON", help="run the README's scenarios and write their figures here")
    ap.add_argument("--compare-sim", action="store_true",
                    help="then the same stations with --hand sim, for the loop lateness side by side")
    a = ap.parse_args()
    out = a.out or tempfile.mkdtemp(prefix="telemanip_real_hand_")
    if a.figures:
        measure_for_readme(out, a.figures)
        return
    r = run(out, a.transport, a.operator, a.duration, a.object, a.fault, a.seed)
    f = figures(out)
    f.update(r)
    if a.compare_sim:
        f["sim_hand_loop"] = run_sim_pair(os.path.join(out, "sim_hand"), a.operator, a.duration, a.object)
    print(json.dumps(f, indent=2) if a.json else "\n".join(f"{k}: {v}" for k, v in f.items()))


if __name__ == "__main__":
    main()
