#!/usr/bin/python3
"""The longest C++ functions of the project (definitions in the stations, the protocol, common,
the console and the runner), by lines from the signature's opening brace to its closing one.

Usage: tools/longest_functions.py [--top N] [--root DIR]   (DIR: a checkout, default this one)
A brace-counting scan, not a compiler: string and comment contents are skipped; lambdas count
as part of the function that holds them, which is what a reader has to read."""
import argparse
import os
import re

DIRS = ("common", "protocol", "local_station", "remote_station", "console", "sim", "netem_scripts")
SIGNATURE = re.compile(r"^[\w:<>,&*~ \[\]]+?\b([\w:~]+(?:operator\S*)?)\s*\([^;]*\)\s*(?:const\s*)?(?:noexcept\s*)?(?:override\s*)?"
                       r"(?::[^{;]*)?\{\s*$")
NOT_FUNCTIONS = ("if", "for", "while", "switch", "catch", "return")


def strip(line):
    """The line without string/char literals and // comments (enough to count braces)."""
    line = re.sub(r'"(\\.|[^"\\])*"', '""', line)
    line = re.sub(r"'(\\.|[^'\\])'", "''", line)
    return line.split("//", 1)[0]


def functions(path):
    with open(path, errors="replace") as f:
        lines = [strip(l.rstrip("\n")) for l in f]
    out, i = [], 0
    while i < len(lines):
        # A signature may span lines: join up to 4 lines until one ends with "{".
        for span in range(1, 5):
            text = " ".join(l.strip() for l in lines[i:i + span])
            if text.endswith("{") or text.endswith(";") or text.endswith("}"):
                break
        m = SIGNATURE.match(text) if text.endswith("{") and not lines[i].startswith(" " * 4) else None
        if m and m.group(1).split("::")[-1] not in NOT_FUNCTIONS and not text.startswith(("namespace", "class", "struct", "enum")):
            depth, j = 0, i
            while j < len(lines):
                depth += lines[j].count("{") - lines[j].count("}")
                if depth <= 0 and j >= i + span - 1:
                    break
                j += 1
            out.append((j - i + 1, m.group(1), f"{path}:{i + 1}"))
            i = j + 1
            continue
        i += 1
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--top", type=int, default=10)
    ap.add_argument("--root", default=os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    a = ap.parse_args()
    found = []
    for d in DIRS:
        for dirpath, _, names in os.walk(os.path.join(a.root, d)):
            for n in names:
                if n.endswith(".cpp"):
                    found += [(length, name, os.path.relpath(where, a.root)) for length, name, where in functions(os.path.join(dirpath, n))]
    print("| lines | function | where |\n|---|---|---|")
    for length, name, where in sorted(found, reverse=True)[:a.top]:
        print(f"| {length} | `{name}` | {where} |")


if __name__ == "__main__":
    main()
