#!/usr/bin/python3
"""The relay's delay against its spec, with the real stations through it: the remote station,
delay_relay in front of it, the local station sending through the relay, for SECONDS.

Usage: tools/relay_figures.py [--seconds 20] [--json PATH] [--build DIR]
Defaults as in the README: 1 kHz commands forward with `constant:delay=0.05`, 100 Hz feedback
back with `paper`. Prints the relay's per-direction report; with --json writes the figures,
which tools/refresh_docs.py renders in the README ("Without netem")."""
import argparse
import os
import re
import signal
import socket
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import docs_meta  # noqa: E402
from program_logs import wait_for  # noqa: E402

FWD_SPEC, BACK_SPEC = "constant:delay=0.05", "paper"
REPORT = re.compile(r"delay_relay (fwd|back): received (\d+) sent (\d+) lost (\d+) duplicated (\d+) .*?"
                    r"held p50 ([\d.]+) ms p99 ([\d.]+) ms max ([\d.]+) ms \| actual-intended p50 (-?[\d.]+) ms "
                    r"p99 (-?[\d.]+) ms max (-?[\d.]+) ms")
KEYS = ("received", "sent", "lost", "duplicated", "held_p50_ms", "held_p99_ms", "held_max_ms",
        "error_p50_ms", "error_p99_ms", "error_max_ms")


def free_udp_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def measure(build, seconds, work):
    local, remote = os.path.join(build, "local_station", "local_station"), os.path.join(build, "remote_station", "remote_station")
    relay_bin = os.path.join(build, "netem_scripts", "delay_relay")
    key = os.path.join(work, "k.key")
    subprocess.run([local, "--keygen", key], check=True, stdout=subprocess.DEVNULL)
    logs = {n: os.path.join(work, n + ".log") for n in ("remote", "relay", "local")}
    procs = []
    try:
        procs.append(subprocess.Popen([remote, "--key-file", key, "--bind", "127.0.0.1:0", "--duration", "0",
                                       "--log-dir", work], stdout=open(logs["remote"], "w"), stderr=subprocess.STDOUT))
        port = int(wait_for(logs["remote"], r"listening on [^ ,]+:(\d+)", procs[0]).group(1))
        listen = free_udp_port()
        procs.append(subprocess.Popen([relay_bin, "--listen", f"127.0.0.1:{listen}", "--forward", f"127.0.0.1:{port}",
                                       "--delay-fwd", FWD_SPEC, "--delay-back", BACK_SPEC],
                                      stdout=open(logs["relay"], "w"), stderr=subprocess.STDOUT))
        wait_for(logs["relay"], r"delay_relay: ", procs[1])
        subprocess.run([local, "--key-file", key, "--remote", f"127.0.0.1:{listen}", "--operator", "sine",
                        "--duration", str(seconds), "--log-dir", work], check=True,
                       stdout=open(logs["local"], "w"), stderr=subprocess.STDOUT, timeout=seconds + 60)
    finally:
        for p in reversed(procs):
            p.send_signal(signal.SIGINT)
            p.wait(timeout=30)
    with open(logs["relay"]) as f:
        found = {m.group(1): dict(zip(KEYS, map(float, m.groups()[1:]))) for m in REPORT.finditer(f.read())}
    if set(found) != {"fwd", "back"}:
        raise RuntimeError(f"relay report incomplete: {found}")
    return found


def render(d):
    f, b = d["fwd"], d["back"]
    return (f"Measured with the stations through it for {d['seconds']:g} s (1 kHz commands forward with `{d['fwd_spec']}`, "
            f"100 Hz feedback back with `{d['back_spec']}`): actual minus intended p50 {f['error_p50_ms']:.2f} ms, p99 "
            f"{f['error_p99_ms']:.2f} ms forward and p50 {b['error_p50_ms']:.2f} ms, p99 {b['error_p99_ms']:.2f} ms back, "
            f"max {max(f['error_max_ms'], b['error_max_ms']):.1f} ms; the held times follow the spec (forward p50 "
            f"{f['held_p50_ms']:.2f} ms, back p50 {b['held_p50_ms']:.0f} ms with a {b['held_max_ms']:.0f} ms maximum); "
            f"{f['received']:.0f} commands and {b['received']:.0f} feedback datagrams received, "
            f"{f['lost'] + b['lost']:.0f} lost.")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--json")
    ap.add_argument("--build", default=os.path.join(docs_meta.ROOT, "build"))
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as work:
        data = measure(a.build, a.seconds, work)
    data.update(seconds=a.seconds, fwd_spec=FWD_SPEC, back_spec=BACK_SPEC,
                meta=docs_meta.collect("tools/relay_figures.py"))
    print(render(data))
    if a.json:
        docs_meta.write_json(a.json, data)
    return 0


if __name__ == "__main__":
    sys.exit(main())
