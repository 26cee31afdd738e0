"""Waiting for what a program prints: the tools and benchmarks that start the stations read the
ports and URLs they print instead of sleeping."""
import re
import time


def wait_for(path, pattern, proc=None, timeout_s=30):
    """The first match of the regular expression in the log at path, waiting for the program to
    print it; fails at once if proc (when given) exits first."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        with open(path) as f:
            m = re.search(pattern, f.read())
        if m:
            return m
        if proc is not None and proc.poll() is not None:
            raise RuntimeError(f"{path}: the program exited before printing {pattern!r}")
        time.sleep(0.05)
    raise RuntimeError(f"{path}: no {pattern!r} within {timeout_s} s")
