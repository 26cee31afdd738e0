#!/usr/bin/python3
"""A sine operator for a telemanip remote station, in Python: gamma^l = A sin(2 pi t / T),
sent at --rate-hz over the keyed link (docs/PROTOCOL.md), with the feedback printed once a
second. Usage:
  sine_operator.py --remote HOST:PORT --key-file KEY [--rate-hz 200] [--duration 30]
                   [--amplitude-deg 10] [--period-s 8] [--log sent.csv]
--log writes every command sent and every feedback received: kind, t_s (from the first
command), monotonic_ns (CLOCK_MONOTONIC, the stations' clock on one host), sequence, gamma
[rad] (gamma^l sent, or gamma^r received), B and the grasp state."""
import argparse
import math
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from telemanip_client import OperatorClient, parse_address, read_key_file  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--remote", type=parse_address, required=True)
    ap.add_argument("--key-file")
    ap.add_argument("--insecure", action="store_true", help="for a remote started with --insecure")
    ap.add_argument("--rate-hz", type=float, default=200.0)
    ap.add_argument("--duration", type=float, default=30.0, help="[s]")
    ap.add_argument("--amplitude-deg", type=float, default=10.0)
    ap.add_argument("--period-s", type=float, default=8.0)
    ap.add_argument("--round-trip-bound", type=float, default=1.3, help="T^l + T^r bounds [s] (HELLO retry)")
    ap.add_argument("--log")
    a = ap.parse_args()
    if (a.key_file is None) == (not a.insecure):
        ap.error("give --key-file, or --insecure for a remote started with --insecure")
    psk = read_key_file(a.key_file) if a.key_file else None
    client = OperatorClient(a.remote, psk, hello_retry_s=a.round_trip_bound + 0.5,
                            rekey_after_silence_s=2 * (a.round_trip_bound + 0.5))
    log = open(a.log, "w") if a.log else None
    if log:
        log.write("kind,t_s,monotonic_ns,sequence,gamma_rad,b,grasp_state\n")
    period_ns = int(1e9 / a.rate_hz)
    start = time.monotonic_ns()
    # Handshake first (at most 10 s): commands only leave sealed.
    while not client.live and time.monotonic_ns() - start < 10e9:
        client.poll()
        time.sleep(0.001)
    if not client.live:
        print("sine_operator: no session: is the remote up, and is the key the same?", file=sys.stderr)
        return 1
    t0 = time.monotonic_ns()
    next_tick, next_print = t0, t0
    while True:
        now = time.monotonic_ns()
        t = (now - t0) / 1e9
        if t >= a.duration:
            break
        fb = client.poll()
        if fb is not None and log:
            log.write(f"feedback,{t:.6f},{client.feedback_receive_ns},{fb.sequence},{fb.gamma_r_rad!r},{fb.b},"
                      f"{fb.grasp_state}\n")
        gamma = math.radians(a.amplitude_deg) * math.sin(2 * math.pi * t / a.period_s)
        if client.send(gamma) and log:
            log.write(f"command,{t:.6f},{client.last_send_ns},{client.sequence},{gamma!r},,\n")
        if now >= next_print and client.feedback is not None:
            f = client.feedback
            print(f"t {t:5.1f} s  gamma_l {math.degrees(gamma):6.2f} deg  gamma_r {math.degrees(f.gamma_r_rad):6.2f} "
                  f"deg  B {f.b}  {f.grasp_state}  link {'ok' if client.link_ok() else 'LOST'}", flush=True)
            next_print += 1_000_000_000
        next_tick += period_ns
        time.sleep(max(0.0, (next_tick - time.monotonic_ns()) / 1e9))
    print(f"sine_operator: {dict(sorted(client.counters.items()))}", flush=True)
    if log:
        log.close()
    client.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
