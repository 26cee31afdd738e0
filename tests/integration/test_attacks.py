#!/usr/bin/python3
"""Bad input and attacks against the real binaries on localhost: spoofed, replayed, truncated,
oversized, random, wrong-version and NaN datagrams are all rejected and counted by reason while
the run tracks and holds the object as well as without them; a flood of 20,000 garbage
datagrams per second for 5 s at each station leaves the loops on time, every datagram counted,
and the memory flat."""
import hashlib
import hmac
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
from test_stations import LOCAL, REMOTE, free_udp_port, stop, wait_for_line  # noqa: E402
import testmain  # noqa: E402


def mac(key, body):
    return hmac.new(key, body, hashlib.sha512).digest()[:32]


def command(key, session, seq, send_ns, gamma=0.0, q=0.0, version=1):
    body = bytes([0x54, 0x4D, version, 1]) + struct.pack("<QQq", session, seq, send_ns) + struct.pack("<dd", gamma, q)
    return body + mac(key, body)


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


class Attacks(unittest.TestCase):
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

    def start_pair(self, run_dir, duration_s, operator, rt=False):
        port = free_udp_port()
        rlog = open(os.path.join(run_dir, "remote.log"), "w")
        remote = subprocess.Popen([REMOTE, "--key-file", self.key_path, "--bind", f"127.0.0.1:{port}",
                                   "--delay", "constant:delay=0.05", "--object", "ellipsoid_25x18", "--duration", "0",
                                   "--log-dir", run_dir] + (["--rt"] if rt else []), stdout=rlog, stderr=subprocess.STDOUT)
        wait_for_line(os.path.join(run_dir, "remote.log"), "listening on", remote)
        llog = open(os.path.join(run_dir, "local.log"), "w")
        local = subprocess.Popen([LOCAL, "--key-file", self.key_path, "--remote", f"127.0.0.1:{port}", "--delay",
                                  "constant:delay=0.05", "--operator", operator, "--duration", str(duration_s),
                                  "--log-dir", run_dir] + (["--rt"] if rt else []), stdout=llog, stderr=subprocess.STDOUT)
        wait_for_line(os.path.join(run_dir, "local.log"), "bind port", local)
        local_port = int(re.search(r"bind port (\d+)", open(os.path.join(run_dir, "local.log")).read()).group(1))
        return remote, local, port, local_port

    def test_attack_mix_is_rejected_by_reason_and_the_run_still_tracks(self):
        if os.geteuid() != 0:
            self.skipTest("capturing datagrams to replay needs root (AF_PACKET)")
        run_dir = os.path.join(self.tmp.name, "mix")
        os.makedirs(run_dir)
        remote, local, port, _ = self.start_pair(run_dir, scenario.DURATION_S, self.profile)
        cap = Capture(port)
        cap.start()
        sent = {"bad_mac": 0, "replay": 0, "truncated": 0, "oversized": 0, "bad_magic": 0, "bad_version": 0,
                "non_finite": 0, "stale_session": 0}
        rng = random.Random(5)
        other_key = bytes(32)
        try:
            s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            cap.join(timeout=10)
            self.assertGreater(len(cap.payloads), 50, "captured nothing to replay")
            deadline = time.monotonic() + scenario.DURATION_S - 4
            while time.monotonic() < deadline:
                now = time.monotonic_ns()
                burst = [
                    ("bad_mac", command(other_key, 99, rng.randrange(1, 2**60), now, gamma=1.0)),   # spoofed
                    ("replay", rng.choice(cap.payloads)),                                             # captured, replayed
                    ("truncated", rng.choice(cap.payloads)[:rng.randrange(1, 75)]),
                    ("oversized", bytes(rng.randrange(257, 1400))),
                    ("bad_magic", bytes(rng.getrandbits(8) for _ in range(76)).replace(b"TM", b"XX")),
                    ("bad_version", command(self.key, 7, 1, now, version=9)),
                    ("non_finite", command(self.key, 7, 1, now, gamma=float("nan"))),
                    ("stale_session", command(self.key, rng.randrange(2, 2**60), 1, 1000)),           # an "old capture"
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
        for reason in ("bad_mac", "truncated", "oversized", "bad_version", "non_finite", "stale_session"):
            self.assertEqual(by_reason[reason], sent[reason], reason)
        # A random 76-byte datagram is bad magic (or, rarely, something earlier in the checks).
        self.assertEqual(by_reason["bad_magic"], sent["bad_magic"])
        # Every replayed capture is rejected: older than the newest (stale) or the same (duplicate).
        self.assertEqual(by_reason["replay"], sent["replay"])
        self.assertEqual(rsum["packets"]["command_duplicate"] + rsum["packets"]["command_stale"], sent["replay"])
        self.assertEqual(rsum["packets"]["sessions_adopted"], 1)
        self.assertEqual(rsum["packets"]["command_rejected"], sum(sent.values()))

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
        self.assertGreater(rate, 19_000, "the flooder itself fell short of 20,000 datagrams/s")
        _, _, lsum, rsum = scenario.load(run_dir)
        self.assertEqual(rsum["packets"]["command_rejected"], sent, "remote: not every datagram counted")
        self.assertEqual(lsum["packets"]["feedback_rejected"], sent, "local: not every datagram counted")
        for name, summary in (("local", lsum), ("remote", rsum)):
            self.assertLess(summary["loop"]["lateness_p99_us"], 1000, f"{name} loop late under flood")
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
        remote, local, port, local_port = self.start_pair(run_dir, 60, "hold", rt=True)
        stop_at = multiprocessing.Value("d", 0.0)
        counts = [multiprocessing.Value("q", 0) for _ in range(2)]
        try:
            time.sleep(5)  # grasp acquired, steady state
            stop_at.value = time.monotonic() + 6.0
            senders = [multiprocessing.Process(target=forge_flood, args=(port, local_port, i, stop_at, counts[i]))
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
            stop(local, remote)
        sent = sum(c.value for c in counts)
        rate = sent / 2 / flood_s  # to each station
        _, _, lsum, rsum = scenario.load(run_dir)
        self.assertLess(t_local, 1.0, "local station did not honour SIGINT within 1 s under flood")
        self.assertLess(t_remote, 1.0, "remote station did not honour SIGINT within 1 s under flood")
        for name, summary in (("local", lsum), ("remote", rsum)):
            self.assertLess(summary["loop"]["lateness_p99_us"], 1000, f"{name} loop late under flood")
        self.assertGreater(rsum["packets"]["rejected_by_reason"]["bad_mac"], 0)
        self.assertGreater(lsum["packets"]["rejected_by_reason"]["bad_mac"], 0)
        self.assertFalse(rsum["grasp"]["object_dropped"])
        print(f"\nforged flood: {rate:.0f} datagrams/s to each station from 2 senders for {flood_s:.1f} s; "
              f"checked and rejected (bad MAC) remote {rsum['packets']['rejected_by_reason']['bad_mac']}, local "
              f"{lsum['packets']['rejected_by_reason']['bad_mac']}; lateness p99 local {lsum['loop']['lateness_p99_us']} us, "
              f"remote {rsum['loop']['lateness_p99_us']} us; SIGINT to exit: local {t_local:.2f} s, remote {t_remote:.2f} s; "
              f"ticks that hit the receive budget: local {lsum['packets']['receive_capped']}, "
              f"remote {rsum['packets']['receive_capped']} (the budget itself is unit-tested: Link.AFlood...)")


def forge_flood(remote_port, local_port, seed, stop_at, count):
    """Sends well-formed command and feedback datagrams with a wrong MAC until stop_at."""
    wrong_key = bytes([seed + 1]) * 32
    rnd = random.Random(seed)
    cmds = [command(wrong_key, rnd.getrandbits(64), i + 1, 10**9 + i) for i in range(64)]
    fbs = []
    for i in range(64):
        body = bytes([0x54, 0x4D, 1, 2]) + struct.pack("<QQq", rnd.getrandbits(64), i + 1, 10**9 + i) + bytes(76)
        fbs.append(body + mac(wrong_key, body))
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
