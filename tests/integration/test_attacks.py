#!/usr/bin/python3
"""Bad input and attacks against the real binaries on localhost: forged, replayed, truncated,
oversized, random, wrong-version and foreign-session datagrams and replayed or forged handshakes
are all rejected and counted by reason while the run tracks and holds the object as well as
without them; a recorded session replayed while the live one is frozen, with its own or a
higher send clock, is never accepted and the live session is back within 1 s; a captured data
datagram carries none of the values it encodes; floods of garbage and of well-formed forgeries
leave the loops on time, every datagram counted, and the memory flat."""
import bisect
import json
import math
import multiprocessing
import os
import random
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


TYPE_COMMAND, TYPE_FEEDBACK, TYPE_HELLO = 1, 2, 3


def of_type(payloads, t):
    return [p for p in payloads if len(p) >= 4 and p[:2] == b"TM" and p[3] == t]


def with_session(d, session):
    return d[:4] + struct.pack("<Q", session) + d[12:]


def with_send_time(d, send_ns):
    return d[:20] + struct.pack("<q", send_ns) + d[28:]


def flipped(d, at):
    return d[:at] + bytes([d[at] ^ 0x01]) + d[at + 1:]


def rss_kb(pid):
    with open(f"/proc/{pid}/status") as f:
        return int(re.search(r"VmRSS:\s+(\d+)", f.read()).group(1))


class Capture(threading.Thread):
    """Records UDP payloads sent to a port on lo (AF_PACKET, needs root): real datagrams to replay."""

    def __init__(self, port, limit=200):
        super().__init__(daemon=True)
        self.port, self.limit, self.payloads = port, limit, []
        self.sock = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.ntohs(0x0003))
        self.sock.bind(("lo", 0))
        self.sock.settimeout(0.2)
        self.stop = False

    def run(self):
        while not self.stop and len(self.payloads) < self.limit:
            try:
                frame = self.sock.recv(2048)
            except socket.timeout:
                continue
            if len(frame) < 42 or frame[12:14] != b"\x08\x00" or frame[23] != 17:
                continue
            ihl = (frame[14] & 0x0F) * 4
            udp = 14 + ihl
            dport = struct.unpack("!H", frame[udp + 2:udp + 4])[0]
            if dport == self.port:
                self.payloads.append(frame[udp + 8:])
        self.sock.close()


class StationPair(unittest.TestCase):
    """A key and a remote/local pair started on it; the tests are in the two classes below."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="telemanip_attack_")
        cls.key_path = os.path.join(cls.tmp.name, "k.key")
        subprocess.run([LOCAL, "--keygen", cls.key_path], check=True, stdout=subprocess.DEVNULL)
        cls.key = bytes.fromhex(open(cls.key_path).read().strip())
        cls.profile = os.path.join(cls.tmp.name, "profile.csv")
        scenario.write_profile(cls.profile)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def start_remote(self, run_dir, rt=False, security=None):
        rlog = open(os.path.join(run_dir, "remote.log"), "w")
        remote = subprocess.Popen([REMOTE, "--bind", "127.0.0.1:0", "--delay", "constant:delay=0.05",
                                   "--object", "ellipsoid_25x18", "--duration", "0", "--log-dir", run_dir]
                                  + (security or ["--key-file", self.key_path]) + (["--rt"] if rt else []),
                                  stdout=rlog, stderr=subprocess.STDOUT)
        return remote, listening_port(os.path.join(run_dir, "remote.log"), remote)

    def start_local(self, run_dir, port, duration_s, operator, rt=False, security=None):
        llog = open(os.path.join(run_dir, "local.log"), "w")
        local = subprocess.Popen([LOCAL, "--remote", f"127.0.0.1:{port}", "--delay", "constant:delay=0.05",
                                  "--operator", operator, "--duration", str(duration_s), "--log-dir", run_dir]
                                 + (security or ["--key-file", self.key_path]) + (["--rt"] if rt else []),
                                 stdout=llog, stderr=subprocess.STDOUT)
        wait_for_line(os.path.join(run_dir, "local.log"), "bind port", local)
        local_port = int(re.search(r"bind port (\d+)", open(os.path.join(run_dir, "local.log")).read()).group(1))
        return local, local_port

    def start_pair(self, run_dir, duration_s, operator, rt=False):
        remote, port = self.start_remote(run_dir, rt)
        local, local_port = self.start_local(run_dir, port, duration_s, operator, rt)
        return remote, local, port, local_port


class Attacks(StationPair):
    """Forged, replayed, withheld and captured datagrams (ctest: integration_attacks)."""

    def test_attack_mix_is_rejected_by_reason_and_the_run_still_tracks(self):
        if os.geteuid() != 0:
            self.skipTest("capturing datagrams to replay needs root (AF_PACKET)")
        run_dir = os.path.join(self.tmp.name, "mix")
        os.makedirs(run_dir)
        remote, port = self.start_remote(run_dir)
        cap = Capture(port)  # from before the local starts: its HELLO is recorded too
        cap.start()
        local, _ = self.start_local(run_dir, port, scenario.DURATION_S, self.profile)
        sent = {"bad_mac": 0, "replay": 0, "truncated": 0, "oversized": 0, "bad_magic": 0, "bad_version": 0,
                "unknown_session": 0, "handshake_replay": 0}
        rng = random.Random(5)
        try:
            s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            cap.join(timeout=10)
            commands, hellos = of_type(cap.payloads, TYPE_COMMAND), of_type(cap.payloads, TYPE_HELLO)
            self.assertGreater(len(commands), 50, "captured nothing to replay")
            # (on lo a tap sees every datagram twice: leaving and arriving); two HELLOs: the first is
            # answered with a COOKIE, the second carries it
            self.assertEqual(len(set(hellos)), 2, "the local station's HELLOs were not captured")
            deadline = time.monotonic() + scenario.DURATION_S - 4
            while time.monotonic() < deadline:
                c = rng.choice(commands)
                burst = [
                    ("bad_mac", flipped(c, rng.randrange(12, len(c)))),          # live session, forged body or tag
                    ("bad_mac", hellos[0][:148] + bytes(rng.getrandbits(8) for _ in range(32))),  # HELLO, wrong MAC
                    ("replay", c),                                                # captured, replayed
                    ("handshake_replay", hellos[0]),                              # the captured HELLO again
                    ("truncated", c[:rng.randrange(1, len(c))]),
                    ("truncated", hellos[0][:rng.randrange(4, 180)]),
                    ("oversized", bytes(rng.randrange(257, 1400))),
                    ("bad_magic", bytes(rng.getrandbits(8) for _ in range(60)).replace(b"TM", b"XX")),
                    ("bad_version", c[:2] + bytes([1]) + c[3:]),                  # the v1 format
                    ("unknown_session", with_session(c, rng.randrange(1, 2**64))),  # a foreign or earlier session
                ]
                for reason, d in burst:
                    s.sendto(d, ("127.0.0.1", port))
                    sent[reason] += 1
                time.sleep(0.01)
            local.wait(timeout=scenario.DURATION_S + 30)
        finally:
            cap.stop = True
            stop(local, remote)
        self.assertEqual(local.returncode, 0)
        _, _, lsum, rsum = scenario.check_run(self, run_dir)  # the same assertions as without attack
        by_reason = rsum["packets"]["rejected_by_reason"]
        for reason, n in sent.items():
            self.assertEqual(by_reason[reason], n, reason)
        # Every replayed capture is rejected: older than the newest (stale) or the same (duplicate).
        self.assertEqual(rsum["packets"]["command_duplicate"] + rsum["packets"]["command_stale"], sent["replay"])
        self.assertEqual(rsum["packets"]["sessions_adopted"], 1)
        self.assertEqual(rsum["packets"]["handshake"]["hellos_accepted"], 1)
        self.assertEqual(rsum["packets"]["handshake"]["retries_sent"], 0)
        self.assertEqual(rsum["packets"]["command_rejected"], sum(sent.values()))

    def test_a_recorded_session_replayed_while_the_live_one_is_frozen_is_never_accepted(self):
        """Session A is recorded through a tap; live session B is frozen (SIGSTOP) for 1.5 s while
        A's datagrams are replayed to the remote at 200/s for 4 s, every other one rewritten to a
        send clock 1000 s ahead. Nothing of A is accepted, and B is linked again within 1 s."""
        if os.geteuid() != 0:
            self.skipTest("recording session A through a tap needs root (AF_PACKET)")
        run_dir = os.path.join(self.tmp.name, "replay_after_silence")
        a_dir, b_dir = os.path.join(run_dir, "a"), os.path.join(run_dir, "b")
        for d in (a_dir, b_dir):
            os.makedirs(d)
        up, down = os.path.join(run_dir, "up.csv"), os.path.join(run_dir, "down.csv")
        with open(up, "w") as f:  # session A drives the object to +8 deg, session B to -8 deg
            f.write("t_s,gamma_target_rad\n0,0\n1,0.1396\n")
        with open(down, "w") as f:
            f.write("t_s,gamma_target_rad\n0,0\n1,-0.1396\n")
        remote, port = self.start_remote(run_dir)
        cap = Capture(port, limit=4000)
        cap.start()
        local = None
        try:
            local, _ = self.start_local(a_dir, port, 8, up)
            local.wait(timeout=30)
            cap.stop = True
            cap.join(timeout=5)
            recording = [p for p in cap.payloads if len(p) >= 4 and p[:2] == b"TM" and p[3] in (TYPE_COMMAND, TYPE_HELLO)]
            self.assertGreater(len(of_type(recording, TYPE_COMMAND)), 500)
            local, _ = self.start_local(b_dir, port, 16, down)
            wait_for_line(os.path.join(b_dir, "local.log"), "with the remote is live", local)
            time.sleep(4)  # B in control for 4 s: the object on its way to -8 deg
            s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            local.send_signal(signal.SIGSTOP)
            frozen_at = time.monotonic()
            replayed = {"plain": 0, "higher_clock": 0, "hello": 0}
            cont_at = None
            i = 0
            while time.monotonic() - frozen_at < 4.0:
                if cont_at is None and time.monotonic() - frozen_at >= 1.5:
                    local.send_signal(signal.SIGCONT)
                    cont_at = time.monotonic_ns() / 1e9
                d = recording[i % len(recording)]
                if d[3] == TYPE_HELLO:
                    replayed["hello"] += 1
                elif i % 2:
                    d = with_send_time(d, struct.unpack("<q", d[20:28])[0] + 10**12)
                    replayed["higher_clock"] += 1
                else:
                    replayed["plain"] += 1
                s.sendto(d, ("127.0.0.1", port))
                i += 1
                time.sleep(max(0.0, frozen_at + i / 200 - time.monotonic()))
            local.wait(timeout=30)
        finally:
            cap.stop = True
            stop(local, remote)
        with open(os.path.join(run_dir, "remote_summary.json")) as f:
            rsum = json.load(f)
        p = rsum["packets"]
        by_reason = p["rejected_by_reason"]
        # A's data is sealed under keys the remote wiped when B was confirmed: it does not open,
        # whatever its send clock says; A's HELLO is older than B's.
        self.assertEqual(by_reason["unknown_session"], replayed["plain"] + replayed["higher_clock"])
        self.assertEqual(by_reason["handshake_replay"], replayed["hello"])
        self.assertEqual(p["sessions_adopted"], 2)  # A, then B; never A again
        self.assertEqual(p["handshake"]["hellos_accepted"], 2)
        rows = scenario.read_csv(os.path.join(run_dir, "remote.csv"))
        b_rows = [r for r in rows if r["t_s"] >= frozen_at - 3.0]
        self.assertTrue(all(r["gamma_l_rx_rad"] < 0.01 for r in b_rows), "a command of session A was accepted")
        b_local = scenario.read_csv(os.path.join(b_dir, "local.csv"))
        relinked = [r for r in b_local if r["t_s"] > cont_at and r["link_ok"] == 1]
        self.assertTrue(relinked, "B never linked again")
        self.assertLess(relinked[0]["t_s"] - cont_at, 1.0)
        resumed = [r for r in rows if r["t_s"] > cont_at and r["watchdog"] == 0]
        self.assertTrue(resumed and resumed[0]["t_s"] - cont_at < 1.0, "the remote did not take B's commands again")
        end = [r for r in rows if r["t_s"] > rows[-1]["t_s"] - 1.0]
        self.assertTrue(all(abs(r["gamma_r_rad"] + 0.1396) < math.radians(1.5) for r in end),
                        f"gamma_r does not follow B's command: {end[-1]['gamma_r_rad']}")
        print(f"\nreplay after silence: {sum(replayed.values())} datagrams of session A replayed "
              f"({replayed['higher_clock']} with a send clock 1000 s ahead), 0 accepted; B linked again "
              f"{relinked[0]['t_s'] - cont_at:.3f} s after SIGCONT")

    def withhold_and_inject(self, run_dir, remote_args, withhold_s, inject_after_s):
        """local -> relay -> remote. The relay withholds the live commands for withhold_s, the
        local is killed (kill -9), and inject_after_s later the withheld commands are sent to the
        remote from another address, at their own pace. Returns (withheld, feedback datagrams
        to the attacker, other datagrams to it, summary)."""
        os.makedirs(run_dir)
        rlog = open(os.path.join(run_dir, "remote.log"), "w")
        remote = subprocess.Popen([REMOTE, "--bind", "127.0.0.1:0", "--delay", "constant:delay=0.05", "--object",
                                   "ellipsoid_25x18", "--duration", "0", "--log-dir", run_dir,
                                   "--key-file", self.key_path, *remote_args], stdout=rlog, stderr=subprocess.STDOUT)
        port = listening_port(os.path.join(run_dir, "remote.log"), remote)
        relay = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        relay.bind(("127.0.0.1", 0))
        relay.settimeout(0.05)
        state = {"local": None, "withhold": False, "stop": False}
        withheld = []

        def forward():
            while not state["stop"]:
                try:
                    d, addr = relay.recvfrom(2048)
                except socket.timeout:
                    continue
                if addr[1] == port:  # the remote's feedback and handshake replies
                    if state["local"]:
                        relay.sendto(d, state["local"])
                    continue
                state["local"] = addr
                if state["withhold"] and len(d) >= 4 and d[3] == TYPE_COMMAND:
                    withheld.append(d)
                else:
                    relay.sendto(d, ("127.0.0.1", port))

        t = threading.Thread(target=forward, daemon=True)
        t.start()
        local = None
        try:
            local, _ = self.start_local(run_dir, relay.getsockname()[1], 60, self.profile)
            wait_for_line(os.path.join(run_dir, "local.log"), "with the remote is live", local)
            time.sleep(6)
            state["withhold"] = True
            time.sleep(withhold_s)
            local.kill()
            local.wait(timeout=10)
            state["stop"] = True
            t.join(timeout=5)
            time.sleep(inject_after_s)
            attacker = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            attacker.bind(("127.0.0.1", 0))
            attacker.settimeout(0.0)
            t0 = time.monotonic()
            for i, d in enumerate(withheld):
                attacker.sendto(d, ("127.0.0.1", port))
                time.sleep(max(0.0, t0 + i * 0.001 - time.monotonic()))
            time.sleep(1.0)
            feedback = other = 0
            while True:
                try:
                    d = attacker.recvfrom(2048)[0]
                    feedback += len(d) >= 4 and d[3] == TYPE_FEEDBACK
                    other += not (len(d) >= 4 and d[3] == TYPE_FEEDBACK)
                except BlockingIOError:
                    break
        finally:
            state["stop"] = True
            stop(local, remote)
        with open(os.path.join(run_dir, "remote_summary.json")) as f:
            return withheld, feedback, other, json.load(f)

    def test_commands_withheld_and_injected_later_are_refused_and_draw_no_feedback(self):
        """Issue #29's first attack, which is also a network fault: a route that holds packets back.
        As the issue ran it (3 s withheld, injected 20 s after the local was killed), the remote
        has wiped the silent session (3.6 s without an authentic datagram), so none opens:
        unknown_session, and at most a RETRY goes back, never feedback. Injected at once (1.5 s
        withheld), the session still lives and the delay bound (--tbar-l, 0.65 s) refuses every
        one as too_late; the same run with the bound off (--tbar-l 0, the code before it) takes
        them and sends feedback to the injector, which shows the test can fail."""
        results = {}

        def run(name, args, withhold_s, inject_after_s):
            results[name] = self.withhold_and_inject(os.path.join(self.tmp.name, "withheld_" + name), args,
                                                     withhold_s, inject_after_s)

        threads = [threading.Thread(target=run, args=("20s_later", [], 3.0, 20.0)),
                   threading.Thread(target=run, args=("bound", [], 1.5, 0.0)),
                   threading.Thread(target=run, args=("off", ["--tbar-l", "0"], 1.5, 0.0))]
        for th in threads:
            th.start()
        for th in threads:
            th.join()
        withheld, feedback, other, rsum = results["20s_later"]
        self.assertGreater(len(withheld), 2000, "the relay withheld too little to mean anything")
        by_reason = rsum["packets"]["rejected_by_reason"]
        self.assertEqual(by_reason["unknown_session"], len(withheld))
        self.assertEqual(rsum["packets"]["handshake"]["sessions_retired"], 1)
        self.assertEqual(feedback, 0, "feedback went to the injecting address")
        self.assertLessEqual(other, 3 / 0.25 + 1, "more RETRYs than the injector's own interval allows")
        b_withheld, b_feedback, _, b_sum = results["bound"]
        self.assertGreater(len(b_withheld), 1000)
        self.assertEqual(b_sum["packets"]["rejected_by_reason"]["too_late"], len(b_withheld))
        self.assertEqual(b_feedback, 0, "feedback went to the injecting address")
        off_withheld, off_feedback, _, off_sum = results["off"]
        self.assertEqual(off_sum["packets"]["rejected_by_reason"].get("too_late", 0), 0)
        self.assertGreater(off_feedback, 0, "the control run (bound off) did not take the injected commands")
        print(f"\nwithheld 3 s, injected 20 s later: {len(withheld)} commands, {by_reason['unknown_session']} refused "
              f"(the silent session was wiped), {feedback} feedback datagrams and {other} RETRYs to the injector; "
              f"withheld 1.5 s, injected at once: {len(b_withheld)} commands, "
              f"{b_sum['packets']['rejected_by_reason']['too_late']} refused too_late, {b_feedback} feedback to the "
              f"injector; with --tbar-l 0: {len(off_withheld)} injected, {off_feedback} feedback datagrams to the injector")

    def test_a_captured_datagram_carries_none_of_its_values(self):
        """Every field of every captured command and feedback is read as a double where the
        format puts it, and looked up among the angles and forces the stations logged. In clear
        (--insecure, the control) the datagrams hold them; sealed, none does."""
        if os.geteuid() != 0:
            self.skipTest("capturing datagrams needs root (AF_PACKET)")
        found = {}
        for mode, security in (("insecure", ["--insecure"]), ("sealed", None)):
            run_dir = os.path.join(self.tmp.name, "confidentiality_" + mode)
            os.makedirs(run_dir)
            remote, port = self.start_remote(run_dir, security=security)
            local = None
            try:
                local, local_port = self.start_local(run_dir, port, 8, self.profile, security=security)
                cap_up, cap_down = Capture(port, limit=500), Capture(local_port, limit=500)
                time.sleep(3)  # holding, moving
                cap_up.start()
                cap_down.start()
                local.wait(timeout=30)
                cap_up.stop = cap_down.stop = True
                cap_up.join(timeout=5)
                cap_down.join(timeout=5)
            finally:
                stop(local, remote)
            local_rows = scenario.read_csv(os.path.join(run_dir, "local.csv"))
            remote_rows = scenario.read_csv(os.path.join(run_dir, "remote.csv"))
            values = sorted({r[k] for r in local_rows for k in ("gamma_l_rad", "q_l_rad", "gamma_r_rx_rad")}
                            | {r[k] for r in remote_rows for k in ("gamma_r_rad", "fk_n", "dk_mm", "beta1_rad", "alpha_rad")})
            values = [v for v in values if abs(v) > 1e-6]
            for t, cap in ((TYPE_COMMAND, cap_up), (TYPE_FEEDBACK, cap_down)):
                data = of_type(cap.payloads, t)
                self.assertGreater(len(data), 200, mode)
                found[mode, t] = sum(any(holds_value(d[o:o + 8], values) for o in FIELD_OFFSETS[t]) or
                                     (t == TYPE_COMMAND and is_command_in_clear(d)) for d in data) / len(data)
        # The local CSV keeps every fifth tick, so a command's own values are rarely logged; in
        # clear it is recognised by its two angles instead (gamma^l = 0.4 q^l). Feedback always
        # carries a logged value (alpha).
        self.assertGreater(found["insecure", TYPE_FEEDBACK], 0.9, "the check itself finds nothing in clear")
        self.assertGreater(found["insecure", TYPE_COMMAND], 0.9, "the check itself finds nothing in clear")
        self.assertEqual(found["sealed", TYPE_COMMAND], 0.0)
        self.assertEqual(found["sealed", TYPE_FEEDBACK], 0.0)
        print(f"\nconfidentiality: logged values found in clear in {100 * found['insecure', TYPE_COMMAND]:.0f} % of "
              f"commands and {100 * found['insecure', TYPE_FEEDBACK]:.0f} % of feedback; sealed in "
              f"{100 * found['sealed', TYPE_COMMAND]:.0f} % and {100 * found['sealed', TYPE_FEEDBACK]:.0f} %")


class Floods(StationPair):
    """Floods saturate both cores, so ctest runs them apart from the real-time tests
    (integration_attacks_floods: RUN_SERIAL, label quiet)."""

    def test_flood_at_both_stations(self):
        run_dir = os.path.join(self.tmp.name, "flood")
        os.makedirs(run_dir)
        # With root the stations run --rt, as a robot station would: the flooder shares the 2 cores.
        remote, local, port, local_port = self.start_pair(run_dir, 16, "hold", rt=os.geteuid() == 0)
        try:
            time.sleep(5)  # grasp acquired, steady state
            rss_before = (rss_kb(remote.pid), rss_kb(local.pid))
            s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            junk = [bytes(random.getrandbits(8) for _ in range(random.randrange(1, 200))) for _ in range(256)]
            sent = 0
            start = time.monotonic()
            tick = 0
            while time.monotonic() - start < 5.0:  # 20 per ms to each station = 20,000/s each
                for i in range(20):
                    d = junk[(sent + i) % 256]
                    s.sendto(d, ("127.0.0.1", port))
                    s.sendto(d, ("127.0.0.1", local_port))
                sent += 20
                tick += 1
                wait = start + tick * 0.001 - time.monotonic()
                if wait > 0:
                    time.sleep(wait)
            rate = sent / (time.monotonic() - start)
            time.sleep(1)
            rss_after = (rss_kb(remote.pid), rss_kb(local.pid))
            local.wait(timeout=40)
        finally:
            stop(local, remote)
        # The flooder's own rate depends on the machine (about 20,000/s each on an idle 2-core VM,
        # half that beside a build): it is reported, never asserted. What must hold at any rate is
        # below: every datagram counted, the loops on time, no memory growth.
        print(f"\nflood: {rate:.0f} datagrams/s to each station for 5 s")
        lsum, rsum = scenario.summaries(run_dir)
        self.assertEqual(rsum["packets"]["command_rejected"], sent, "remote: not every datagram counted")
        self.assertEqual(lsum["packets"]["feedback_rejected"], sent, "local: not every datagram counted")
        # Lateness is a speed figure (benchmarks measure it; here it is only printed): on a loaded
        # 2-core VM its p99 passes 1 ms now and then with or without a flood. What the flood must
        # not do is starve the loops: the link never drops and the hold goes on.
        self.assertEqual(lsum["link_lost_events"], 0, "local: the link dropped under flood")
        self.assertEqual(rsum["watchdog_events"], 0, "remote: commands stopped arriving under flood")
        for before, after, name in zip(rss_before, rss_after, ("remote", "local")):
            self.assertLess(after - before, 1024, f"{name} RSS grew {after - before} kB under flood")
        self.assertFalse(rsum["grasp"]["object_dropped"])
        print(f"\nflood: {sent} datagrams to each station at {rate:.0f}/s; lateness p99 local "
              f"{lsum['loop']['lateness_p99_us']} us, remote {rsum['loop']['lateness_p99_us']} us; RSS growth "
              f"remote {rss_after[0] - rss_before[0]} kB, local {rss_after[1] - rss_before[1]} kB")

    def test_flood_of_well_formed_forgeries_at_the_highest_rate_two_senders_reach(self):
        """Datagrams that pass every frame check and fail only the MAC (the costliest to reject),
        from two sender processes as fast as they go: both loops keep their rate, SIGINT is
        honoured within 1 s, the object is held."""
        if os.geteuid() != 0:
            self.skipTest("the stations run with --rt (SCHED_FIFO) here so that the two flooders, which "
                          "share the 2 cores, do not starve them; that needs root")
        run_dir = os.path.join(self.tmp.name, "forged_flood")
        os.makedirs(run_dir)
        remote, port = self.start_remote(run_dir, rt=True)
        cap_up = Capture(port, limit=100)
        cap_up.start()
        local, local_port = self.start_local(run_dir, port, 60, "hold", rt=True)
        cap_down = Capture(local_port, limit=100)
        cap_down.start()
        stop_at = multiprocessing.Value("d", 0.0)
        counts = [multiprocessing.Value("q", 0) for _ in range(2)]
        try:
            time.sleep(5)  # grasp acquired, steady state
            cap_up.join(timeout=5)
            cap_down.join(timeout=5)
            # Forgeries that carry the live session id (from the captured traffic) fail only at
            # the tag, after a full Poly1305 check: the costliest datagram to reject.
            live = (of_type(cap_up.payloads, TYPE_COMMAND)[-1], of_type(cap_down.payloads, TYPE_FEEDBACK)[-1])
            stop_at.value = time.monotonic() + 6.0
            senders = [multiprocessing.Process(target=forge_flood, args=(port, local_port, live, i, stop_at, counts[i]))
                       for i in range(2)]
            for p in senders:
                p.start()
            time.sleep(4.0)
            t_int = time.monotonic()
            remote.send_signal(signal.SIGINT)
            local.send_signal(signal.SIGINT)
            local.wait(timeout=10)
            t_local = time.monotonic() - t_int
            remote.wait(timeout=10)
            t_remote = time.monotonic() - t_int
            flood_s = time.monotonic() - (stop_at.value - 6.0)
            for p in senders:
                p.join(timeout=10)
        finally:
            cap_up.stop = cap_down.stop = True
            stop(local, remote)
        sent = sum(c.value for c in counts)
        rate = sent / 2 / flood_s  # to each station
        lsum, rsum = scenario.summaries(run_dir)
        self.assertLess(t_local, 1.0, "local station did not honour SIGINT within 1 s under flood")
        self.assertLess(t_remote, 1.0, "remote station did not honour SIGINT within 1 s under flood")
        # Lateness is a speed figure (benchmarks measure it; here it is only printed): on a loaded
        # 2-core VM its p99 passes 1 ms now and then with or without a flood. What the flood must
        # not do is starve the loops: the link never drops and the hold goes on.
        self.assertEqual(lsum["link_lost_events"], 0, "local: the link dropped under flood")
        self.assertEqual(rsum["watchdog_events"], 0, "remote: commands stopped arriving under flood")
        self.assertGreater(rsum["packets"]["rejected_by_reason"]["bad_mac"], 0)
        self.assertGreater(lsum["packets"]["rejected_by_reason"]["bad_mac"], 0)
        self.assertFalse(rsum["grasp"]["object_dropped"])
        print(f"\nforged flood: {rate:.0f} datagrams/s to each station from 2 senders for {flood_s:.1f} s; "
              f"checked and rejected (bad MAC) remote {rsum['packets']['rejected_by_reason']['bad_mac']}, local "
              f"{lsum['packets']['rejected_by_reason']['bad_mac']}; lateness p99 local {lsum['loop']['lateness_p99_us']} us, "
              f"remote {rsum['loop']['lateness_p99_us']} us; SIGINT to exit: local {t_local:.2f} s, remote {t_remote:.2f} s; "
              f"ticks that hit the receive budget: local {lsum['packets']['receive_capped']}, "
              f"remote {rsum['packets']['receive_capped']} (the budget itself is unit-tested: Link.AFlood...)")


# Where the doubles sit: command gamma_l, q_l; feedback gamma_r, f_k, beta1, beta2, alpha, d_k.
FIELD_OFFSETS = {TYPE_COMMAND: (28, 36), TYPE_FEEDBACK: (28, 40, 48, 56, 64, 72)}


def is_command_in_clear(d):
    """The two doubles of a command in clear are gamma^l and q^l with gamma^l = 0.4 q^l (both
    exactly 0 at rest; 16 zero bytes from a cipher have probability 2^-128)."""
    gamma, q = struct.unpack("<dd", d[28:44])
    if gamma == 0.0 and q == 0.0:
        return True
    return math.isfinite(q) and math.isfinite(gamma) and abs(q) > 1e-9 and abs(gamma - 0.4 * q) <= 1e-9 * abs(q)


def holds_value(window, values):
    """True when the 8 bytes, read as a little-endian double, are one of the logged values
    (to the 9 digits the CSVs keep)."""
    x = struct.unpack("<d", window)[0]
    if not math.isfinite(x) or abs(x) <= 1e-6:
        return False
    k = bisect.bisect_left(values, x - 1e-8 * abs(x))
    return k < len(values) and abs(values[k] - x) <= 1e-8 * abs(x)


def forge_flood(remote_port, local_port, live, seed, stop_at, count):
    """Sends genuine-looking command and feedback datagrams of the live session (captured ones
    with fresh sequence numbers and a corrupted tag) until stop_at."""
    rnd = random.Random(seed)
    command, feedback = live
    cmds = [flipped(command[:12] + struct.pack("<Q", 10**12 + i) + command[20:], len(command) - 1 - rnd.randrange(16))
            for i in range(64)]
    fbs = [flipped(feedback[:12] + struct.pack("<Q", 10**12 + i) + feedback[20:], len(feedback) - 1 - rnd.randrange(16))
           for i in range(64)]
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.setblocking(False)
    n = 0
    while time.monotonic() < stop_at.value:
        for i in range(64):
            try:
                s.sendto(cmds[i], ("127.0.0.1", remote_port))
                s.sendto(fbs[i], ("127.0.0.1", local_port))
            except BlockingIOError:
                pass
        n += 128
    count.value = n


if __name__ == "__main__":
    testmain.main()
