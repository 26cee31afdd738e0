#!/usr/bin/python3
"""The README's option tables, from the programs' own option tables (`PROGRAM --options-json`).

Usage: tools/option_tables.py [--build DIR] --json PATH     writes docs/figures/options.json
       tools/option_tables.py [--build DIR] --check PATH    exit 1 when the built programs'
                                                            options differ from PATH (a ctest)
Each option group is rendered once, with the programs that take it: the control groups are
shared by a station and the runner, declared by the same C++ function."""
import argparse
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import docs_meta  # noqa: E402

PROGRAMS = (("local_station", "local_station/local_station"), ("remote_station", "remote_station/remote_station"),
            ("telemanip_sim", "sim/telemanip_sim"), ("telemanip_replay", "remote_station/telemanip_replay"))


def collect(build):
    out = {}
    for name, rel in PROGRAMS:
        r = subprocess.run([os.path.join(build, rel), "--options-json"], capture_output=True, text=True, check=True)
        out[name] = json.loads(r.stdout)
    return out


def render(d):
    groups = {}  # group -> (entries, programs), in order of first appearance
    for program, entries in d["programs"].items():
        for e in entries:
            g = groups.setdefault(e["group"], ({}, []))
            g[0].setdefault(e["name"], e)
            if program not in g[1]:
                g[1].append(program)
    lines = []
    for group, (entries, programs) in groups.items():
        lines += [f"**{group}** ({', '.join(f'`{p}`' for p in programs)})", "",
                  "| option | default | unit | allowed | meaning |", "|---|---|---|---|---|"]
        for e in entries.values():
            allowed = e.get("range") or (" \\| ".join(e["levels"]) if e.get("levels") else "")
            default = "" if e["kind"] == "flag" and e["default"] == "off" else e["default"]
            unit = "" if e["unit"] in ("", "1") else e["unit"]
            help_text = e["help"].replace("|", "\\|")
            lines.append(f"| `{e['name']}` | {f'`{default}`' if default else ''} | {unit} | {allowed} | {help_text} |")
        lines.append("")
    return "\n".join(lines).rstrip()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default=os.path.join(docs_meta.ROOT, "build"))
    mode = ap.add_mutually_exclusive_group(required=True)
    mode.add_argument("--json")
    mode.add_argument("--check")
    a = ap.parse_args()
    programs = collect(a.build)
    if a.check:
        with open(a.check) as f:
            stored = json.load(f)["programs"]
        if stored != programs:
            changed = [p for p in programs if programs[p] != stored.get(p)]
            print(f"option_tables: the options of {', '.join(changed)} differ from {a.check}; "
                  "run tools/refresh_docs.py --options")
            return 1
        print(f"option_tables: {sum(len(v) for v in programs.values())} options of {len(programs)} programs match")
        return 0
    docs_meta.write_json(a.json, {"programs": programs, "meta": docs_meta.collect("tools/refresh_docs.py --options")})
    print(render({"programs": programs}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
