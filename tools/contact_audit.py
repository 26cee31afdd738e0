#!/usr/bin/python3
"""What the object feels, judged by the simulator's truth: the bars of the contact issue for
every shipped object (or the objects named), from telemanip_sim runs with the `reach` operator
(pushes to +70 and -70 deg and back) and the `paper` operator, under the paper delay.

Usage: tools/contact_audit.py [--out DIR] [--jobs N] [--json PATH] [OBJECT_OR_FILE.toml ...]
Prints one Markdown table (with --json also its figures, which tools/refresh_docs.py renders). The integration test tests/integration/test_contact_truth.py
asserts the same figures (this module's audit_reach / audit_wall) against the bars."""
import argparse
import json
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import docs_meta  # noqa: E402
import telemetry  # noqa: E402
from telemetry import RAD_TO_DEG  # noqa: E402

ROOT = docs_meta.ROOT
# The `reach` profile (sim/haptic/src/operator_profile.cpp): holds inside every object's
# reach end at these times [s], and it pushes beyond reach twice.
REACH_HOLD_ENDS_S = (16.0, 39.0, 62.0, 70.0)
REACH_PUSHES = 2
REACH_DURATION_S = 70.0
# The `paper` profile: the pushes to +-25 deg end at these times [s].
PAPER_PUSH_ENDS_S = (20.0, 35.0, 50.0)
PAPER_DURATION_S = 60.0


def shipped_objects():
    return sorted(f[:-5] for f in os.listdir(os.path.join(ROOT, "remote_station", "objects")) if f.endswith(".toml"))


def run_sim(sim, obj, operator, duration_s, out, extra=()):
    subprocess.run([sim, "--quiet", "--object", obj, "--operator", operator, "--duration", str(duration_s),
                    "--out", out, *extra], check=True, stdout=subprocess.DEVNULL, timeout=600)
    local, remote = telemetry.load_run(out)
    return local, remote


def value_near(rows, t0, t_s, key_a, key_b, window_s=0.5):
    """Median of key_a - key_b over the window_s before t_s (eq. 15 closes with a small limit cycle)."""
    vals = sorted(r[key_a] - r[key_b] for r in rows if t_s - window_s <= r["t_s"] - t0 <= t_s)
    return vals[len(vals) // 2] if vals else float("nan")


def true_motion_while_b(remote, gap_s=0.1):
    """Largest change of the true angle inside one B episode (gaps under gap_s merged) [deg]."""
    worst, start, last_b_t = 0.0, None, None
    holding = remote.schema.level("grasp_state", "holding")
    for r in remote.rows:
        if r["grasp_state"] != holding:
            continue
        if r["b"] == 1:
            if start is None or r["t_s"] - last_b_t > gap_s + 0.05:
                start = r["gamma_true_rad"]
            worst = max(worst, abs(r["gamma_true_rad"] - start) * RAD_TO_DEG)
            last_b_t = r["t_s"]
    return worst


def audit_reach(sim, obj, out, extra=()):
    _, remote = run_sim(sim, obj, "reach", REACH_DURATION_S, out, extra)
    rsum = remote.summary
    t0 = remote.rows[0]["t_s"]
    g = rsum["grasp"]
    truth = g["truth"]
    return {
        "object": obj,
        "force_band_n": g["force_band_n"],
        "grip_in_band": truth["grip_within_fd_1p5_fraction"],
        "grip_min_n": truth["grip_min_n"],
        "grip_max_n": truth["grip_max_n"],
        "pad_force_rms_n": truth["pad_force_error_rms_n"],
        "contact_p90_mm": truth["contact_point_error_p90_mm"],
        "hold_end_errors_deg": [value_near(remote.rows, t0, t, "gamma_l_rx_rad", "gamma_r_rad") * RAD_TO_DEG
                                for t in REACH_HOLD_ENDS_S],
        "true_motion_while_b_deg": true_motion_while_b(remote),
        "b_episodes_per_push": g["b_episodes"] / REACH_PUSHES,
        "dropped": g["object_dropped"],
        "x_real_time": rsum["virtual_time"]["x_real_time"],
    }


def audit_wall(sim, obj, out, extra=()):
    local, _ = run_sim(sim, obj, "paper", PAPER_DURATION_S, out, extra)
    lsum = local.summary
    t0 = local.rows[0]["t_s"]
    shortfall = []
    for t in PAPER_PUSH_ENDS_S:
        end = [r for r in local.rows if t - 0.1 <= r["t_s"] - t0 <= t]
        if end and end[-1]["b_rx"] == 1:  # a push that met the wall
            shortfall.append((abs(end[-1]["gamma_target_rad"]) - abs(end[-1]["gamma_l_rad"])) * RAD_TO_DEG)
    b1, b0 = lsum.get("tau_l_abs_mean_b1"), lsum.get("tau_l_abs_mean_b0")
    return {
        "object": obj,
        "tau_ratio": b1 / b0 if b1 is not None and b0 else None,
        "shortfall_deg": shortfall,
        "x_real_time": lsum["virtual_time"]["x_real_time"],
    }


def render(data):
    """The Markdown table of the README's "What the object feels" (one row per object)."""
    name = lambda o: os.path.basename(o).removesuffix(".toml")
    bands = "/".join(sorted({f"{r['force_band_n']:g}" for r in data["reach"]}))
    lines = [f"| object | true grip in f_d ± {bands} N | measured − true pad force, RMS | contact point error, p90 "
             "| worst \\|gamma^l − gamma^r\\| at hold ends | true motion while B = 1 | B episodes per push | dropped "
             "| paper: \\|tau^l\\| B=1 / B=0 | paper: gamma^l short of target | x real time (reach) |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r, w in zip(data["reach"], data["wall"]):
        ratio = f"{w['tau_ratio']:.1f}x" if w["tau_ratio"] else "no wall met"
        short = ", ".join(f"{s:.1f}" for s in w["shortfall_deg"]) + " deg" if w["shortfall_deg"] else "no wall met"
        lines.append(f"| `{name(r['object'])}` | {100 * r['grip_in_band']:.1f} % ({r['grip_min_n']:.2f}-{r['grip_max_n']:.2f} N) "
                     f"| {r['pad_force_rms_n']:.3f} N | {r['contact_p90_mm']:.2f} mm "
                     f"| {max(abs(e) for e in r['hold_end_errors_deg']):.2f} deg | {r['true_motion_while_b_deg']:.2f} deg "
                     f"| {r['b_episodes_per_push']:g} | {'yes' if r['dropped'] else 'no'} | {ratio} | {short} "
                     f"| {r['x_real_time']:.0f}x |")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("objects", nargs="*")
    ap.add_argument("--out", default="/tmp/contact_audit")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--json", help="also write the figures to this file (tools/refresh_docs.py renders them)")
    ap.add_argument("--wall-stiffness", default=None, help="passed to the runner (0 = the paper's bare coupling)")
    ap.add_argument("--sim-arg", action="append", default=[],
                    help="one more runner option, e.g. --sim-arg=--noslip-iterations=4 (repeatable)")
    a = ap.parse_args()
    sim = os.path.join(a.build, "sim", "telemanip_sim")
    objs = a.objects or shipped_objects()
    extra = (("--wall-stiffness", a.wall_stiffness) if a.wall_stiffness is not None else ()) + tuple(a.sim_arg)
    name = lambda o: os.path.basename(o).removesuffix(".toml")
    with ThreadPoolExecutor(a.jobs) as pool:
        reach = list(pool.map(lambda o: audit_reach(sim, o, os.path.join(a.out, "reach_" + name(o)), extra), objs))
        wall = list(pool.map(lambda o: audit_wall(sim, o, os.path.join(a.out, "paper_" + name(o)), extra), objs))
    data = {"meta": docs_meta.collect("tools/contact_audit.py" + "".join(f" {x}" for x in extra)),
            "reach": reach, "wall": wall}
    print(render(data))
    if a.json:
        docs_meta.write_json(a.json, data)

if __name__ == "__main__":
    main()
