#!/usr/bin/python3
"""Issue #29's attacks on sessions and handshake budgets, against the real binaries on
127.0.0.1 (the withheld-and-late-injected commands are in test_attacks.py):

- RETRY starvation: a stranger floods command-shaped frames of unknown sessions while the
  remote is killed and restarted; the local station still re-keys within 100 ms of the new
  remote listening and never loses the link (per-source RETRY budgets);
- 30 HELLOs recorded from 30 earlier local runs, replayed in ascending order at 2,000/s after a
  remote restart: no X25519 and no WELCOME for the attacker, and the real local re-keys within
  100 ms (cookies, per-source HELLO budgets);
- a handshake spliced between two station pairs that share one key is refused (identities);
- re-keying every 2 s during a run loses no command and no feedback;
- a delay that grows to 95 % of the bound and stays is never refused (and past a tighter bound
  it is: the control).
Each of the first three fails on the code before wire v5 (README "Threat model"): to see it,
run this file with TELEMANIP_BUILD naming a build of that code and TELEMANIP_WIRE_VERSION=4
(the splice then needs its --identity options left out: TELEMANIP_NO_IDENTITIES=1)."""
import json
import os
import re
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time
import unittest

sys.path.insert(0, os.path.dirname(__file__))
import scenario  # noqa: E402
from test_stations import LOCAL, REMOTE, listening_port, stop, wait_for_line  # noqa: E402
import testmain  # noqa: E402

VERSION = int(os.environ.get("TELEMANIP_WIRE_VERSION", "5"))  # another only to run the tests on older code
NO_IDENTITIES = os.environ.get("TELEMANIP_NO_IDENTITIES") == "1"
TYPE_COMMAND, TYPE_HELLO, TYPE_WELCOME, TYPE_RETRY, TYPE_COOKIE = 1, 3, 4, 5, 6
COMMAND_SIZE = 70
REKEY_BOUND_S = 0.1  # the bar: re-keyed within 100 ms of the new remote's start


def command_shaped(session_id):
    """A frame that passes every check before the session lookup: the costliest stranger."""
    return bytes([0x54, 0x4D, VERSION, TYPE_COMMAND]) + struct.pack("<Q", session_id) + os.urandom(COMMAND_SIZE - 12)


def log_time_s(line):
    """The time of a log line's stamp "[2026-12-24 02:53:14.960]" [s of its day]."""
    h, m, sec = re.match(r"\[\d{4}-\d\d-\d\d (\d\d):(\d\d):(\d\d\.\d+)\]", line).groups()
    return int(h) * 3600 + int(m) * 60 + float(sec)


def rekey_after_listening_s(log_path):
    """From the remote's "listening on" line to its first "operator session ... is live" [s]:
    the re-key as the restarted remote saw it, to the millisecond of its log stamps."""
    lines = open(log_path).read().splitlines()
    listening = next(log_time_s(line) for line in lines if "listening on" in line)
    live = [log_time_s(line) for line in lines if re.search(r"operator session \w+ from .* is live", line)]
    return live[0] - listening if live else None


class Relay(threading.Thread):
    """local <-> relay <-> remote; records every HELLO the local sends through it."""

    def __init__(self, remote_port):
        super().__init__(daemon=True)
        self.remote_port = remote_port
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.05)
        self.port = self.sock.getsockname()[1]
        self.local, self.hellos, self.stop = None, [], False

    def run(self):
        while not self.stop:
            try:
                d, addr = self.sock.recvfrom(2048)
            except socket.timeout:
                continue
            if addr[1] == self.remote_port:
                if self.local:
                    self.sock.sendto(d, self.local)
                continue
            self.local = addr
            if len(d) >= 4 and d[3] == TYPE_HELLO:
                self.hellos.append(d)
            self.sock.sendto(d, ("127.0.0.1", self.remote_port))
        self.sock.close()


class SessionAttacks(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="telemanip_session_attacks_")
        cls.key = os.path.join(cls.tmp.name, "k.key")
        subprocess.run([LOCAL, "--keygen", cls.key], check=True, stdout=subprocess.DEVNULL)
        cls.rt = ["--rt"] if os.geteuid() == 0 else []

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def remote(self, run_dir, port=0, name="remote.log", extra=()):
        log = os.path.join(run_dir, name)
        p = subprocess.Popen([REMOTE, "--key-file", self.key, "--bind", f"127.0.0.1:{port}", "--delay", "none",
                              "--object", "ellipsoid_25x18", "--duration", "0", "--log-dir", run_dir, *self.rt, *extra],
                             stdout=open(log, "w"), stderr=subprocess.STDOUT)
        return p, listening_port(log, p)

    def local(self, run_dir, port, duration_s, name="local.log", extra=()):
        log = os.path.join(run_dir, name)
        p = subprocess.Popen([LOCAL, "--key-file", self.key, "--remote", f"127.0.0.1:{port}", "--delay", "none",
                              "--operator", "hold", "--duration", str(duration_s), "--log-dir", run_dir, *self.rt,
                              *extra], stdout=open(log, "w"), stderr=subprocess.STDOUT)
        return p

    def restart_under_attack(self, run_dir, attack):
        """A local holds with a remote; the remote is killed and restarted on its port while
        attack(port, stop_event) runs from a stranger's socket. Returns (re-key time after the
        new remote listened [s], time from the kill to its listening [s], local summary, new
        remote summary, what the attack returned)."""
        os.makedirs(run_dir)
        remote, port = self.remote(run_dir)
        local = self.local(run_dir, port, 14)
        stop_event, result = threading.Event(), {}
        attacker = threading.Thread(target=lambda: result.update(attack(port, stop_event)), daemon=True)
        try:
            wait_for_line(os.path.join(run_dir, "local.log"), "with the remote is live", local)
            time.sleep(3)
            attacker.start()
            time.sleep(0.5)
            killed_at = time.monotonic()
            remote.send_signal(signal.SIGKILL)
            remote.wait()
            remote, _ = self.remote(run_dir, port, "remote2.log")
            listening_at = time.monotonic()
            time.sleep(3)
            stop_event.set()
            attacker.join(timeout=10)
            local.wait(timeout=40)
        finally:
            stop_event.set()
            stop(local, remote)
        rekey_s = rekey_after_listening_s(os.path.join(run_dir, "remote2.log"))
        self.assertIsNotNone(rekey_s, "the restarted remote never took a command")
        with open(os.path.join(run_dir, "local_summary.json")) as f:
            lsum = json.load(f)
        with open(os.path.join(run_dir, "remote_summary.1.json")) as f:
            rsum = json.load(f)
        return rekey_s, listening_at - killed_at, lsum, rsum, result

    def test_a_stranger_cannot_starve_the_retry_after_a_remote_restart(self):
        """Command-shaped frames of random sessions at ~20,000/s from another socket, across a
        remote restart (20 a millisecond against the local's one command: with one RETRY budget
        for everyone, the stranger takes nearly every RETRY slot): they spend their own
        address's RETRY budget only."""
        def flood(port, stop_event):
            # Evenly spaced, one frame every 50 us (a busy wait): whenever the new remote's
            # socket opens, the next datagram to arrive is the stranger's 19 times in 20.
            s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            s.setblocking(False)
            sent = retries = 0
            t0 = time.perf_counter()
            while not stop_event.is_set():
                s.sendto(command_shaped(int.from_bytes(os.urandom(8), "little") | 1), ("127.0.0.1", port))
                sent += 1
                if sent % 20 == 0:
                    try:
                        while True:
                            d = s.recv(512)
                            retries += len(d) >= 4 and d[3] == TYPE_RETRY
                    except (BlockingIOError, ConnectionRefusedError):
                        pass
                while time.perf_counter() < t0 + sent / 20000:
                    pass
            return {"sent": sent, "retries": retries, "seconds": time.perf_counter() - t0}

        rekey_s, restart_s, lsum, rsum, attack = self.restart_under_attack(
            os.path.join(self.tmp.name, "retry_starvation"), flood)
        print(f"\nRETRY starvation: {attack['sent']} frames at {attack['sent'] / attack['seconds']:.0f}/s; the stranger "
              f"got {attack['retries']} RETRYs; re-keyed {1000 * rekey_s:.0f} ms after the new remote listened "
              f"(kill to start {restart_s:.2f} s); link lost {lsum['link_lost_events']} times")
        self.assertGreater(attack["sent"] / attack["seconds"], 5000, "the flood was too slow to mean anything")
        self.assertLessEqual(rekey_s, REKEY_BOUND_S)
        # At most one RETRY per 250 ms to the stranger's own address (over its ~3.5 s at the new remote).
        self.assertLessEqual(attack["retries"], 3.5 / 0.25 + 2)
        self.assertGreaterEqual(rsum["packets"]["handshake"]["retries_sent"], 1)
        if restart_s < 0.8:  # the link timeout is 1 s: judge LINK_LOST only when the restart left room
            self.assertEqual(lsum["link_lost_events"], 0)

    def test_recorded_hellos_replayed_after_a_remote_restart_cost_no_x25519(self):
        """30 HELLOs recorded (through a relay) from 30 earlier local runs, replayed in ascending
        timestamp order at 2,000/s while the restarted remote re-keys the real local."""
        rec_dir = os.path.join(self.tmp.name, "hello_recording")
        os.makedirs(rec_dir)
        remote, port = self.remote(rec_dir)
        recorded = []
        try:
            for batch in range(5):  # 6 local runs at a time, each through its own relay
                relays = [Relay(port) for _ in range(6)]
                locals_ = []
                for i, r in enumerate(relays):
                    time.sleep(0.12)  # within the remote's X25519 rate (1 per 100 ms over all sources)
                    r.start()
                    d = os.path.join(rec_dir, f"run{batch}_{i}")
                    os.makedirs(d)
                    # 3 s: a first HELLO refused because a newer one of a run beside it came first
                    # (the newest-timestamp rule is over all initiators) is resent after 1.8 s
                    locals_.append(self.local(d, r.port, 3))
                for p in locals_:
                    p.wait(timeout=30)
                for r in relays:
                    r.stop = True
                    r.join(timeout=5)
                    recorded += r.hellos
        finally:
            stop(None, remote)
        # Each run's HELLO that carried its cookie: the one its remote answered with a WELCOME.
        replay = sorted((h for h in recorded if VERSION < 5 or (len(h) >= 148 and h[132:148] != bytes(16))),
                        key=lambda h: struct.unpack_from("<q", h, 52)[0])
        self.assertEqual(len(replay), 30, "not one answered HELLO recorded per local run")

        def replay_hellos(port_, stop_event):
            s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            s.setblocking(False)
            answers = {TYPE_WELCOME: 0, TYPE_COOKIE: 0, TYPE_RETRY: 0}
            sent = 0
            while not stop_event.is_set():  # again and again, each pass in ascending order
                t0 = time.monotonic()
                for i, h in enumerate(replay):
                    s.sendto(h, ("127.0.0.1", port_))
                    sent += 1
                    time.sleep(max(0.0, t0 + (i + 1) / 2000 - time.monotonic()))
                try:
                    while True:
                        d = s.recv(512)
                        if len(d) >= 4 and d[3] in answers:
                            answers[d[3]] += 1
                except (BlockingIOError, ConnectionRefusedError):
                    pass
            return {"sent": sent, "answers": answers}

        rekey_s, restart_s, lsum, rsum, attack = self.restart_under_attack(
            os.path.join(self.tmp.name, "hello_replay"), replay_hellos)
        hs = rsum["packets"]["handshake"]
        hs.setdefault("cookies_sent", 0)
        print(f"\nrecorded HELLOs: {len(replay)} from {len(recorded)} recorded, replayed {attack['sent']} times at "
              f"2,000/s; the restarted remote did {hs['hellos_accepted']} X25519 (WELCOMEs), sent "
              f"{hs['cookies_sent']} COOKIEs; the attacker got {attack['answers'][TYPE_WELCOME]} WELCOMEs and "
              f"{attack['answers'][TYPE_COOKIE]} COOKIEs; re-keyed {1000 * rekey_s:.0f} ms after the new remote "
              f"listened (kill to listening {restart_s:.2f} s); link lost {lsum['link_lost_events']} times")
        self.assertEqual(attack["answers"][TYPE_WELCOME], 0, "WELCOMEs went to the attacker")
        self.assertEqual(hs["hellos_accepted"], 1, "X25519 for someone other than the real local")
        self.assertLessEqual(rekey_s, REKEY_BOUND_S)
        if restart_s < 0.8:
            self.assertEqual(lsum["link_lost_events"], 0)

    def test_a_handshake_spliced_between_two_pairs_that_share_a_key_is_refused(self):
        """Pairs A and B hold one key. Local A is routed to remote B: B refuses it
        (wrong_identity), does no X25519 and sends no COOKIE; local A never goes live. Local B,
        to its own remote, does."""
        run_dir = os.path.join(self.tmp.name, "splice")
        os.makedirs(os.path.join(run_dir, "a"))
        os.makedirs(os.path.join(run_dir, "b"))
        def named(*args):
            return [] if NO_IDENTITIES else list(args)

        remote_b, port_b = self.remote(run_dir, extra=named("--identity", "remote-b", "--accept-identities", "local-b"))
        local_a = local_b = None
        try:
            local_a = self.local(os.path.join(run_dir, "a"), port_b, 3,
                                 extra=named("--identity", "local-a", "--remote-identity", "remote-a"))
            local_b = self.local(os.path.join(run_dir, "b"), port_b, 3,
                                 extra=named("--identity", "local-b", "--remote-identity", "remote-b"))
            rc_a, rc_b = local_a.wait(timeout=30), local_b.wait(timeout=30)
        finally:
            stop(local_a, remote_b)
            if local_b is not None and local_b.poll() is None:
                local_b.kill()
        with open(os.path.join(run_dir, "remote_summary.json")) as f:
            rsum = json.load(f)
        by_reason = rsum["packets"]["rejected_by_reason"]
        hs = rsum["packets"]["handshake"]
        hs.setdefault("cookies_sent", 0)
        a_log = open(os.path.join(run_dir, "a", "local.log")).read()
        print(f"\nspliced handshake: remote-b refused {by_reason.get('wrong_identity', 0)} HELLOs of local-a "
              f"(wrong_identity), did {hs['hellos_accepted']} X25519 (local-b's), sent {hs['cookies_sent']} COOKIEs; "
              f"local-a exit code {rc_a}, local-b {rc_b}")
        self.assertGreaterEqual(by_reason.get("wrong_identity", 0), 1)
        self.assertNotIn("with the remote is live", a_log)
        self.assertEqual(hs["hellos_accepted"], 1)  # local-b's only
        self.assertEqual(hs["cookies_sent"], 1)     # local-b's first HELLO only
        self.assertEqual(rc_b, 0)

    def test_re_keying_every_2_s_loses_no_command(self):
        """--rekey-after 2 on both stations for 20 s: nine re-keys, a command sent on every tick
        and every one accepted, none rejected or stale either way. (The 10-minute run at the
        default interval, with the loops' lateness beside a run without re-keys, is
        tools/rekey_soak.py.)"""
        run_dir = os.path.join(self.tmp.name, "rekey")
        os.makedirs(run_dir)
        remote, port = self.remote(run_dir, extra=["--rekey-after", "2"])
        local = None
        try:
            local = self.local(run_dir, port, 20, extra=["--rekey-after", "2"])
            local.wait(timeout=60)
        finally:
            stop(local, remote)
        lsum, rsum = scenario.summaries(run_dir)
        lp, rp = lsum["packets"], rsum["packets"]
        rows = scenario.read_csv(os.path.join(run_dir, "remote.csv"))
        local_end = scenario.read_csv(os.path.join(run_dir, "local.csv"))[-1]["t_s"]
        ages = [r["command_age_s"] for r in rows if r["command_age_s"] == r["command_age_s"] and r["t_s"] < local_end]
        after_first = ages[next(i for i, a in enumerate(ages) if a < 0.05):]
        commands = lp["commands_sent"] - lp["handshake_sent"]  # the link's count includes its HELLOs
        # The loops' own worst lateness: a stall of the loop that sends, or of the one that logs
        # the age, shows there too (a VM stall, or two FIFO peers of another test on both cores).
        stall_s = 1e-6 * max(lsum["loop"]["lateness_max_us"], rsum["loop"]["lateness_max_us"])
        print(f"\nre-keying every 2 s: {lp['handshake']['rekeys']} re-keys; commands sent {commands}, "
              f"accepted {rp['command_accepted']}, rejected {rp['command_rejected']}; largest command age "
              f"{1000 * max(after_first):.1f} ms (20 Hz samples); lateness p99 local "
              f"{lsum['loop']['lateness_p99_us']} us, remote {rsum['loop']['lateness_p99_us']} us, worst of both "
              f"{1000 * stall_s:.1f} ms")
        self.assertGreaterEqual(lp["handshake"]["rekeys"], 8)
        self.assertEqual(rp["handshake"]["rekeys"], lp["handshake"]["rekeys"])
        self.assertEqual(rp["command_rejected"], 0, rp["rejected_by_reason"])
        self.assertEqual(lp["feedback_rejected"], 0, lp["rejected_by_reason"])
        self.assertEqual(rp["command_stale"] + lp["feedback_stale"], 0)
        # Every tick the local stepped sent a command (no_session: the ticks before the first
        # session was live): a re-key withholds none. The loop's last wake-up ends the run unstepped.
        self.assertEqual(commands + lp["no_session"], lsum["loop"]["ticks"] - 1)
        # No shim delay on localhost and the remote outlives the local: every command arrives.
        self.assertEqual(rp["command_accepted"], commands)
        # Commands came every millisecond through every re-key (20 Hz samples of their age while
        # the local ran): no gap beyond 20 ms that the loops' own lateness does not explain. (CI
        # once saw a 37.9 ms age in the sanitizer pass, with another real-time test beside it.)
        self.assertLess(max(after_first), 0.02 + stall_s)

    def test_a_delay_that_grows_to_95_percent_of_the_bound_and_stays_is_never_refused(self):
        """Both stations' shims delay their datagrams 0 s, then growing over 6 s to 0.6175 s
        (95 % of T^l = T^r = 0.65 s) and staying there: nothing is refused too_late. The
        control, the same channel against a remote bound of 0.5 s, refuses commands."""
        run_dir = os.path.join(self.tmp.name, "growing_delay")
        trace = os.path.join(self.tmp.name, "ramp_to_95_percent.csv")
        with open(trace, "w") as f:
            f.write("t_s,delay_s\n0,0\n3,0\n9,0.6175\n60,0.6175\n")
        spec = f"trace:file={trace},end=hold"
        results = {}
        for name, tbar_l in (("bound", "0.65"), ("control", "0.5")):
            d = os.path.join(run_dir, name)
            os.makedirs(d)
            log = os.path.join(d, "remote.log")
            remote = subprocess.Popen([REMOTE, "--key-file", self.key, "--bind", "127.0.0.1:0", "--delay", spec,
                                       "--object", "ellipsoid_25x18", "--duration", "0", "--log-dir", d,
                                       "--tbar-l", tbar_l, *self.rt], stdout=open(log, "w"), stderr=subprocess.STDOUT)
            port = listening_port(log, remote)
            local = subprocess.Popen([LOCAL, "--key-file", self.key, "--remote", f"127.0.0.1:{port}", "--delay", spec,
                                      "--operator", "hold", "--duration", "16", "--log-dir", d, *self.rt],
                                     stdout=open(os.path.join(d, "local.log"), "w"), stderr=subprocess.STDOUT)
            results[name] = (remote, local, d)
        for remote, local, _ in results.values():
            try:
                local.wait(timeout=60)
            finally:
                stop(local, remote)
        lsum, rsum = scenario.summaries(results["bound"][2])
        _, csum = scenario.summaries(results["control"][2])
        late = (rsum["packets"]["rejected_by_reason"]["too_late"], lsum["packets"]["rejected_by_reason"]["too_late"])
        print(f"\ndelay growing to 95 % of the bound and staying: {late[0]} commands and {late[1]} feedback refused "
              f"too_late of {rsum['packets']['command_accepted']} and {lsum['packets']['feedback_accepted']} accepted; "
              f"the control (remote bound 0.5 s) refused {csum['packets']['rejected_by_reason']['too_late']} commands")
        self.assertEqual(late, (0, 0))
        self.assertGreater(rsum["packets"]["command_accepted"], 10000)
        self.assertGreater(csum["packets"]["rejected_by_reason"]["too_late"], 1000)


if __name__ == "__main__":
    testmain.main()
