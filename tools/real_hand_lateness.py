#!/usr/bin/python3
"""The remote's 1 kHz loop lateness with --hand sdh2 against --hand sim, side by side under the
same machine load (a benchmark, not a test).

Through the emulator three 1 kHz processes share the machine (the emulator's MuJoCo world, the
remote, the local); with the simulated hand only two. So each --hand sim round runs beside an
idle emulator (its MuJoCo world and its byte pacers running, nobody connected): the same three
processes' load, and what is left to compare is the remote's own work (the MuJoCo step inside
its loop against the driver threads beside it). Rounds alternate sdh2 / sim; the figures are
the medians over the rounds of each run's remote loop lateness (p50, p99) and their ratio.
Five rounds by default: at p99 ~70-110 us a single VM stall moves one round's p99 several-fold
(398 us in one round of 2026-12-25), and the median of five is moved less by one such round.

Usage: tools/real_hand_lateness.py [--rounds 5] [--duration 60] [--rt] [--out DIR] [--figures JSON]
(--figures: both modes, SCHED_OTHER and --rt, for the README: tools/refresh_docs.py --real-hand-lateness)"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import docs_meta  # noqa: E402
import real_hand_run  # noqa: E402
import telemetry  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def idle_emulator(out):
    """An emulator with nobody connected: the load of the world the sdh2 runs talk to."""
    os.makedirs(out, exist_ok=True)
    log_path = os.path.join(out, "emulator.log")
    with open(log_path, "w") as log:  # the emulator keeps its own copy of the descriptor
        emu = subprocess.Popen([real_hand_run.EMULATOR, "--sdh2", f"pty:{out}/sdh2", "--dsa", f"pty:{out}/dsa",
                                "--out", os.path.join(out, "emulator")], stdout=log, stderr=subprocess.STDOUT)
    real_hand_run.wait_for(log_path, r"SDH2 on", emu, 20)
    return emu


def remote_loop(out):
    _, remote = telemetry.load_run(os.path.join(out, "run"))
    return remote.summary["loop"]


def measure(out, rounds, duration_s, rt):
    station_args = ("--rt",) if rt else ()
    rows = {"sdh2": [], "sim": []}
    for k in range(rounds):
        d = os.path.join(out, f"sdh2_{k}")
        r = real_hand_run.run(d, "pty", duration_s=duration_s, station_args=station_args)
        if r["remote_rc"] != 0 or r["local_rc"] != 0:
            raise SystemExit(f"round {k}: --hand sdh2 exited {r['remote_rc']}/{r['local_rc']} ({d})")
        rows["sdh2"].append(remote_loop(d))
        emu = idle_emulator(os.path.join(out, f"load_{k}"))
        try:
            rows["sim"].append(real_hand_run.run_sim_pair(os.path.join(out, f"sim_{k}"), duration_s=duration_s,
                                                          station_args=station_args))
        finally:
            emu.send_signal(2)
            emu.wait(timeout=20)
    med = {h: {q: statistics.median(x[f"lateness_{q}_us"] for x in rows[h]) for q in ("p50", "p99", "max")}
           for h in rows}
    return {
        "rounds": rounds,
        "duration_s": duration_s,
        "rt": rt,
        "median_over_rounds_us": med,
        "p99_ratio_sdh2_over_sim": med["sdh2"]["p99"] / med["sim"]["p99"],
        "p50_ratio_sdh2_over_sim": med["sdh2"]["p50"] / med["sim"]["p50"],
        "per_round_p99_us": {h: [x["lateness_p99_us"] for x in rows[h]] for h in rows},
        "out": out,
    }


def render(data):
    """The README's lines (tools/refresh_docs.py --real-hand-lateness)."""
    lines = ["| scheduling | `--hand sdh2` p50 / p99 | `--hand sim` p50 / p99 (idle emulator beside it) | p99 ratio sdh2 / sim "
             "| per-round p99, sdh2 | per-round p99, sim | bar: sdh2 p99 within 10 % of sim |", "|---|---|---|---|---|---|---|"]
    for m in data["modes"]:
        s, r = m["median_over_rounds_us"]["sdh2"], m["median_over_rounds_us"]["sim"]
        ok = m["p99_ratio_sdh2_over_sim"] <= 1.1
        lines.append(f"| {'`--rt` (SCHED_FIFO + mlockall)' if m['rt'] else 'SCHED_OTHER'} "
                     f"| {s['p50']:.0f} / {s['p99']:.0f} us | {r['p50']:.0f} / {r['p99']:.0f} us "
                     f"| {m['p99_ratio_sdh2_over_sim']:.2f} "
                     f"| {', '.join(f'{x:.0f}' for x in m['per_round_p99_us']['sdh2'])} us "
                     f"| {', '.join(f'{x:.0f}' for x in m['per_round_p99_us']['sim'])} us | {'met' if ok else '**not met**'} |")
    m0 = data["modes"][0]
    lines += ["", f"{m0['rounds']} alternating rounds of the paper scenario ({m0['duration_s']:.0f} s) per mode; medians over "
              "the rounds. Each `--hand sim` round runs beside an idle `hand_emulator` (its MuJoCo world and byte pacers, "
              "nobody connected), so both modes load the two cores with the same three 1 kHz processes."]
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--duration", type=float, default=real_hand_run.PAPER_DURATION_S)
    ap.add_argument("--rt", action="store_true", help="both stations with --rt (SCHED_FIFO + mlockall)")
    ap.add_argument("--out")
    ap.add_argument("--figures", metavar="JSON", help="both modes for the README, written here")
    a = ap.parse_args()
    out = a.out or tempfile.mkdtemp(prefix="telemanip_lateness_")
    if a.figures:
        data = {"meta": docs_meta.collect(f"tools/real_hand_lateness.py --figures {os.path.relpath(a.figures, ROOT)}"),
                "modes": [measure(os.path.join(out, mode), a.rounds, a.duration, mode == "rt") for mode in ("other", "rt")]}
        docs_meta.write_json(a.figures, data)
        print(render(data))
        return
    print(json.dumps(measure(out, a.rounds, a.duration, a.rt), indent=2))


if __name__ == "__main__":
    main()
