#!/usr/bin/python3
"""The operator console in a real headless browser (Chromium over the DevTools protocol), while
the runner plays a scenario at 1x real time: the page updates, shows the values of the CSV rows
of the same instants, names B's cause, survives a reload, and the server stays bounded (20
clients at once, the client limit, a killed client, a malformed WebSocket frame, an oversized
HTTP request). And the stations' console: the token, and a non-loopback bind refused without a key.

TELEMANIP_CONSOLE_SCREENSHOT=PATH keeps the screenshot, TELEMANIP_CONSOLE_FIGURES=PATH writes the
measured snapshot-to-screen latency (tools/refresh_docs.py --console uses both)."""
import json
import math
import os
import re
import socket
import subprocess
import sys
import tempfile
import threading
import time
import unittest
import urllib.error
import urllib.request

sys.path.insert(0, os.path.dirname(__file__))
import testmain  # noqa: E402
import scenario  # noqa: E402
import browser  # noqa: E402
from test_stations import BUILD, LOCAL, REMOTE, listening_port, wait_for_match  # noqa: E402

SIM = os.path.join(BUILD, "sim", "telemanip_sim")
REPLAY = os.path.join(BUILD, "remote_station", "telemanip_replay")
DEG_TO_RAD = math.pi / 180
# Rest, then a push to +25 deg (beyond every shipped object's reach: B rises), back to 0.
PROFILE = ((0, 0), (3, 0), (7, 25), (11, 25), (13, 0), (16, 0))
DURATION_S = 16
CLIENTS = 20
MAX_CLIENTS = CLIENTS + 2  # the browser, the 20 clients, one more; the next is refused


def percentile(values, q):
    v = sorted(values)
    return v[min(len(v) - 1, int(q * len(v)))] if v else float("nan")


def raw_http(port, data, read_bytes=4096):
    """Sends raw bytes, returns what came back before the server closed (or 2 s passed)."""
    with socket.create_connection(("127.0.0.1", port), timeout=2) as s:
        s.sendall(data)
        got = b""
        try:
            while len(got) < read_bytes:
                chunk = s.recv(read_bytes)
                if not chunk:
                    break
                got += chunk
        except socket.timeout:
            pass
        return got


def assert_remote_shown_is_recorded(test, shown, by_t):
    """One remote view the page showed against the remote.csv row of the same instant."""
    row = by_t.get(round(shown["clock_s"], 6))
    test.assertIsNotNone(row, f"no remote.csv row at {shown['clock_s']}")
    test.assertAlmostEqual(shown["gamma_r_deg"], row["gamma_r_rad"] / DEG_TO_RAD, delta=0.006)
    test.assertAlmostEqual(shown["gamma_l_deg"], row["gamma_l_rx_rad"] / DEG_TO_RAD, delta=0.006)
    test.assertAlmostEqual(shown["gamma_true_deg"], row["gamma_true_rad"] / DEG_TO_RAD, delta=0.006)
    test.assertAlmostEqual(shown["f_k_n"], row["fk_n"], delta=0.006)
    test.assertEqual(shown["b"], row["b"] == 1)


class Client(threading.Thread):
    """A console client that reads every message as a live page would, counting frames."""

    def __init__(self, url):
        super().__init__(daemon=True)
        self.ws = browser.websocket.create_connection(url, timeout=10)
        self.hello = json.loads(self.ws.recv())
        self.frames = 0
        self.start()

    def run(self):
        try:
            while True:
                if json.loads(self.ws.recv())[0]["type"] == "frame":
                    self.frames += 1
        except Exception:  # closed by us or by the server
            pass

    def close(self):
        self.ws.close()
        self.join(timeout=5)


def websocket_handshake(port, path="/ws"):
    s = socket.create_connection(("127.0.0.1", port), timeout=3)
    s.sendall((f"GET {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
               "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n").encode())
    reply = b""
    while b"\r\n\r\n" not in reply:
        reply += s.recv(4096)
    assert reply.startswith(b"HTTP/1.1 101"), reply[:60]
    return s


@unittest.skipIf(browser.unavailable(), browser.unavailable() or "")
class ConsoleReplayInBrowser(unittest.TestCase):
    """A recording (--record) played into the console (telemanip_replay FILE --console) shows what
    the run showed: the page's values are the recorded CSV rows of the same instants, both sides
    of a runner's recording, the pads and fingers drawn (issue #28's console view of a recording)."""

    def test_a_recording_replayed_into_the_console_shows_its_rows(self):
        tmp = tempfile.TemporaryDirectory(prefix="telemanip_console_replay_")
        self.addCleanup(tmp.cleanup)
        profile = os.path.join(tmp.name, "push.csv")
        with open(profile, "w") as f:
            f.write("t_s,gamma_target_rad\n" + "".join(f"{t},{g * DEG_TO_RAD}\n" for t, g in PROFILE))
        out, rec = os.path.join(tmp.name, "run"), os.path.join(tmp.name, "run.mcap")
        subprocess.run([SIM, "--object", "box40", "--operator", profile, "--duration", "12", "--out", out, "--quiet",
                        "--record", rec], check=True, stdout=subprocess.DEVNULL, timeout=120)
        log = os.path.join(tmp.name, "replay.log")
        replay = subprocess.Popen([REPLAY, rec, "--console", "127.0.0.1:0", "--speed", "1"], stdout=open(log, "w"),
                                  stderr=subprocess.STDOUT)
        self.addCleanup(lambda: replay.poll() is None and replay.kill())
        url = wait_for_match(log, r"console: (http://\S+)", replay, timeout_s=30).group(1)
        page = browser.Browser(url)
        self.addCleanup(page.close)
        page.wait_for("window.tmConsole && tmConsole.shown.local && tmConsole.shown.remote", timeout_s=20)
        samples, shot = [], None
        shot_path = os.environ.get("TELEMANIP_CONSOLE_REPLAY_SCREENSHOT") or os.path.join(tmp.name, "replay.png")
        while replay.poll() is None:
            got = page.evaluate("JSON.stringify({shown: tmConsole.shown, draws: tmConsole.draws})")
            if got:
                samples.append(json.loads(got))
            remote = samples[-1]["shown"].get("remote") if samples else None
            if remote and remote["t_s"] > 9.5 and not shot:
                shot = page.screenshot(shot_path)
            time.sleep(0.2)
        self.assertEqual(replay.wait(), 0)
        rem = {round(r["t_s"], 6): r for r in scenario.read_csv(os.path.join(out, "remote.csv"))}
        checked = 0
        for smp in samples:
            shown = smp["shown"].get("remote")
            if not shown or shown["t_s"] < 2.5:
                continue
            assert_remote_shown_is_recorded(self, shown, rem)
            checked += 1
        self.assertGreater(checked, 20)
        self.assertTrue(any(smp["shown"]["remote"]["b"] for smp in samples if smp["shown"].get("remote")),
                        "the recorded push to +25 deg raised B: the replay must show it")
        last = samples[-1]["draws"]
        for key in ("traces", "pads", "fingers"):
            self.assertGreater(last[key], 20, key)
        self.assertIsNotNone(shot)


@unittest.skipIf(browser.unavailable(), browser.unavailable() or "")
class ConsoleInBrowser(unittest.TestCase):
    def test_console_during_a_run(self):
        tmp = tempfile.TemporaryDirectory(prefix="telemanip_console_")
        self.addCleanup(tmp.cleanup)
        profile = os.path.join(tmp.name, "push.csv")
        with open(profile, "w") as f:
            f.write("t_s,gamma_target_rad\n" + "".join(f"{t},{g * DEG_TO_RAD}\n" for t, g in PROFILE))
        out = os.path.join(tmp.name, "run")
        log = os.path.join(tmp.name, "sim.log")
        sim = subprocess.Popen([SIM, "--realtime", "--console", "127.0.0.1:0", "--console-max-clients", str(MAX_CLIENTS),
                                "--object", "box40", "--operator", profile, "--duration", str(DURATION_S), "--out", out,
                                "--quiet"], stdout=open(log, "w"), stderr=subprocess.STDOUT)
        self.addCleanup(lambda: sim.poll() is None and sim.kill())
        url = wait_for_match(log, r"console: (http://\S+)", sim, timeout_s=30).group(1)
        port = int(re.search(r":(\d+)/", url).group(1))
        ws_url = f"ws://127.0.0.1:{port}/ws"
        page = browser.Browser(url)
        self.addCleanup(page.close)
        page.wait_for("window.tmConsole && tmConsole.shown.local && tmConsole.shown.remote")
        self.assertFalse(page.evaluate("document.getElementById('local').hidden || document.getElementById('remote').hidden"))

        # 20 clients at once beside the browser: each gets the hello, then frames.
        clients = [Client(ws_url) for _ in range(CLIENTS)]
        for c in clients:
            self.assertEqual([m["type"] for m in c.hello], ["hello", "hello"])
        extra = browser.websocket.create_connection(ws_url, timeout=5)  # the last place
        with self.assertRaises(browser.websocket.WebSocketBadStatusException) as refused:
            browser.websocket.create_connection(ws_url, timeout=5)
        self.assertEqual(refused.exception.status_code, 503)
        extra.close()
        # A client killed without a close frame; its place comes back and a new one works.
        clients[0].ws.sock.shutdown(socket.SHUT_RDWR)
        clients[0].join(timeout=5)
        deadline = time.monotonic() + 5
        while True:
            try:
                clients[0] = Client(ws_url)
                break
            except browser.websocket.WebSocketBadStatusException:
                self.assertLess(time.monotonic(), deadline, "the killed client's place never came back")
                time.sleep(0.1)
        # A malformed WebSocket frame (unmasked, which a client must never send) is answered with
        # a close frame (opcode 8) and the connection ends.
        s = websocket_handshake(port)
        s.sendall(b"\x81\x05hello")
        got = b""
        deadline = time.monotonic() + 3
        while time.monotonic() < deadline:
            try:
                chunk = s.recv(65536)
            except socket.timeout:
                break
            if not chunk:
                break
            got += chunk
        s.close()
        self.assertIn(b"\x88", got, "no close frame after a malformed frame")
        # An oversized HTTP request: 431 and closed.
        reply = raw_http(port, b"GET / HTTP/1.1\r\nHost: x\r\nX-Big: " + b"a" * 16384 + b"\r\n\r\n")
        self.assertTrue(reply.startswith(b"HTTP/1.1 431"), reply[:40])

        # Sample what the page shows until the run ends; reload it once on the way.
        samples, reloaded, shot = [], False, None
        shot_path = os.environ.get("TELEMANIP_CONSOLE_SCREENSHOT") or os.path.join(tmp.name, "console.png")
        while sim.poll() is None:
            s = page.evaluate("JSON.stringify({shown: tmConsole.shown, draws: tmConsole.draws, messages: tmConsole.messages})")
            if s:
                samples.append(json.loads(s))
            remote = samples[-1]["shown"].get("remote") if samples else None
            if remote and remote["t_s"] > 9.5 and not shot:
                shot = page.screenshot(shot_path)
            if remote and remote["t_s"] > 12 and not reloaded:
                latencies_before_reload = page.evaluate("tmConsole.latencies_ms")
                page.reload()
                reloaded = True
                page.wait_for("window.tmConsole && tmConsole.messages > 0 && tmConsole.shown.remote", timeout_s=10)
                after_reload = json.loads(page.evaluate("JSON.stringify(tmConsole.shown.remote)"))
            time.sleep(0.2)
        latencies = latencies_before_reload + page.evaluate("tmConsole.latencies_ms")
        for c in clients:
            self.assertGreater(c.frames, 100, "a client stopped getting frames")  # 30/s for ~10 s
            c.close()
        self.assertEqual(sim.wait(), 0)

        # The traces, heat maps and finger drawing kept updating.
        first, last = samples[0]["draws"], samples[-1]["draws"]
        for key in ("traces", "pads", "fingers"):
            self.assertGreater(last[key] - first[key] if not reloaded else last[key], 20, key)
        self.assertTrue(reloaded, "the run ended before the reload")
        self.assertGreater(after_reload["t_s"], 12)

        # What the page showed is what the CSVs recorded at the same instants.
        rem = scenario.read_csv(os.path.join(out, "remote.csv"))
        loc = scenario.read_csv(os.path.join(out, "local.csv"))
        by_t = {round(r["t_s"], 6): r for r in rem}
        checked = 0
        for s in samples:
            r_shown = s["shown"].get("remote")
            if not r_shown or r_shown["t_s"] < 2.5:  # before the grasp the status has no checker row
                continue
            assert_remote_shown_is_recorded(self, r_shown, by_t)
            checked += 1
            l_shown = s["shown"]["local"]
            if l_shown["clock_s"] > loc[-1]["t_s"] + 1e-9:
                # The run's last ticks come after local.csv's last 5 ms row: nothing to
                # interpolate against, but they must be those last ticks and no later.
                self.assertLess(l_shown["clock_s"] - loc[-1]["t_s"], 0.005 + 1e-9)
                continue
            # local.csv has a row every 5 ms; the page shows the tick in between: interpolate.
            after = next(i for i, r in enumerate(loc) if r["t_s"] >= l_shown["clock_s"] - 1e-9)
            a, b = loc[max(after - 1, 0)], loc[after]
            w = 0.0 if b["t_s"] == a["t_s"] else (l_shown["clock_s"] - a["t_s"]) / (b["t_s"] - a["t_s"])
            self.assertLessEqual(b["t_s"] - a["t_s"], 0.0051)
            self.assertAlmostEqual(l_shown["gamma_l_deg"], (a["gamma_l_rad"] + w * (b["gamma_l_rad"] - a["gamma_l_rad"])) / DEG_TO_RAD,
                                   delta=0.01)
        self.assertGreater(checked, 20)

        # B's cause is named in words whenever B is shown, on both sides, and B did rise.
        b_samples = [s["shown"][side] for s in samples for side in ("local", "remote") if s["shown"].get(side, {}).get("b")]
        self.assertTrue(b_samples, "B never rose on the page")
        for shown in b_samples:
            self.assertIn(shown["b_cause"], ("friction cone", "joint limits / IK (reach)", "no contact"))

        # The screenshot is not blank: many colours, much of it not background.
        self.assertIsNotNone(shot)
        try:
            from PIL import Image
        except ImportError:
            self.skipTest("no python3-pil to read the screenshot")
        img = Image.open(shot).convert("RGB")
        colours = img.getcolors(maxcolors=1 << 20)
        self.assertGreater(len(colours), 50)
        background = max(colours)[0]
        self.assertGreater(1 - background / (img.width * img.height), 0.15)

        # The server counted what it refused and closed.
        with open(os.path.join(out, "local_summary.json")) as f:
            c = json.load(f)["console"]
        self.assertGreaterEqual(c["ws_refused_full"], 1)
        self.assertGreaterEqual(c["ws_bad_frames"], 1)
        self.assertGreaterEqual(c["oversized_http"], 1)
        self.assertGreaterEqual(c["ws_accepted"], CLIENTS + 4)
        self.assertGreaterEqual(c["ws_closed"], 4)  # the extra, the killed and the malformed client, the reload

        # Snapshot to screen: the station's stamp against the page's clock when it drew.
        p50, p95 = percentile(latencies, 0.5), percentile(latencies, 0.95)
        print(f"\nconsole: snapshot-to-screen latency p50 {p50:.1f} ms, p95 {p95:.1f} ms over {len(latencies)} frames; "
              f"{checked} samples matched the CSVs")
        self.assertLess(p50, 1000, "frames are queued, not live")
        if os.environ.get("TELEMANIP_CONSOLE_FIGURES"):
            with open(os.environ["TELEMANIP_CONSOLE_FIGURES"], "w") as f:
                json.dump({"latency_p50_ms": p50, "latency_p95_ms": p95, "frames": len(latencies),
                           "rate_hz": 30, "clients": CLIENTS + 1, "samples_matched": checked, "counters": c}, f, indent=2)


class StationConsole(unittest.TestCase):
    """The stations' console: token from the key, and no open console without one."""

    def test_token_required_and_non_loopback_needs_a_key(self):
        with tempfile.TemporaryDirectory(prefix="telemanip_console_") as tmp:
            key = os.path.join(tmp, "k.key")
            subprocess.run([LOCAL, "--keygen", key], check=True, stdout=subprocess.DEVNULL)
            log = os.path.join(tmp, "remote.log")
            remote = subprocess.Popen([REMOTE, "--key-file", key, "--bind", "127.0.0.1:0", "--console", "127.0.0.1:0",
                                       "--duration", "0", "--log-dir", tmp], stdout=open(log, "w"), stderr=subprocess.STDOUT)
            try:
                listening_port(log, remote)
                url = wait_for_match(log, r"console: (http://\S+)", remote).group(1)
                self.assertRegex(url, r"\?token=[0-9a-f]{32}$")
                base = url.split("?")[0]
                with self.assertRaises(urllib.error.HTTPError) as denied:
                    urllib.request.urlopen(base, timeout=5)
                self.assertEqual(denied.exception.code, 401)
                with self.assertRaises(urllib.error.HTTPError) as wrong:
                    urllib.request.urlopen(base + "?token=" + "0" * 32, timeout=5)
                self.assertEqual(wrong.exception.code, 401)
                with urllib.request.urlopen(url, timeout=5) as r:
                    self.assertIn("telemanip console", r.read().decode())
                with self.assertRaises(urllib.error.HTTPError) as post:
                    urllib.request.urlopen(urllib.request.Request(url, data=b"x", method="POST"), timeout=5)
                self.assertIn(post.exception.code, (405, 413))  # read-only: nothing but GET
            finally:
                remote.send_signal(2)
                remote.wait(timeout=30)
            with open(os.path.join(tmp, "remote_summary.json")) as f:
                c = json.load(f)["console"]
            self.assertEqual(c["unauthorized"], 2)
            self.assertGreaterEqual(c["files_served"], 1)
            # Without a key the console may only listen on loopback: one clear line, exit 2.
            r = subprocess.run([REMOTE, "--insecure", "--bind", "127.0.0.1:0", "--console", "0.0.0.0:0", "--duration", "1",
                                "--log-dir", tmp], capture_output=True, text=True, timeout=30)
            self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
            self.assertIn("needs --key-file", r.stdout + r.stderr)


if __name__ == "__main__":
    testmain.main()
