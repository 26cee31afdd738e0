#!/usr/bin/python3
"""The benchmark goals table of the README, from the text bench/run_bench.sh prints.

    tools/bench_figures.py BENCH_OUTPUT.txt JSON_OUT    parse one run's output into figures
The parser reads the lines the benchmark programs print (bench_loop, bench_udp_pingpong,
bench_remote_tick, the run_pair summaries), so a figure has one definition: the program's.
render() gives the Markdown table that tools/refresh_docs.py puts in the README; each goal's
status is computed here from the figures against the goal, never written by hand."""
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import docs_meta  # noqa: E402

FLOAT = r"([\d.]+)"


def _one(pattern, text, what):
    m = re.search(pattern, text)
    if not m:
        raise ValueError(f"bench_figures: no {what} in the benchmark output (pattern {pattern!r})")
    return [float(g) for g in m.groups()]


def parse(text):
    loops = {}
    for section in re.finditer(r"1 kHz loops side by side for [\d.]+ s, ([^\n]+)\n(.*?)ratio p99", text, re.S):
        mode = "rt" if "SCHED_FIFO" in section.group(1) else "other"
        body = section.group(2)
        loops[mode] = {
            who: dict(zip(("p50_us", "p99_us"), _one(rf"{label}\s+p50\s+{FLOAT} us\s+p99\s+{FLOAT} us", body, label)))
            for who, label in (("bare", "bare loop"), ("station", "local station"))}
    floor_p50, floor_p99 = _one(rf"bare UDP ping-pong.*?p50 {FLOAT} us, p99 {FLOAT} us", text, "UDP floor")
    cmd50, cmd99, fb50, fb99 = _one(rf"command local -> remote {FLOAT} / {FLOAT} us, feedback remote -> local "
                                    rf"{FLOAT} / {FLOAT} us", text, "station one-way latency")
    rates = {int(m.group(1)): {"local_cpu_pct": float(m.group(2)), "local_p99_us": float(m.group(3)),
                               "remote_cpu_pct": float(m.group(4))}
             for m in re.finditer(rf"rate\s+(\d+) Hz: local CPU\s+{FLOAT} % of a core, lateness p50 [\d.]+ us p99 {FLOAT} us; "
                                  rf"remote CPU\s+{FLOAT} %", text)}
    real = {m.group(1): {"p50_us": float(m.group(2)), "p99_us": float(m.group(3)), "bare_p50_us": float(m.group(4)),
                         "bare_p99_us": float(m.group(5))}
            for m in re.finditer(rf"(local_station|remote_station): lateness p50 {FLOAT} / p99 {FLOAT} us against the "
                                 rf"bare loop's {FLOAT} / {FLOAT} us", text)}
    ticks = {m.group(1): {"p50_us": float(m.group(2)), "p99_us": float(m.group(3))}
             for m in re.finditer(rf"remote servo tick, (\w+) held, .*?p50 {FLOAT} us, p99 {FLOAT} us", text)}
    object_cpu = {m.group(1): float(m.group(2)) for m in re.finditer(rf"remote CPU on (\w+): {FLOAT} % of a core", text)}
    runner = {int(m.group(1)): {"wall_s": float(m.group(2)), "x_each": float(m.group(3)), "x_aggregate": float(m.group(4))}
              for m in re.finditer(rf"(\d+) parallel: {FLOAT} s wall, {FLOAT}x real time each, {FLOAT}x aggregate", text)}
    components = {m.group(1): {"ns": float(m.group(2)) * {"ns": 1, "us": 1e3, "ms": 1e6}[m.group(3)],
                               "allocs": int(m.group(4)) if m.group(4) else None}
                  for m in re.finditer(r"^(BM_\w+)\s+([\d.]+) (ns|us|ms)\s+[\d.]+ (?:ns|us|ms)\s+\d+(?:.*?allocs=(\d+))?", text, re.M)}
    feedback = {m.group(1): {"per_s": float(m.group(2)), "mbit_s": float(m.group(3)), "hold_p50_us": float(m.group(4)),
                             "hold_p99_us": float(m.group(5)), "rtt_p50_us": float(m.group(6)), "rtt_p99_us": float(m.group(7)),
                             "lateness_p50_us": float(m.group(8)), "lateness_p99_us": float(m.group(9)),
                             "cpu_local_pct": float(m.group(10)), "cpu_remote_pct": float(m.group(11))}
                for m in re.finditer(rf"(periodic|on-command):\s+{FLOAT} feedback/s = {FLOAT} Mbit/s.*?p50 {FLOAT} / p99 "
                                     rf"{FLOAT} us before.*?p50 {FLOAT} / p99 {FLOAT} us; local loop lateness.*?p50 "
                                     rf"{FLOAT} / p99 {FLOAT} us; CPU local {FLOAT} %, remote {FLOAT} %", text)}
    console = {m.group(1): {"local_p50_us": float(m.group(2)), "local_p99_us": float(m.group(3)),
                            "local_cpu_pct": float(m.group(4)), "remote_p50_us": float(m.group(5)),
                            "remote_p99_us": float(m.group(6)), "remote_cpu_pct": float(m.group(7))}
               for m in re.finditer(rf"console (off|on): local lateness p50 {FLOAT} / p99 {FLOAT} us, CPU {FLOAT} %; remote "
                                    rf"lateness p50 {FLOAT} / p99 {FLOAT} us, CPU {FLOAT} %", text)}
    machine = re.search(r"machine: ([^\n]+)", text)
    return {"machine": machine.group(1) if machine else "unknown", "loops": loops,
            "one_way": {"floor_p50_us": floor_p50, "floor_p99_us": floor_p99, "command_p50_us": cmd50,
                        "command_p99_us": cmd99, "feedback_p50_us": fb50, "feedback_p99_us": fb99},
            "rates": rates, "real_programs": real, "remote_tick": ticks, "runner": runner, "object_cpu": object_cpu, "components": components,
            "feedback": feedback, "console": console}


def _status(ok):
    return "met" if ok else "**not met**"


def render(d):
    # JSON turns the integer keys (rates, runs in parallel) into strings: back to numbers.
    d = dict(d, rates={int(k): v for k, v in d["rates"].items()}, runner={int(k): v for k, v in d["runner"].items()})
    lo, ow, t = d["loops"], d["one_way"], d["remote_tick"]
    ratio = {m: lo[m]["station"]["p99_us"] / lo[m]["bare"]["p99_us"] for m in lo}
    c1k = d["rates"][1000]
    oc = d.get("object_cpu", {})
    run1 = d["runner"][1]
    rows = [
        ("local loop lateness p99 within 1.5x of a bare `clock_nanosleep` loop run beside it",
         "; ".join(f"{'SCHED_OTHER' if m == 'other' else '`--rt`'}: station p99 {lo[m]['station']['p99_us']:.0f} us vs bare "
                   f"{lo[m]['bare']['p99_us']:.0f} us (ratio {ratio[m]:.2f}), p50 {lo[m]['station']['p50_us']:.0f} vs "
                   f"{lo[m]['bare']['p50_us']:.0f} us" for m in sorted(lo)),
         _status(all(r <= 1.5 for r in ratio.values()))),
        ("software one-way latency p50 within 2x of the bare UDP floor, p99 under 200 us",
         f"floor (blocking ping-pong, 69/128 B; medians of 3 rounds) p50 {ow['floor_p50_us']:.1f} us; stations: command p50 "
         f"{ow['command_p50_us']:.0f} us ({ow['command_p50_us'] / ow['floor_p50_us']:.1f}x), p99 {ow['command_p99_us']:.0f} us; "
         f"feedback p50 {ow['feedback_p50_us']:.0f} us ({ow['feedback_p50_us'] / ow['floor_p50_us']:.1f}x), p99 "
         f"{ow['feedback_p99_us']:.0f} us",
         "command " + _status(ow["command_p50_us"] <= 2 * ow["floor_p50_us"] and ow["command_p99_us"] <= 200)
         + "; feedback " + _status(ow["feedback_p50_us"] <= 2 * ow["floor_p50_us"] and ow["feedback_p99_us"] <= 200)),
        ("each station under 10 % of one core at the default rates (1 kHz); the remote on every shipped object",
         f"local {c1k['local_cpu_pct']:.1f} %, remote {c1k['remote_cpu_pct']:.1f} % (`box40`, the default)"
         + (f"; remote on every shipped object {min(oc.values()):.1f}-{max(oc.values()):.1f} % (highest `"
            f"{max(oc, key=oc.get)}`)" if oc else ""),
         _status(c1k["local_cpu_pct"] < 10 and c1k["remote_cpu_pct"] < 10 and all(v < 10 for v in oc.values()))),
        ("one remote servo tick with the object held under 200 us at p99",
         ", ".join(f"`{o}` p50 {v['p50_us']:.0f} / p99 {v['p99_us']:.0f} us" for o, v in t.items()),
         _status(all(v["p99_us"] < 200 for v in t.values()))),
        ("runner at least 40x real time on the `paper` scenario",
         f"{run1['x_each']:.0f}x (`box40`, 60 s in {run1['wall_s']:.2f} s); "
         + ", ".join(f"{n} in parallel {v['x_each']:.0f}x each, {v['x_aggregate']:.0f}x aggregate"
                     for n, v in d["runner"].items() if n > 1),
         _status(run1["x_each"] >= 40)),
        ("the real programs' loop lateness beside a bare loop process (sockets, CSV on disk, MuJoCo)",
         "; ".join(f"`{n}` p50 {v['p50_us']:.0f} / p99 {v['p99_us']:.0f} us vs bare {v['bare_p50_us']:.0f} / "
                   f"{v['bare_p99_us']:.0f} us (p99 ratio {v['p99_us'] / v['bare_p99_us']:.2f})"
                   for n, v in d["real_programs"].items()),
         _status(all(v["p99_us"] <= 1.5 * v["bare_p99_us"] for v in d["real_programs"].values()))),
    ]
    con = d.get("console", {})
    if {"off", "on"} <= set(con):
        off, on = con["off"], con["on"]
        rows.append((
            "the console with 20 clients on each station: CPU at most 10 % of a core more, loop lateness p99 within 10 %",
            "; ".join(f"`{side}_station` CPU {off[side + '_cpu_pct']:.1f} -> {on[side + '_cpu_pct']:.1f} %, lateness p99 "
                      f"{off[side + '_p99_us']:.0f} -> {on[side + '_p99_us']:.0f} us" for side in ("local", "remote")),
            "CPU " + _status(all(on[s + "_cpu_pct"] - off[s + "_cpu_pct"] <= 10 for s in ("local", "remote")))
            + "; lateness " + _status(all(on[s + "_p99_us"] <= 1.1 * off[s + "_p99_us"] for s in ("local", "remote")))))
    lines = ["| goal | measured | status |", "|---|---|---|"] + [f"| {g} | {m} | {s} |" for g, m, s in rows]
    rate_line = "Command rate 100 / 1000 / 5000 Hz: local CPU " + " / ".join(
        f"{v['local_cpu_pct']:.1f}" for _, v in sorted(d["rates"].items())) + " % of a core, lateness p99 " + " / ".join(
        f"{v['local_p99_us']:.0f}" for _, v in sorted(d["rates"].items())) + " us; remote CPU " + " / ".join(
        f"{v['remote_cpu_pct']:.1f}" for _, v in sorted(d["rates"].items())) + " %."
    comp = ["", "| component (Google Benchmark, `bench_components`) | time per call | allocations |", "|---|---|---|"]
    comp += [f"| `{name}` | {v['ns'] / 1e3:.1f} us | {v['allocs'] if v['allocs'] is not None else '-'} |" if v["ns"] >= 1e4
             else f"| `{name}` | {v['ns']:.1f} ns | {v['allocs'] if v['allocs'] is not None else '-'} |"
             for name, v in d.get("components", {}).items()]
    fb = ["", "| feedback (1 kHz commands) | feedback/s | on the wire | remote holds the newest command p50 / p99 "
          "| round trip through both stations p50 / p99 | local lateness p50 / p99 | CPU local / remote |",
          "|---|---|---|---|---|---|---|"]
    fb += [f"| `{mode}` | {v['per_s']:.0f} | {v['mbit_s']:.2f} Mbit/s | {v['hold_p50_us']:.0f} / {v['hold_p99_us']:.0f} us "
           f"| {v['rtt_p50_us']:.0f} / {v['rtt_p99_us']:.0f} us | {v['lateness_p50_us']:.0f} / {v['lateness_p99_us']:.0f} us "
           f"| {v['cpu_local_pct']:.1f} / {v['cpu_remote_pct']:.1f} % |" for mode, v in d.get("feedback", {}).items()]
    return "\n".join(lines + ["", rate_line] + comp + fb)


def main():
    if len(sys.argv) != 3:
        print(__doc__)
        return 2
    with open(sys.argv[1]) as f:
        figures = parse(f.read())
    figures["meta"] = docs_meta.collect("bench/run_bench.sh --json docs/figures/bench.json")
    docs_meta.write_json(sys.argv[2], figures)
    print(render(figures))
    return 0


if __name__ == "__main__":
    sys.exit(main())
