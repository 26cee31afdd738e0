#!/usr/bin/python3
"""Keeps the README's generated blocks true to the files they come from.

    tools/refresh_docs.py --check    the README blocks match docs/figures/*.json (the test command runs this)
    tools/refresh_docs.py --write    rewrites the blocks from docs/figures/*.json
    tools/refresh_docs.py --demo     runs scripts/run_demo.sh (box40, 60 s), copies its figures and
                                     summary (stamped with the commit) to docs/figures/, then --write

A block sits between `<!-- begin generated: NAME -->` and `<!-- end generated: NAME -->`; NAME
says what renders it. Blocks: demo_summary (docs/figures/demo_summary.json, rendered by
tools/plot_run.py's summary_lines, the same text run_demo.sh prints)."""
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
import plot_run  # noqa: E402


def render_demo_summary():
    with open(os.path.join(FIGURES, "demo_summary.json")) as f:
        s = json.load(f)
    stamp = f"(run {os.path.basename(s['run_dir'].rstrip('/'))}, commit {s.get('commit', 'unknown')[:10]}, `tools/refresh_docs.py --demo`)"
    return "\n".join(["    " + line for line in plot_run.summary_lines(s)] + ["", stamp])


BLOCKS = {"demo_summary": render_demo_summary}
PATTERN = re.compile(r"(<!-- begin generated: (\w+) -->\n)(.*?)(\n<!-- end generated: \2 -->)", re.S)


def rewrite(text):
    return PATTERN.sub(lambda m: m.group(1) + BLOCKS[m.group(2)]() + m.group(4), text)


def demo():
    subprocess.run([os.path.join(ROOT, "scripts", "run_demo.sh"), "--object", "box40"], cwd=ROOT, check=True)
    run = max(glob.glob(os.path.join(ROOT, "runs", "*/")), key=os.path.getmtime)
    for png in glob.glob(os.path.join(run, "fig*.png")):
        shutil.copy(png, FIGURES)
    with open(os.path.join(run, "summary.json")) as f:
        s = json.load(f)
    s["commit"] = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True).stdout.strip()
    with open(os.path.join(FIGURES, "demo_summary.json"), "w") as f:
        json.dump(s, f, indent=2)
        f.write("\n")


def main():
    if len(sys.argv) != 2 or sys.argv[1] not in ("--check", "--write", "--demo"):
        print(__doc__)
        return 2
    with open(README) as f:
        text = f.read()
    names = [m.group(2) for m in PATTERN.finditer(text)]
    if sorted(names) != sorted(BLOCKS):
        print(f"refresh_docs: README has blocks {names}, expected {sorted(BLOCKS)}")
        return 1
    if sys.argv[1] == "--demo":
        demo()
    fresh = rewrite(text)
    if sys.argv[1] == "--check":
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
