#!/usr/bin/python3
"""The console's cost to the real programs: both stations at 1 kHz for SECONDS without a
console, then with --console and CLIENTS WebSocket clients on each, side by side in one run.
Prints loop lateness and CPU per station for both. The two alternate REPEATS times (off, on, off,
on, ...), and the medians over the repeats are reported: on a shared 2-core VM one 10-20 s run's
p99 moves by tens of percent from run to run, more than the console costs.
Usage: bench/console_bench.py BUILD SECONDS [CLIENTS] [REPEATS]"""
import os
import re
import selectors
import socket
import sys
import tempfile
import threading

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tools"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from program_logs import wait_for  # noqa: E402
from station_pair import median, run_pair  # noqa: E402



def readers(urls, stop, totals):
    """All the clients in one thread: raw sockets after the WebSocket handshake, drained with
    selectors, bytes counted (frames are not parsed). The clients stand in for browsers on other
    machines; on this 2-core VM they run at nice 19 in one light thread, so what is measured is
    the console's cost, not the load generator's."""
    os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), 19)
    sel = selectors.DefaultSelector()
    for url in urls:
        host, port, query = re.match(r"ws://([^:/]+):(\d+)/ws(\?.*)?", url).groups()
        s = socket.create_connection((host, int(port)), timeout=10)
        s.sendall((f"GET /ws{query or ''} HTTP/1.1\r\nHost: {host}:{port}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                   "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n").encode())
        reply = b""
        while b"\r\n\r\n" not in reply:
            reply += s.recv(4096)
        if not reply.startswith(b"HTTP/1.1 101"):
            raise RuntimeError(f"console refused a client: {reply[:40]!r}")
        s.setblocking(False)
        sel.register(s, selectors.EVENT_READ)
    while not stop.is_set():
        for key, _ in sel.select(timeout=0.1):
            try:
                totals[0] += len(key.fileobj.recv(1 << 16))
            except BlockingIOError:
                pass
    for key in list(sel.get_map().values()):
        key.fileobj.close()


def run(build, seconds, clients, console, work):
    extra = ["--console", "127.0.0.1:0"] if console else []
    totals = [0]

    def with_clients(llog, rlog):
        urls = [wait_for(log, r"console: (http://\S+)").group(1).replace("http://", "ws://").replace("/?", "/ws?")
                for log in (llog, rlog)]
        stop = threading.Event()
        thread = threading.Thread(target=readers, args=(urls * clients, stop, totals), daemon=True)
        thread.start()

        def finish():
            stop.set()
            thread.join(timeout=5)
        return finish

    r = run_pair(build, seconds, os.path.join(work, "on" if console else "off"), extra, extra,
                 with_clients if console else None)
    r["kbytes_per_client_s"] = totals[0] / (2 * clients) / seconds / 1e3 if console else 0.0
    return r


def main():
    build, seconds = sys.argv[1], float(sys.argv[2])
    clients = int(sys.argv[3]) if len(sys.argv) > 3 else 20
    repeats = int(sys.argv[4]) if len(sys.argv) > 4 else 3
    runs = {"off": [], "on": []}
    with tempfile.TemporaryDirectory() as work:
        for i in range(repeats):
            for name in ("off", "on"):
                d = os.path.join(work, str(i))
                os.makedirs(d, exist_ok=True)
                runs[name].append(run(build, seconds, clients, name == "on", d))
    for name, label in (("off", "no console"), ("on", f"console + {clients} clients on each")):
        rs = runs[name]
        med = {side: tuple(median([r[side][k] for r in rs]) for k in range(3)) for side in ("local", "remote")}
        each = ", ".join(f"{r['local'][1]:.0f}/{r['remote'][1]:.0f}" for r in rs)
        extra = f", {median([r['kbytes_per_client_s'] for r in rs]):.0f} kB/s to each client" if name == "on" else ""
        print(f"console {name}: local lateness p50 {med['local'][0]:.0f} / p99 {med['local'][1]:.0f} us, CPU "
              f"{med['local'][2]:.1f} %; remote lateness p50 {med['remote'][0]:.0f} / p99 {med['remote'][1]:.0f} us, CPU "
              f"{med['remote'][2]:.1f} % (medians of {repeats} alternating runs, {label}{extra}; p99 local/remote of each "
              f"run: {each} us)")

if __name__ == "__main__":
    main()
