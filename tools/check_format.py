#!/usr/bin/python3
"""Every C++ file of the project is formatted as .clang-format says (clang-format --dry-run
-Werror). Exit 0 when it is, 1 naming the files when not, 77 (ctest: skipped) when clang-format
is missing - except in CI (CI=true), where a missing clang-format is a failure.
Usage: tools/check_format.py   (fix with: clang-format -i $(git ls-files '*.cpp' '*.hpp'))"""
import os
import shutil
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def sources():
    r = subprocess.run(["git", "ls-files", "*.cpp", "*.hpp"], cwd=ROOT, capture_output=True, text=True)
    if r.returncode == 0 and r.stdout.strip():
        return r.stdout.split()
    return [os.path.relpath(os.path.join(d, n), ROOT) for d, _, names in os.walk(ROOT)
            if "/build" not in d and "/." not in d for n in names if n.endswith((".cpp", ".hpp"))]


def main():
    tool = shutil.which("clang-format")
    if not tool:
        print("check_format: no clang-format (Debian package clang-format)")
        return 1 if os.environ.get("CI") == "true" else 77
    files = sources()
    r = subprocess.run([tool, "--dry-run", "-Werror", *files], cwd=ROOT, capture_output=True, text=True)
    if r.returncode != 0:
        bad = sorted({line.split(":", 1)[0] for line in r.stderr.splitlines() if ": error:" in line})
        print(f"check_format: {len(bad)} file(s) not formatted as .clang-format says: {' '.join(bad)}")
        print("fix with: clang-format -i $(git ls-files '*.cpp' '*.hpp')")
        return 1
    print(f"check_format: {len(files)} files formatted")
    return 0


if __name__ == "__main__":
    sys.exit(main())
