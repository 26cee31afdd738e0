#!/usr/bin/python3
"""Keeps the README's generated blocks true to the files they come from.

    tools/refresh_docs.py --check     the README blocks match docs/figures/*.json (the test command runs this)
    tools/refresh_docs.py --write     rewrites the blocks from docs/figures/*.json
    tools/refresh_docs.py MEASURE...  re-measures, writes docs/figures/*.json (stamped with the command,
                                      the commit, the date and the machine), then --write. MEASURE is one of
        --demo    scripts/run_demo.sh (box40, 60 s): Figs. 6-10 and the demo summary
        --reach   tools/reach_table.py: the reachable range per object
        --audit   tools/contact_audit.py: what the object feels, per object
        --slip    tools/slip_grid.py --seeds 2: unknown friction, before and after, on objects not shipped
        --real-hand tools/real_hand_run.py --figures: the real-hand path through the emulator (about 4 minutes)
        --real-hand-lateness tools/real_hand_lateness.py --figures: the remote loop's lateness, --hand sdh2
                  against --hand sim under the same load (about 22 minutes)
        --sweep   tools/sweep.py: the 105-run sweep, its CSV, figure and summary
        --bench   bench/run_bench.sh: the benchmark goals table (about 8 minutes; run it on an idle machine)
        --sim-settings tools/sim_settings.py: each simulator setting's cost and effect on the contact
                  truth (about 4 minutes)
        --relay   tools/relay_figures.py: the relay's delay against its spec, stations through it
        --console tests/integration/test_console.py in headless Chromium: the console's screenshot
                  and its snapshot-to-screen latency
        --options tools/option_tables.py: every program's options, from the programs' own tables
        --map     tools/stability_map.py: the P+d stability map (small grid), its CSV and figure
        --map-full the same on the large grid (2160 points, 25 s each; about 13 minutes here)
        --compare tools/controller_comparison.py --grid full: the five controllers, the paper scenario on
                  every shipped object over 10 seeds and a map per controller (2660 points; about 21 minutes here)
        --all     all of the above

A block sits between `<!-- begin generated: NAME -->` and `<!-- end generated: NAME -->`; NAME
says what renders it: each block is rendered by the render() of the tool that measured it, from
docs/figures/NAME.json, so a figure has one definition, and the provenance line under it names
the command that produced it."""
import glob
import json
import os
import re
import shutil
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
README = os.path.join(ROOT, "README.md")
FIGURES = os.path.join(ROOT, "docs", "figures")
sys.path.insert(0, os.path.join(ROOT, "tools"))
import bench_figures  # noqa: E402
import contact_audit  # noqa: E402
import controller_comparison  # noqa: E402
import docs_meta  # noqa: E402
import option_tables  # noqa: E402
import plot_run  # noqa: E402
import reach_table  # noqa: E402
import slip_grid  # noqa: E402
import real_hand_lateness  # noqa: E402
import real_hand_run  # noqa: E402
import relay_figures  # noqa: E402
import stability_map  # noqa: E402
import sim_settings  # noqa: E402
import sweep  # noqa: E402

PY = "/usr/bin/python3"


def figures_json(name):
    with open(os.path.join(FIGURES, name + ".json")) as f:
        return json.load(f)


def render_demo_summary():
    s = figures_json("demo_summary")
    commit = s.get("commit", "unknown")
    short = commit[:10] + ("+uncommitted" if commit.endswith("+uncommitted") else "")
    stamp = f"(run {os.path.basename(s['run_dir'].rstrip('/'))}, commit {short}, `tools/refresh_docs.py --demo`)"
    return "\n".join(["    " + line for line in plot_run.summary_lines(s)] + ["", stamp])


def rendered_with_stamp(name, render):
    d = figures_json(name)
    return render(d) + "\n\n" + docs_meta.stamp(d["meta"])


def render_console(d):
    return (f"Snapshot-to-screen latency, measured end to end in the browser test (the station's stamp against the "
            f"page's `performance.timeOrigin + performance.now()` when it drew the frame): p50 {d['latency_p50_ms']:.1f} ms, "
            f"p95 {d['latency_p95_ms']:.1f} ms over {d['frames']} frames at {d['rate_hz']} frames/s, with "
            f"{d['clients']} clients connected (goal: p95 ≤ 50 ms: **{'met' if d['latency_p95_ms'] <= 50 else 'not met'}**); "
            f"the values on the page matched the CSV rows of the same instants at {d['samples_matched']} sampled instants.")


BLOCKS = {
    "demo_summary": render_demo_summary,
    "reach_table": lambda: rendered_with_stamp("reach_table", reach_table.render),
    "contact_audit": lambda: rendered_with_stamp("contact_audit", contact_audit.render),
    "slip_grid": lambda: rendered_with_stamp("slip_grid", slip_grid.render_doc),
    "real_hand": lambda: rendered_with_stamp("real_hand", real_hand_run.render),
    "real_hand_lateness": lambda: rendered_with_stamp("real_hand_lateness", real_hand_lateness.render),
    "sweep_summary": lambda: rendered_with_stamp("sweep_summary", sweep.render),
    "bench_table": lambda: rendered_with_stamp("bench", bench_figures.render),
    "sim_settings": lambda: rendered_with_stamp("sim_settings", sim_settings.render),
    "relay_figures": lambda: rendered_with_stamp("relay_figures", relay_figures.render),
    "console_figures": lambda: rendered_with_stamp("console", render_console),
    "option_tables": lambda: rendered_with_stamp("options", option_tables.render),
    "stability_map": lambda: rendered_with_stamp("stability_map", stability_map.render),
    "stability_map_full": lambda: rendered_with_stamp("stability_map_full", stability_map.render_summary),
    "controller_paper": lambda: rendered_with_stamp("controller_comparison", controller_comparison.render_paper),
    "controller_map": lambda: rendered_with_stamp("controller_comparison", controller_comparison.render_map),
}
PATTERN = re.compile(r"(<!-- begin generated: (\w+) -->\n)(.*?)(\n<!-- end generated: \2 -->)", re.S)


def rewrite(text):
    return PATTERN.sub(lambda m: m.group(1) + BLOCKS[m.group(2)]() + m.group(4), text)


def run(*cmd):
    print("refresh_docs: running", " ".join(cmd), flush=True)
    subprocess.run(list(cmd), cwd=ROOT, check=True)


def measure_demo():
    commit = docs_meta.collect("")["commit"]  # before the figures below change the checkout
    run(os.path.join(ROOT, "scripts", "run_demo.sh"), "--object", "box40")
    latest = max(glob.glob(os.path.join(ROOT, "runs", "*/")), key=os.path.getmtime)
    for png in glob.glob(os.path.join(latest, "fig*.png")):
        shutil.copy(png, FIGURES)
    with open(os.path.join(latest, "summary.json")) as f:
        s = json.load(f)
    s["commit"] = commit
    docs_meta.write_json(os.path.join(FIGURES, "demo_summary.json"), s)


def measure_sweep():
    out = os.path.join(ROOT, "runs", "sweep")
    run(PY, "tools/sweep.py", "--out", out, "--json", os.path.join(FIGURES, "sweep_summary.json"))
    for name in ("sweep.csv", "sweep.png"):
        shutil.copy(os.path.join(out, name), FIGURES)


def measure_console():
    env = dict(os.environ, TELEMANIP_CONSOLE_SCREENSHOT=os.path.join(FIGURES, "console.png"),
               TELEMANIP_CONSOLE_REPLAY_SCREENSHOT=os.path.join(FIGURES, "console_replay.png"),
               TELEMANIP_CONSOLE_FIGURES=os.path.join(FIGURES, "console.json"))
    print("refresh_docs: running tests/integration/test_console.py", flush=True)
    subprocess.run([PY, "tests/integration/test_console.py", "ConsoleInBrowser", "ConsoleReplayInBrowser"], cwd=ROOT,
                   env=env, check=True)
    d = figures_json("console")
    d["meta"] = docs_meta.collect("tools/refresh_docs.py --console")
    docs_meta.write_json(os.path.join(FIGURES, "console.json"), d)


def measure_map():
    out = os.path.join(ROOT, "runs", "stability_map_small")
    run(PY, "tools/stability_map.py", "--out", out, "--json", os.path.join(FIGURES, "stability_map.json"))
    shutil.copy(os.path.join(out, "map_pd.png"), os.path.join(FIGURES, "stability_map_pd.png"))
    shutil.copy(os.path.join(out, "map.csv"), os.path.join(FIGURES, "stability_map.csv"))


def measure_map_full():
    # The large grid at 25 s a point (the `paper` operator's first push and its rest at 0), so
    # that its 2160 points take about 13 minutes on 2 cores; a rerun resumes from the points done.
    out = os.path.join(ROOT, "runs", "stability_map_full25")
    run(PY, "tools/stability_map.py", "--grid", "full", "--duration", "25", "--out", out, "--json",
        os.path.join(FIGURES, "stability_map_full.json"))
    shutil.copy(os.path.join(out, "map_pd.png"), os.path.join(FIGURES, "stability_map_full_pd.png"))
    shutil.copy(os.path.join(out, "map.csv"), os.path.join(FIGURES, "stability_map_full.csv"))


def measure_compare():
    # Every scheme: the paper scenario on every shipped object, and the full map grid (2160
    # points of 25 s); a rerun resumes from the points done.
    out = os.path.join(ROOT, "runs", "controller_comparison_full")
    run(PY, "tools/controller_comparison.py", "--grid", "full", "--seeds", "10", "--out", out, "--json",
        os.path.join(FIGURES, "controller_comparison.json"))
    for name in ["maps.png", "paper.csv", "map.csv"] + [f"map_{c}.png" for c in controller_comparison.CONTROLLERS]:
        shutil.copy(os.path.join(out, name), os.path.join(FIGURES, "controller_" + name))


MEASURES = {
    "--demo": measure_demo,
    "--reach": lambda: run(PY, "tools/reach_table.py", "--json", os.path.join(FIGURES, "reach_table.json")),
    "--audit": lambda: run(PY, "tools/contact_audit.py", "--json", os.path.join(FIGURES, "contact_audit.json")),
    "--slip": lambda: run(PY, "tools/slip_grid.py", "--seeds", "2", "--json", os.path.join(FIGURES, "slip_grid.json")),
    "--real-hand": lambda: run(PY, "tools/real_hand_run.py", "--figures", os.path.join(FIGURES, "real_hand.json")),
    "--real-hand-lateness": lambda: run(PY, "tools/real_hand_lateness.py", "--figures",
                                        os.path.join(FIGURES, "real_hand_lateness.json")),
    "--sweep": measure_sweep,
    "--bench": lambda: run("bench/run_bench.sh", "--json", os.path.join(FIGURES, "bench.json")),
    "--sim-settings": lambda: run(PY, "tools/sim_settings.py", "--json", os.path.join(FIGURES, "sim_settings.json")),
    "--relay": lambda: run(PY, "tools/relay_figures.py", "--json", os.path.join(FIGURES, "relay_figures.json")),
    "--console": measure_console,
    "--map": measure_map,
    "--map-full": measure_map_full,
    "--compare": measure_compare,
    "--options": lambda: run(PY, "tools/option_tables.py", "--json", os.path.join(FIGURES, "options.json")),
}


def main():
    args = sys.argv[1:]
    if "--all" in args:
        args = list(MEASURES)
    if not args or any(a not in MEASURES and a not in ("--check", "--write") for a in args) or (
            ("--check" in args or "--write" in args) and len(args) != 1):
        print(__doc__)
        return 2
    with open(README) as f:
        text = f.read()
    names = [m.group(2) for m in PATTERN.finditer(text)]
    if sorted(names) != sorted(BLOCKS):
        print(f"refresh_docs: README has blocks {names}, expected {sorted(BLOCKS)}")
        return 1
    for a in args:
        if a in MEASURES:
            MEASURES[a]()
    # A measurement can take most of an hour: the README is read again now, so that edits
    # made meanwhile are kept (only the generated blocks are this script's).
    with open(README) as f:
        text = f.read()
    fresh = rewrite(text)
    if args == ["--check"]:
        if fresh != text:
            print("refresh_docs: the README's generated blocks differ from docs/figures/*.json; run tools/refresh_docs.py --write")
            return 1
        print(f"refresh_docs: {len(names)} generated block(s) match their sources")
        return 0
    with open(README, "w") as f:
        f.write(fresh)
    print(f"refresh_docs: rewrote {len(names)} block(s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
