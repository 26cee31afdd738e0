#!/usr/bin/python3
"""What --record costs the real programs: both stations at 1 kHz for SECONDS without it, then
with --record FILE.mcap on each, side by side in one run, alternating REPEATS times (off, on,
off, on, ...); the medians of loop lateness and CPU per station, and each recording's size and
its events dropped (a full queue). On a shared 2-core VM one run's p99 moves by tens of
percent from run to run, so only the medians are compared.
Usage: bench/recording_bench.py BUILD SECONDS [REPEATS]"""
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from station_pair import median, run_pair  # noqa: E402


def main():
    build, seconds = sys.argv[1], float(sys.argv[2])
    repeats = int(sys.argv[3]) if len(sys.argv) > 3 else 3
    runs = {"off": [], "on": []}
    with tempfile.TemporaryDirectory() as work:
        for i in range(repeats):
            for name in ("off", "on"):
                d = os.path.join(work, f"{name}{i}")
                extra = {"local": [], "remote": []}
                if name == "on":
                    extra = {s: ["--record", os.path.join(work, f"{s}{i}.mcap")] for s in extra}
                r = run_pair(build, seconds, d, extra["local"], extra["remote"])
                if name == "on":
                    r["mbytes"] = sum(os.path.getsize(os.path.join(work, f"{s}{i}.mcap")) for s in ("local", "remote")) / 1e6
                    r["dropped"] = sum(r[f"{s}_summary"]["recording"]["events_dropped"] for s in ("local", "remote"))
                runs[name].append(r)
    med = {}
    for name in ("off", "on"):
        rs = runs[name]
        med[name] = {side: tuple(median([r[side][k] for r in rs]) for k in range(3)) for side in ("local", "remote")}
        m = med[name]
        extra = (f"; recordings {median([r['mbytes'] for r in rs]):.1f} MB per run, {sum(r['dropped'] for r in rs)} "
                 f"events dropped" if name == "on" else "")
        each = ", ".join(f"{r['local'][1]:.0f}/{r['remote'][1]:.0f}" for r in rs)
        print(f"record {name}: local lateness p50 {m['local'][0]:.0f} / p99 {m['local'][1]:.0f} us, CPU "
              f"{m['local'][2]:.1f} %; remote lateness p50 {m['remote'][0]:.0f} / p99 {m['remote'][1]:.0f} us, CPU "
              f"{m['remote'][2]:.1f} % (medians of {repeats} alternating runs of {seconds:.0f} s{extra}; p99 "
              f"local/remote of each run: {each} us)")
    for side in ("local", "remote"):
        off, on = med["off"][side], med["on"][side]
        print(f"record cost, {side}: lateness p99 ratio {on[1] / off[1]:.2f}, CPU {on[2] - off[2]:+.1f} % of a core")


if __name__ == "__main__":
    main()
