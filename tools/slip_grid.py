#!/usr/bin/python3
"""Unknown friction, before and after (issue #24): a grid of objects that are not shipped
(boxes of 30/36/44 mm x true mu 0.25-0.8, a hexagonal prism and a cylinder at low mu, a
pentagonal prism (no two faces parallel) at mu 0.3 and 0.7, a heavy 38 mm box at mu 0.6) under
the `paper` and `reach` operators and the paper delay, with the default texel noise, run with
--slip-response off (detect and log only: the Checker as before #24) and on (the default),
over one or more seeds. Judged by the simulator's truth (tools/slip_audit.py).

Usage: tools/slip_grid.py [--build DIR] [--out DIR] [--seeds N] [--jobs N] [--json PATH]
Prints a Markdown table per mode (worst case over the seeds in each cell) and the worst case
over the grid."""
import argparse
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import docs_meta  # noqa: E402
from slip_audit import slip_figures  # noqa: E402

BOX_SIZES_MM = (30, 36, 44)
FRICTIONS = (0.25, 0.3, 0.4, 0.5, 0.8)
OPERATORS = ("paper", "reach")
HEX = "[[21.65, -12.5], [21.65, 12.5], [0.0, 25.0], [-21.65, 12.5], [-21.65, -12.5], [0.0, -25.0]]"
PENT = "[[0.0, 22.0], [-20.9, 6.8], [-12.9, -17.8], [12.9, -17.8], [20.9, 6.8]]"


def grid_objects(folder):
    """Writes the grid's object files; returns (name, mu, path)."""
    os.makedirs(folder, exist_ok=True)
    objs = []
    for size in BOX_SIZES_MM:
        for mu in FRICTIONS:
            objs.append((f"box{size}_mu{mu:g}", mu, f'shape = "box"\nsize_mm = [{size}, {size}, {size}]\n'
                         f"mass_kg = 0.08\nfriction = {mu}\n"))
    for mu in (0.25, 0.35):
        objs.append((f"hexprism43_mu{mu:g}", mu, f'shape = "prism"\nsize_mm = [20.0]\nvertices_mm = {HEX}\n'
                     f"mass_kg = 0.07\nfriction = {mu}\n"))
    objs.append(("cylinder_r17_mu0.2", 0.2, 'shape = "cylinder"\nsize_mm = [17.0, 30.0]\nmass_kg = 0.05\nfriction = 0.2\n'))
    # No two faces parallel: the pads press on faces tilted 18 deg from the grasp line, so the
    # grasp starts near its cone and the detector has no in-cone frame to learn k from.
    for mu in (0.3, 0.7):
        objs.append((f"pentprism44_mu{mu:g}", mu, f'shape = "prism"\nsize_mm = [20.0]\nvertices_mm = {PENT}\n'
                     f"mass_kg = 0.07\nfriction = {mu}\n"))
    # Heavy: the weight takes more of the cone.
    objs.append(("box38_120g_mu0.6", 0.6, 'shape = "box"\nsize_mm = [38, 38, 38]\nmass_kg = 0.12\nfriction = 0.6\n'))
    out = []
    for name, mu, text in objs:
        path = os.path.join(folder, name + ".toml")
        with open(path, "w") as f:
            f.write(f'description = "slip grid: {name}"\n' + text)
        out.append((name, mu, path))
    return out


def run(sim, obj_path, operator, mode, seed, out):
    subprocess.run([sim, "--quiet", "--object", obj_path, "--operator", operator, "--slip-response", mode,
                    "--seed", str(seed), "--out", out], check=True, stdout=subprocess.DEVNULL, timeout=600)
    return slip_figures(out)


WORST = {"opposite_s": max, "same_direction": min, "jam_s": max, "gone_s": max, "dropped": max,
         "final_error_deg": lambda vs: max(vs, key=abs), "alarms": max, "events_per_push": max,
         "angle_lost_max_deg": max, "true_events": max, "true_events_detected": min, "mu_hat": min}


def worst_of(figs):
    return {k: f(v for v in (x[k] for x in figs)) for k, f in WORST.items()}


def render(cells, mode):
    lines = [f"`--slip-response {mode}`:", "",
             "| object | true mu | operator | opposite to the command, B = 0 | gamma^r moves with the object "
             "| alarms | true slip events (detected) | jam | dropped | final error | mu learned |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for (name, mu, op), w in cells:
        lines.append(f"| `{name}` | {mu:g} | {op} | {w['opposite_s']:.2f} s | {100 * w['same_direction']:.0f} % "
                     f"| {w['alarms']} | {w['true_events']:g} ({w['true_events_detected']:g}) | {w['jam_s']:.2f} s "
                     f"| {'yes' if w['dropped'] else 'no'} | {w['final_error_deg']:+.2f} deg | {w['mu_hat']:.2f} |")
    return "\n".join(lines)


def render_doc(data):
    """The README's table: each cell before (--slip-response off) -> after (on), worst over the seeds."""
    off = {tuple(k): v for k, v in data["modes"]["off"]["cells"]}
    on = {tuple(k): v for k, v in data["modes"]["on"]["cells"]}
    lines = ["| object | true mu | operator | opposite to the command, B = 0 | gamma^r moves with the object "
             "| slip alarms | jam | final error | mu learned |", "|---|---|---|---|---|---|---|---|---|"]
    for key in off:
        a, b = off[key], on[key]
        lines.append(f"| `{key[0]}` | {key[1]:g} | {key[2]} | {a['opposite_s']:.1f} → {b['opposite_s']:.2f} s "
                     f"| {100 * a['same_direction']:.0f} → {100 * b['same_direction']:.0f} % | {a['alarms']} → {b['alarms']} "
                     f"| {a['jam_s']:.1f} → {b['jam_s']:.1f} s | {a['final_error_deg']:+.1f} → {b['final_error_deg']:+.1f} deg "
                     f"| {b['mu_hat']:.2f} |")
    lines.append("")
    for mode, label in (("off", "before (`--slip-response off`)"), ("on", "after (the default)")):
        w = data["modes"][mode]["worst"]
        lines.append(f"Worst over the {w['runs']} runs {label}: opposite {w['opposite_s']:.2f} s, gamma^r with the object "
                     f"{100 * w['same_direction']:.0f} % in the worst run and {100 * w['same_direction_pooled']:.1f} % "
                     f"of all windows, jam {w['jam_s']:.2f} s, dropped {'yes' if w['dropped'] else 'no'}, "
                     f"holding while gone {w['gone_s']:.2f} s, alarms on mu ≥ 0.6 {w['alarms_mu_ge_0p6']}, "
                     f"true slip events per push {w['events_per_push']:g}.")
        lines.append("")
    return "\n".join(lines).rstrip()


def main():
    root = docs_meta.ROOT
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default=os.path.join(root, "build"))
    ap.add_argument("--out", default="/tmp/slip_grid")
    ap.add_argument("--seeds", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--json", help="also write the figures to this file")
    a = ap.parse_args()
    sim = os.path.join(a.build, "sim", "telemanip_sim")
    objs = grid_objects(os.path.join(a.out, "objects"))
    jobs = [(o, op, mode, seed) for mode in ("off", "on") for o in objs for op in OPERATORS
            for seed in range(1, a.seeds + 1)]

    def one(job):
        (name, mu, path), op, mode, seed = job
        return run(sim, path, op, mode, seed, os.path.join(a.out, mode, f"{name}_{op}_s{seed}"))

    with ThreadPoolExecutor(a.jobs) as pool:
        figs = list(pool.map(one, jobs))
    data = {"meta": docs_meta.collect(f"tools/slip_grid.py --seeds {a.seeds}"), "modes": {}}
    for mode in ("off", "on"):
        cells = []
        for o in objs:
            for op in OPERATORS:
                runs = [f for j, f in zip(jobs, figs) if j[0] == o and j[1] == op and j[2] == mode]
                cells.append(((o[0], o[1], op), worst_of(runs)))
        every = [f for j, f in zip(jobs, figs) if j[2] == mode]
        windows = sum(f["windows"] for f in every)
        same = sum(f["same_windows"] for f in every)
        hi_mu_alarms = sum(f["alarms"] for j, f in zip(jobs, figs) if j[2] == mode and j[0][1] >= 0.6)
        total = {**worst_of(every), "same_direction_pooled": same / windows if windows else 1.0,
                 "alarms_mu_ge_0p6": hi_mu_alarms, "runs": len(every)}
        data["modes"][mode] = {"cells": [[list(k), v] for k, v in cells], "worst": total}
        print(render(cells, mode))
        print()
        print(f"worst over {len(every)} runs ({mode}): " + ", ".join(f"{k} {v:.3g}" if isinstance(v, float) else
                                                                    f"{k} {v}" for k, v in total.items()))
        print()
    if a.json:
        docs_meta.write_json(a.json, data)


if __name__ == "__main__":
    main()
