#!/usr/bin/python3
"""The five teleoperation schemes (--controller) side by side on the same simulator: the paper
scenario on every shipped object, and a stability map per scheme over round trip, its gains,
loss and objects. One command for the README's comparison table, map table and figure.

Usage: tools/controller_comparison.py [--out DIR] [--grid small|full] [--duration S]
                                      [--scheduler tcp://HOST:8786] [--jobs N] [--json PATH]

Points run through tools/sweep_engine.py (this machine's cores, or a Dask cluster with
--scheduler; a rerun resumes from DIR/points.jsonl). The paper scenario: each scheme at its
default gains, the paper's 0.65 s bounded delay each way, the `paper` operator for 60 s, on
every object in remote_station/objects. The maps: the `paper` operator for --duration s, a
bounded time-varying delay of up to RTT/2 each way with the loss, over each scheme's gain sets
(GAINS: its defaults, and sets on both sides of its own stability condition). Every figure is
the C++ summaries' (local "metrics"/"stability", remote "truth"): nothing is recomputed here.
Writes DIR/paper.csv, DIR/map.csv, DIR/map_<controller>.png and DIR/maps.png."""
import argparse
import csv
import itertools
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import docs_meta  # noqa: E402
import sweep_engine  # noqa: E402
from stability_map import channel  # noqa: E402
from telemetry import RAD_TO_DEG  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CONTROLLERS = ("pd", "pd-damping", "wave", "tdpa", "model")
# Each scheme's gain sets; the first is its default (the paper's point on its map). Units: pd
# k, p [1/s^2], d [1/s]; pdd-k, port-k [Nm/rad of gamma]; pdd-b, wave-b [Nm s/rad of gamma];
# wall-stiffness [Nm/rad of gamma] (model: its only gain; the sampled-spring bound is 25).
GAINS = {
    "pd": [dict(k=15, p=2, d=8), dict(k=15, p=2, d=0.5), dict(k=15, p=8, d=2), dict(k=60, p=8, d=0.5),
           dict(k=60, p=32, d=8), dict(k=60, p=32, d=0.5)],
    "pd-damping": [{"pdd-k": 1.765, "pdd-b": 1.62}, {"pdd-k": 1.765, "pdd-b": 0.4}, {"pdd-k": 1.765, "pdd-b": 0.1},
                   {"pdd-k": 7, "pdd-b": 1.62}, {"pdd-k": 7, "pdd-b": 6.5}, {"pdd-k": 28, "pdd-b": 1.62}],
    "wave": [{"wave-b": 1.62, "port-k": 1.765}, {"wave-b": 0.4, "port-k": 1.765}, {"wave-b": 6.5, "port-k": 1.765},
             {"wave-b": 1.62, "port-k": 7}, {"wave-b": 1.62, "port-k": 28}, {"wave-b": 0.4, "port-k": 28}],
    "tdpa": [{"port-k": 1.765}, {"port-k": 0.44}, {"port-k": 7}, {"port-k": 28}, {"port-k": 112}, {"port-k": 450}],
    "model": [{"wall-stiffness": 12.5}, {"wall-stiffness": 3}, {"wall-stiffness": 6}, {"wall-stiffness": 20},
              {"wall-stiffness": 35}, {"wall-stiffness": 50}],
}
GRIDS = {
    "small": dict(rtt=(0.0, 1.3, 3.0), loss=(0.0, 0.2), objects=("box40", "prism_hex"), gain_sets=3),
    "full": dict(rtt=(0.0, 0.3, 0.65, 1.3, 2.0, 3.0), loss=(0.0, 0.1, 0.2),
                 objects=("box40", "box_heavy", "prism_hex", "cylinder_r20"), gain_sets=6),
}
PAPER_RTT_S = 1.3


def shipped_objects():
    return sorted(f[:-5] for f in os.listdir(os.path.join(ROOT, "remote_station", "objects")) if f.endswith(".toml"))


def gains_text(g):
    return ", ".join(f"{k} {v:g}" for k, v in g.items())


def paper_points(seeds, controllers=CONTROLLERS):
    """The paper scenario per scheme and shipped object, over channel seeds 1..seeds: one seed
    is a sample of the bounded delay's randomness, not a result."""
    return [{"controller": c, "object": o, "operator": "paper", "duration": 60.0, "seed": s}
            for c in controllers for o in shipped_objects() for s in range(1, seeds + 1)]


def map_points(grid, duration_s):
    pts = []
    for c in CONTROLLERS:
        for g, rtt, loss, obj in itertools.product(GAINS[c][:grid["gain_sets"]], grid["rtt"], grid["loss"],
                                                   grid["objects"]):
            spec = channel(rtt, loss)
            pts.append({"controller": c, **g, "object": obj, "operator": "paper", "duration": duration_s,
                        "delay-l2r": spec, "delay-r2l": spec, "tbar-l": rtt / 2, "tbar-r": rtt / 2,
                        "allow-unsafe-gains": True, "seed": 1})
    return pts


WALL_PASSIVITY_BOUND = 25.0  # 2 b / (fk_scale^2 T) on the simulated PHANTOM joint at 1 kHz [Nm/rad of gamma]


def condition_holds(controller, gains, rtt_s):
    """The scheme's own sufficient condition at this round trip (split evenly), or None where
    it has none to check (wave, tdpa: passive by construction, for any delay)."""
    half = rtt_s / 2
    if controller == "pd":  # condition (3): d > (T^l + T^r) p / 2
        return gains["d"] > rtt_s * gains["p"] / 2
    if controller == "pd-damping":  # Nuno et al., symmetric: B > K sqrt(T^l^2 + T^r^2) / 2
        return gains["pdd-b"] > gains["pdd-k"] * math.sqrt(2 * half * half) / 2
    if controller == "model":  # the sampled spring of its walls (WallSpring's bound)
        return gains["wall-stiffness"] < WALL_PASSIVITY_BOUND
    return None


def median(values):
    v = sorted(x for x in values if x is not None and not (isinstance(x, float) and math.isnan(x)))
    return v[len(v) // 2] if v else None


def paper_table(results):
    """Per scheme, over the shipped objects and seeds: held, tracking, transparency, the wall,
    energy. Final errors give the worst run (and where) and the median."""
    rows = []
    for c in dict.fromkeys(r["point"]["controller"] for r in results):
        rs = [r for r in results if r["point"]["controller"] == c]
        r_minus_l = [abs(r["final_gamma_r_minus_l_rad"]) * RAD_TO_DEG for r in rs]
        worst = rs[r_minus_l.index(max(r_minus_l))]["point"]
        rows.append({
            "controller": c, "objects": len({r["point"]["object"] for r in rs}),
            "seeds": len({r["point"]["seed"] for r in rs}), "runs": len(rs),
            "held": sum(1 for r in rs if r["exit_code"] == 0 and not r["object_dropped"]),
            "unstable": sum(1 for r in rs if r.get("unstable")),
            "final_r_minus_l_max_deg": max(r_minus_l),
            "final_r_minus_l_median_deg": median(r_minus_l),
            "final_r_minus_l_worst_run": f"{worst['object']} seed {worst['seed']}",
            "final_err_max_deg": max(abs(r["tracking_vs_true_final_rad"]) * RAD_TO_DEG for r in rs),
            "final_err_median_deg": median(abs(r["tracking_vs_true_final_rad"]) * RAD_TO_DEG for r in rs),
            "tracking_rms_median_deg": median(r["tracking_vs_true_rms_rad"] * RAD_TO_DEG for r in rs),
            "free_motion_tau_rms_median_mnm": median(1e3 * r["free_motion_tau_rms_nm"] for r in rs),
            "wall_felt_median_nm_per_rad": median(r["wall_stiffness_felt_nm_per_rad"] for r in rs),
            "wall_penetration_max_deg": max(r["wall_max_penetration_rad"] * RAD_TO_DEG for r in rs),
            "wall_felt_delay_median_s": median(r["wall_felt_delay_s"] for r in rs),
            "operator_work_min_mj": min(1e3 * r["operator_work_min_j"] for r in rs),
            "passivity_controller_dissipated_median_j": median(r["passivity_controller_dissipated_j"] for r in rs),
        })
    return rows


def map_cells(results):
    """Per (scheme, gain set, RTT), over losses x objects: unstable fraction, final tracking, wall felt."""
    cells = {}
    for r in results:
        pt = r["point"]
        gains = {k: pt[k] for k in GAINS[pt["controller"]][0]}
        cells.setdefault((pt["controller"], gains_text(gains), 2 * pt["tbar-l"]), []).append(r)
    out = []
    for (c, g, rtt), rs in cells.items():
        ok = [r for r in rs if r["exit_code"] == 0]
        stable = [r for r in ok if not r["unstable"]]
        pt = rs[0]["point"]
        out.append({"controller": c, "gains": g, "rtt_s": rtt, "runs": len(rs), "failed": len(rs) - len(ok),
                    "condition_holds": condition_holds(c, {k: pt[k] for k in GAINS[c][0]}, rtt),
                    "unstable_fraction": sum(r["unstable"] for r in ok) / max(len(ok), 1),
                    "dropped": sum(1 for r in ok if r["object_dropped"]),
                    "final_err_deg": median(abs(r["tracking_vs_true_final_rad"]) * RAD_TO_DEG for r in stable),
                    "wall_felt_nm_per_rad": median(r["wall_stiffness_felt_nm_per_rad"] for r in stable),
                    "paper_point": g == gains_text(GAINS[c][0]) and rtt == PAPER_RTT_S})
    order = {c: i for i, c in enumerate(CONTROLLERS)}
    gain_order = {(c, gains_text(g)): i for c in CONTROLLERS for i, g in enumerate(GAINS[c])}
    return sorted(out, key=lambda x: (order[x["controller"]], gain_order[x["controller"], x["gains"]], x["rtt_s"]))


def figure(cells, rtts, path, controllers):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(controllers), figsize=(3.3 * len(controllers), 3.4), squeeze=False)
    for ax, c in zip(axes[0], controllers):
        mine = [x for x in cells if x["controller"] == c]
        gains = list(dict.fromkeys(x["gains"] for x in mine))
        z = [[next((x["unstable_fraction"] for x in mine if x["gains"] == g and x["rtt_s"] == r), math.nan)
              for r in rtts] for g in gains]
        ax.imshow(z, origin="lower", cmap="RdYlGn_r", vmin=0, vmax=1, aspect="auto")
        for i, g in enumerate(gains):
            for j, r in enumerate(rtts):
                x = next((x for x in mine if x["gains"] == g and x["rtt_s"] == r), None)
                if x and x["final_err_deg"] is not None:
                    ax.text(j, i, f"{x['final_err_deg']:.1f}", ha="center", va="center", fontsize=6)
                if x and x["paper_point"]:
                    ax.plot(j, i, "b*", ms=11, alpha=0.6)
        ax.set_xticks(range(len(rtts)), [f"{r:g}" for r in rtts], fontsize=7)
        ax.set_yticks(range(len(gains)), gains, fontsize=5)
        ax.set_xlabel("round trip [s]", fontsize=8)
        ax.set_title(c, fontsize=9)
    fig.suptitle("Fraction of runs flagged unstable (green 0, red 1); in each cell the median final "
                 "|gamma^l - true angle| [deg]; the star: the scheme's defaults at the paper's 1.3 s", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def render_paper(d):
    lines = ["| controller | held | unstable | final \\|gamma^r - gamma^l\\| worst (run) / median | "
             "final \\|error\\| worst / median | tracking RMS | free-motion torque RMS | "
             "wall felt | deepest past the wall | wall felt after | operator work min | passivity controller took |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    def f(v, fmt):
        return "-" if v is None else format(v, fmt)
    for r in d["paper"]:
        lines.append(f"| `{r['controller']}` | {r['held']}/{r['runs']} | {r['unstable']} | "
                     f"{r['final_r_minus_l_max_deg']:.2f}° ({r['final_r_minus_l_worst_run']}) / "
                     f"{r['final_r_minus_l_median_deg']:.2f}° | "
                     f"{r['final_err_max_deg']:.2f}° / {r['final_err_median_deg']:.2f}° | "
                     f"{f(r['tracking_rms_median_deg'], '.2f')}° | "
                     f"{f(r['free_motion_tau_rms_median_mnm'], '.0f')} mNm | "
                     f"{f(r['wall_felt_median_nm_per_rad'], '.1f')} Nm/rad | {r['wall_penetration_max_deg']:.1f}° | "
                     f"{f(r['wall_felt_delay_median_s'], '.2f')} s | {r['operator_work_min_mj']:.1f} mJ | "
                     f"{f(r['passivity_controller_dissipated_median_j'], '.3f')} J |")
    return "\n".join(lines) + (
        f"\n\n{sum(r['runs'] for r in d['paper'])} runs of the paper scenario (each scheme at its defaults, "
        f"0.65 s bounded delay each way, the `paper` operator for 60 s, every shipped object "
        f"({d['paper'][0]['objects']}), channel seeds 1-{d['paper'][0]['seeds']} each). Medians over the objects and "
        f"seeds except where it says worst/min. Final |gamma^r - gamma^l|: what the operator is shown against what "
        f"it commands, at the end; final |error|: |gamma^l - true object angle| at the end, B = 0; "
        f"tracking RMS: the same over the run while B = 0; free-motion torque: the device torque while B = 0 and "
        f"moving; wall felt: the slope of the resisting torque against the depth past where the remote froze "
        f"[per rad of gamma]; wall felt after: from crossing that point to the first resisting wall torque; "
        f"operator work min: the device port's passivity observer (0 = it never gave back more than it took).")


def render_map(d):
    rtts = sorted({c["rtt_s"] for c in d["cells"]})
    lines = ["| controller | gains | " + " | ".join(f"RTT {r:g} s" for r in rtts) + " |",
             "|---|---|" + "---|" * len(rtts)]
    for (c, g), group in itertools.groupby(d["cells"], key=lambda x: (x["controller"], x["gains"])):
        row = {x["rtt_s"]: x for x in group}
        def cell(x):
            if x is None:
                return ""
            star = (" ✓" if x["condition_holds"] else "") + (" ★" if x["paper_point"] else "")
            if x["unstable_fraction"] > 0:
                return f"**unstable {100 * x['unstable_fraction']:.0f} %**{star}"
            err = "-" if x["final_err_deg"] is None else f"{x['final_err_deg']:.2f}°"
            wall = "-" if x["wall_felt_nm_per_rad"] is None else f"{x['wall_felt_nm_per_rad']:.1f}"
            return f"stable, {err}, {wall}{star}"
        lines.append(f"| `{c}` | {g} | " + " | ".join(cell(row.get(r)) for r in rtts) + " |")
    unstable = [x for x in d["cells"] if x["unstable_fraction"] > 0]
    return "\n".join(lines) + (
        f"\n\n{d['map_points']} map points ({d['grid']} grid: {len(rtts)} round trips x each scheme's gain sets x "
        f"{len(d['losses'])} losses x {len(d['objects'])} objects, {d['duration_s']:g} s of the `paper` operator "
        f"each) and {d['paper_points']} paper-scenario runs: {d['points']} points in {d['wall_s']:.0f} s on "
        f"{d['where']} ({d['points_per_s']:.2f} points/s{', ' + str(d['ran_now']) + ' run by the last call' if d['ran_now'] != d['points'] else ''}). "
        f"Each cell: the detector's verdict over its runs, the median final |gamma^l - true angle|, the median "
        f"wall stiffness felt [Nm per rad of gamma]; ✓ = the scheme's own sufficient condition holds there "
        f"(pd: condition (3), d > RTT p / 2; pd-damping: Nuño et al.'s, B > K RTT / (2 sqrt 2); model: its wall "
        f"below the sampled-spring bound, 25 Nm/rad; wave and tdpa are passive for any delay by construction, so "
        f"they have none to mark); ★ = the scheme's defaults at the paper's 1.3 s round trip. "
        f"{len(unstable)} of {len(d['cells'])} cells had a run flagged unstable, "
        f"{sum(1 for x in unstable if x['condition_holds'])} of them where the scheme's own condition holds.")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="runs/controller_comparison")
    ap.add_argument("--grid", choices=sorted(GRIDS), default="small")
    ap.add_argument("--duration", type=float, default=25.0)
    ap.add_argument("--scheduler")
    ap.add_argument("--jobs", type=int)
    ap.add_argument("--seeds", type=int, default=10, help="channel seeds per object in the paper scenario")
    ap.add_argument("--controllers", default=",".join(CONTROLLERS), help="comma-separated subset")
    ap.add_argument("--no-map", action="store_true", help="the paper scenario only")
    ap.add_argument("--json")
    a = ap.parse_args()
    grid = GRIDS[a.grid]
    chosen = tuple(c for c in CONTROLLERS if c in a.controllers.split(","))
    paper = paper_points(a.seeds, chosen)
    maps = [] if a.no_map else [p for p in map_points(grid, a.duration) if p["controller"] in chosen]

    def progress(r, n, total):
        if n % 50 == 0 or n == total:
            print(f"controller_comparison: {n}/{total} points", flush=True)

    engine = sweep_engine.run_points(paper + maps, a.out, scheduler=a.scheduler, jobs=a.jobs, progress=progress)
    by_id = engine.results
    failed = [r for r in by_id.values() if r["exit_code"] != 0]
    if failed:
        print(f"controller_comparison: {len(failed)} points failed, e.g. {failed[0]}")
        return 1
    paper_results = [by_id[sweep_engine.point_id(p)] for p in paper]
    map_results = [by_id[sweep_engine.point_id(p)] for p in maps]
    d = {"paper": paper_table(paper_results), "cells": map_cells(map_results), "grid": a.grid,
         "duration_s": a.duration, "losses": list(grid["loss"]), "objects": list(grid["objects"]),
         "paper_points": len(paper), "map_points": len(maps), "points": len(paper) + len(maps),
         "ran_now": len(engine.ran), "wall_s": engine.wall_s, "where": engine.where,
         "points_per_s": engine.points_per_s(), "engine_overhead_fraction": engine.overhead_fraction()}
    for name, rows in (("paper.csv", d["paper"]), ("map.csv", d["cells"])):
        if not rows:
            continue
        with open(os.path.join(a.out, name), "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
            w.writeheader()
            w.writerows(rows)
    if maps:
        for c in chosen:
            figure(d["cells"], list(grid["rtt"]), os.path.join(a.out, f"map_{c}.png"), [c])
        figure(d["cells"], list(grid["rtt"]), os.path.join(a.out, "maps.png"), chosen)
    if a.json:
        d["meta"] = docs_meta.collect(f"tools/controller_comparison.py --grid {a.grid} --duration {a.duration:g} "
                                      f"--seeds {a.seeds}")
        docs_meta.write_json(a.json, d)
    print(render_paper(d))
    if maps:
        print()
        print(render_map(d))
    return 0


if __name__ == "__main__":
    sys.exit(main())
