#!/usr/bin/python3
"""The simulator's settings measured, not guessed: for each variant of the pad contacts and of
MuJoCo's solver, what it costs (the runner's speed on the paper scenario, box40, median of
three; the slowest shipped object on the reach scenario) and what it does to the contact truth
(the contact audit's bars, worst over every shipped object).

Usage: tools/sim_settings.py [--build DIR] [--jobs N] [--json PATH] [--out DIR]
Prints one Markdown table; with --json also its figures (tools/refresh_docs.py renders them
into the README's decisions)."""
import argparse
import json
import os
import statistics
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import contact_audit  # noqa: E402
import docs_meta  # noqa: E402

ROOT = docs_meta.ROOT

# (name, runner options). The first is the collider's baseline (MuJoCo's MPR on every pad
# column, the simulator before the analytic collider); the second the analytic collider with a
# solver contact per column in touch (the default before line ends); the third is the default.
VARIANTS = [
    ("MPR on the column meshes, noslip 8", ["--pad-contacts=mujoco"]),
    ("analytic pads, every column, noslip 8", ["--pad-line-contacts=columns"]),
    ("analytic pads, line ends, noslip 8 (default)", []),
    ("line ends, noslip 4", ["--noslip-iterations=4"]),
    ("line ends, noslip 2", ["--noslip-iterations=2"]),
    ("line ends, noslip 0", ["--noslip-iterations=0"]),
    ("line ends, no noslip, impratio 100", ["--noslip-iterations=0", "--impratio=100"]),
    ("line ends, Newton tolerance 1e-6", ["--solver-tolerance=1e-6"]),
    ("line ends, Newton 10 iterations", ["--solver-iterations=10"]),
    ("line ends, pyramidal cones", ["--friction-cone=pyramidal"]),
]

# The contact issue's bars (README "What the object feels").
BARS = {"grip_in_band": 0.98, "pad_force_rms_n": 0.3, "contact_p90_mm": 0.5, "b_episodes_per_push": 1}


def speed(sim, extra, out):
    """Median x real time of three 60 s paper runs on box40."""
    xs = []
    for i in range(3):
        d = f"{out}_speed{i}"
        subprocess.run([sim, "--quiet", "--duration", "60", "--out", d, *extra], check=True,
                       stdout=subprocess.DEVNULL, timeout=600)
        with open(os.path.join(d, "remote_summary.json")) as f:
            xs.append(json.load(f)["virtual_time"]["x_real_time"])
    return statistics.median(xs)


def measure(sim, name, extra, out_dir, jobs):
    out = os.path.join(out_dir, "".join(c if c.isalnum() else "_" for c in name))
    objs = contact_audit.shipped_objects()
    with ThreadPoolExecutor(jobs) as pool:
        reach = list(pool.map(lambda o: contact_audit.audit_reach(sim, o, f"{out}_reach_{o}", extra), objs))
        wall = list(pool.map(lambda o: contact_audit.audit_wall(sim, o, f"{out}_paper_{o}", extra), objs))
    slowest = min(reach, key=lambda r: r["x_real_time"])
    return {
        "name": name,
        "options": " ".join(extra) or "(defaults)",
        "paper_box40_x": speed(sim, extra, out),
        "reach_slowest_x": slowest["x_real_time"],
        "reach_slowest_object": slowest["object"],
        "grip_in_band_min": min(r["grip_in_band"] for r in reach),
        "pad_force_rms_max_n": max(r["pad_force_rms_n"] for r in reach),
        "contact_p90_max_mm": max(r["contact_p90_mm"] for r in reach),
        "hold_end_max_deg": max(max(abs(e) for e in r["hold_end_errors_deg"]) for r in reach),
        "true_motion_b_max_deg": max(r["true_motion_while_b_deg"] for r in reach),
        "b_episodes_max": max(r["b_episodes_per_push"] for r in reach),
        "dropped": sum(1 for r in reach if r["dropped"]),
        "tau_ratio_min": min((w["tau_ratio"] for w in wall if w["tau_ratio"]), default=None),
    }


def holds_bars(v):
    return (v["grip_in_band_min"] >= BARS["grip_in_band"] and v["pad_force_rms_max_n"] <= BARS["pad_force_rms_n"]
            and v["contact_p90_max_mm"] <= BARS["contact_p90_mm"] and v["b_episodes_max"] <= BARS["b_episodes_per_push"]
            and v["dropped"] == 0)


def render(data):
    lines = ["| setting | paper, box40 (median of 3) | reach, slowest object | true grip in band (worst) "
             "| pad − true RMS (worst) | contact point p90 (worst) | hold end (worst) | true motion while B = 1 (worst) "
             "| B episodes per push (worst) | dropped | contact bars |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for v in data["variants"]:
        lines.append(f"| {v['name']} | {v['paper_box40_x']:.0f}x | {v['reach_slowest_x']:.0f}x (`{v['reach_slowest_object']}`) "
                     f"| {100 * v['grip_in_band_min']:.1f} % | {v['pad_force_rms_max_n']:.3f} N | {v['contact_p90_max_mm']:.2f} mm "
                     f"| {v['hold_end_max_deg']:.2f} deg | {v['true_motion_b_max_deg']:.2f} deg | {v['b_episodes_max']:g} "
                     f"| {v['dropped']} | {'held' if holds_bars(v) else '**missed**'} |")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default="/tmp/sim_settings")
    ap.add_argument("--json", help="also write the figures to this file")
    a = ap.parse_args()
    sim = os.path.join(a.build, "sim", "telemanip_sim")
    os.makedirs(a.out, exist_ok=True)
    variants = [measure(sim, name, extra, a.out, a.jobs) for name, extra in VARIANTS]
    data = {"meta": docs_meta.collect("tools/sim_settings.py"), "variants": variants}
    print(render(data))
    if a.json:
        docs_meta.write_json(a.json, data)


if __name__ == "__main__":
    main()
