"""Provenance of a generated figure: which command, which commit, when and on what machine.
Every tool that feeds a README block writes it beside its results, and tools/refresh_docs.py
prints it under the block, so every figure in the README names the command that produces it."""
import datetime
import json
import os
import platform
import subprocess

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _git(*args):
    r = subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True)
    return r.stdout.strip() if r.returncode == 0 else ""


def machine():
    model = "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            model = next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return f"{os.cpu_count()} cores, {model}, kernel {platform.release()}"


def collect(command):
    """The provenance block of a result produced now by `command` (as a user would type it)."""
    commit = _git("rev-parse", "HEAD") or "unknown"
    if _git("status", "--porcelain", "--untracked-files=no"):
        commit += "+uncommitted"
    return {"command": command, "commit": commit,
            "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
            "machine": machine()}


def stamp(meta):
    """One line naming the command, the commit, the date and the machine of a result."""
    commit = meta["commit"]
    short = commit[:10] + ("+uncommitted" if commit.endswith("+uncommitted") else "")
    return f"(`{meta['command']}`, commit {short}, {meta['date']}, {meta['machine']})"


def write_json(path, data):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w") as f:
        json.dump(data, f, indent=2)
        f.write("\n")
