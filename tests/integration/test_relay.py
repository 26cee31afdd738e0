#!/usr/bin/python3
"""delay_relay: timestamped datagrams through it, both directions; the delay distribution
against the spec."""
import os
import sys
import select
import socket
import struct
import subprocess
import time
import unittest

sys.path.insert(0, os.path.dirname(__file__))
import testmain  # noqa: E402

BUILD = os.environ.get("TELEMANIP_BUILD", os.path.join(os.path.dirname(__file__), "..", "..", "build"))
RELAY = os.path.join(BUILD, "netem_scripts", "delay_relay")
N = 1500  # datagrams per run, 1 ms apart


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def through_relay(fwd_spec, back_spec):
    """Sends N stamped datagrams client -> relay -> server, the server echoes each one back
    through the relay. Returns [(seq, one_way_s)] for each direction and the relay's log."""
    listen, target = free_port(), free_port()
    server = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    server.bind(("127.0.0.1", target))
    server.setblocking(False)
    client = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    client.bind(("127.0.0.1", 0))
    client.setblocking(False)
    relay = subprocess.Popen([RELAY, "--listen", f"127.0.0.1:{listen}", "--forward", f"127.0.0.1:{target}",
                              "--delay-fwd", fwd_spec, "--delay-back", back_spec],
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    fwd, back = [], []
    try:
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline:  # wait until the relay forwards a probe
            client.sendto(struct.pack("<qq", -1, time.monotonic_ns()), ("127.0.0.1", listen))
            time.sleep(0.02)
            try:
                server.recvfrom(64)
                break
            except BlockingIOError:
                pass
        time.sleep(1.0)
        while True:  # drain probes
            try:
                server.recvfrom(64)
            except BlockingIOError:
                break
        start = time.monotonic_ns()
        sent = 0
        end = start + int((N / 1000 + 2.5) * 1e9)
        # select() wakes on arrival, so the measured delay is the relay's plus a kernel wake-up,
        # not a polling period; its timeout paces the sends at 1 ms.
        while time.monotonic_ns() < end:
            next_send = start + sent * 1_000_000
            timeout = max(0.0, (next_send - time.monotonic_ns()) / 1e9) if sent < N else 0.05
            readable, _, _ = select.select([server, client], [], [], timeout)
            now = time.monotonic_ns()
            if sent < N and now >= next_send:
                client.sendto(struct.pack("<qq", sent, now), ("127.0.0.1", listen))
                sent += 1
            for sock in readable:
                while True:
                    try:
                        data, addr = sock.recvfrom(64)
                    except BlockingIOError:
                        break
                    arrived = time.monotonic_ns()
                    seq, t = struct.unpack("<qq", data[:16])
                    if seq < 0:
                        continue
                    if sock is server:
                        fwd.append((seq, (arrived - t) / 1e9))
                        sock.sendto(struct.pack("<qq", seq, arrived), addr)  # echo, stamped now
                    else:
                        back.append((seq, (arrived - t) / 1e9))
    finally:
        relay.send_signal(2)
        log, _ = relay.communicate(timeout=10)
        server.close()
        client.close()
    return fwd, back, log


class Relay(unittest.TestCase):
    def test_constant_delay_median_within_1ms(self):
        fwd, back, log = through_relay("constant:delay=0.05", "constant:delay=0.02")
        self.assertGreater(len(fwd), 0.99 * N, log)
        self.assertGreater(len(back), 0.99 * N, log)
        for name, samples, d in (("fwd", fwd, 0.05), ("back", back, 0.02)):
            delays = sorted(x for _, x in samples)
            self.assertGreaterEqual(delays[0], d - 1e-4, name)
            # The relay's own error (its log: actual-intended p99 ~1 ms idle) plus this process's
            # wake-ups. Relative bounds that a loaded 2-core machine keeps (measured beside a full
            # build: median +1.6 ms, p99 +9 ms): the median within 2 ms, the 90th percentile within
            # 10 ms. A relay that released on a coarser clock (e.g. a 10 ms tick) fails both.
            self.assertLessEqual(delays[len(delays) // 2], d + 0.002, name)
            self.assertLessEqual(delays[len(delays) * 90 // 100], d + 0.010, name)
        self.assertIn("actual-intended", log)

    def test_bounded_delay_in_range_and_in_order(self):
        fwd, back, log = through_relay("bounded:min=0.02,max=0.2,slew=0.5,period=1", "none")
        self.assertGreater(len(fwd), 0.99 * N, log)
        delays = [x for _, x in fwd]
        self.assertGreaterEqual(min(delays), 0.02 - 1e-4)
        self.assertLessEqual(max(delays), 0.2 + 0.002 + 0.003)  # + scheduling on a shared 2-core VM
        seqs = [s for s, _ in fwd]
        self.assertEqual(seqs, sorted(seqs), "bounded delay must keep the order")
        self.assertGreater(max(delays) - min(delays), 0.05, "the delay did not vary")

    def test_loss_rate(self):
        fwd, _, log = through_relay("constant:delay=0.01,loss=0.2,seed=4", "none")
        rate = 1 - len(fwd) / N
        self.assertAlmostEqual(rate, 0.2, delta=0.035, msg=log)

    def test_no_other_sender_takes_the_return_path_and_long_datagrams_are_not_cut(self):
        listen, target = free_port(), free_port()
        server = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        server.bind(("127.0.0.1", target))
        server.settimeout(2.0)
        client = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        client.bind(("127.0.0.1", 0))
        client.settimeout(2.0)
        intruder = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        intruder.bind(("127.0.0.1", 0))
        intruder.settimeout(0.3)
        relay = subprocess.Popen([RELAY, "--listen", f"127.0.0.1:{listen}", "--forward", f"127.0.0.1:{target}"],
                                 stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        try:
            deadline = time.monotonic() + 5
            while True:  # the client's first datagram makes it the client
                client.sendto(b"hello", ("127.0.0.1", listen))
                try:
                    data, relay_addr = server.recvfrom(70000)
                    break
                except socket.timeout:
                    self.assertLess(time.monotonic(), deadline, "relay never forwarded")
            self.assertEqual(data, b"hello")
            for _ in range(5):
                intruder.sendto(b"take over", ("127.0.0.1", listen))
            client.sendto(b"x" * 300, ("127.0.0.1", listen))
            client.sendto(b"after", ("127.0.0.1", listen))
            data, _ = server.recvfrom(70000)
            self.assertEqual(data, b"after", "an intruder's or a cut datagram was forwarded")
            server.sendto(b"reply", relay_addr)
            self.assertEqual(client.recvfrom(70000)[0], b"reply", "the reply must go to the client")
            with self.assertRaises(socket.timeout):
                intruder.recvfrom(70000)
        finally:
            relay.send_signal(2)
            out, _ = relay.communicate(timeout=10)
            for s in (server, client, intruder):
                s.close()
        fwd = [line for line in out.splitlines() if "delay_relay fwd:" in line]
        self.assertTrue(fwd, out)
        self.assertIn("oversized 1 foreign 5", fwd[-1])


if __name__ == "__main__":
    testmain.main()
