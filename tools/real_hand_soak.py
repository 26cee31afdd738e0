#!/usr/bin/python3
"""The real-hand soak: 30 min through the emulator at 30 fps with a fault injected every minute
(each kind in turn on both lines: cable pulls, stalls, garbage, dropped bytes, CRC and RLE
errors, error replies), a slow sine operator. Reports every fault's latch and re-arm, the
longest gap in the remote's telemetry (a stall), and the resident memory growth of the remote
station and the emulator. Not part of the test suite (it runs 30 min).

Usage: tools/real_hand_soak.py [--minutes 30] [--out DIR]"""
import argparse
import json
import math
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import real_hand_run  # noqa: E402
import telemetry  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--minutes", type=float, default=30.0)
    ap.add_argument("--out")
    a = ap.parse_args()
    out = a.out or tempfile.mkdtemp(prefix="telemanip_soak_")
    os.makedirs(out, exist_ok=True)
    duration = a.minutes * 60.0
    profile = os.path.join(out, "sine.csv")
    with open(profile, "w") as f:
        f.write("t_s,gamma_target_rad\n")
        t = 0.0
        while t <= duration + 1:
            f.write(f"{t:.1f},{math.radians(6.0) * math.sin(2 * math.pi * t / 20.0):.6f}\n")
            t += 0.5
    r = real_hand_run.run(out, "pty", operator=profile, duration_s=duration,
                          emulator_args=("--fault-every", "60"), rss_every_s=30.0)
    _, remote = telemetry.load_run(os.path.join(out, "run"))
    gaps = [b["t_s"] - a_["t_s"] for a_, b in zip(remote.rows, remote.rows[1:])]
    faults = real_hand_run.read_faults(os.path.join(out, "emulator", "emulator_faults.csv"))
    rsum = remote.summary
    rss = [x for x in r["rss_kb"] if x[1] and x[2]]
    first = next((x for x in rss if x[0] >= 60.0), rss[0])
    figures = {
        "minutes": a.minutes,
        "faults_injected": len(faults),
        "faults_latched": len(rsum["hand_fault_latched_at_s"]),
        "faults_cleared": len(rsum["hand_fault_cleared_at_s"]),
        "still_faulted_at_end": len(rsum["hand_fault_latched_at_s"]) != len(rsum["hand_fault_cleared_at_s"]),
        "longest_telemetry_gap_s": max(gaps) if gaps else None,
        "remote_rss_growth_kb": rss[-1][1] - first[1],
        "emulator_rss_growth_kb": rss[-1][2] - first[2],
        "remote_rss_kb": [first[1], rss[-1][1]],
        "final_grasp": rsum["grasp"]["final_state"],
        "dropped": any(row["object_dropped"] for row in real_hand_run.read_plain_csv(
            os.path.join(out, "emulator", "emulator_truth.csv"))),
        "driver": rsum["hand_driver"],
        "local_rc": r["local_rc"],
        "remote_rc": r["remote_rc"],
        "out": out,
    }
    print(json.dumps(figures, indent=2))


if __name__ == "__main__":
    main()
