#!/usr/bin/python3
"""The Python client's initiator state machine (docs/PROTOCOL.md 5.1) on an injected clock,
against a responder played here with the client's own wire functions over a localhost socket:
the HELLO retry and the two answerable HELLOs, WELCOMEs and RETRYs that answer nothing, the
RETRY re-key and its rate (with the RETRY's cookie echoed), a COOKIE answered at once, the
silence re-key, the re-key after rekey_after_s (the old session still opens feedback), and
the feedback's session and replay checks.
Exit 77 when python3-nacl is missing."""
import os
import socket
import struct
import sys
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "clients", "python"))
try:
    from telemanip_client import OperatorClient, wire
except ImportError as e:
    print(f"SKIP: {e} (python3-nacl)")
    sys.exit(77)

S = 1_000_000_000  # ns


class FakeClock:
    def __init__(self):
        self.now = 5 * S

    def __call__(self):
        return self.now


class Responder:
    """The remote's side of section 5.2, as far as these tests need it."""

    def __init__(self, psk):
        self.psk, self.hs = psk, wire.handshake_key(psk)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(1.0)
        self.address = self.sock.getsockname()
        self.sequence = 0

    def receive(self, expect_type):
        d, peer = self.sock.recvfrom(512)
        assert d[3] == expect_type, d[3]
        return d, peer

    def nothing_waiting(self):
        self.sock.setblocking(False)
        try:
            self.sock.recvfrom(512)
            return False
        except BlockingIOError:
            return True
        finally:
            self.sock.settimeout(1.0)

    def welcome(self, hello, continues=0):
        secret = os.urandom(32)
        w = wire.build_welcome(self.hs, os.urandom(16), wire.public_key(secret), hello, continues)
        keys = wire.derive_session(self.psk, secret, hello[20:52], hello, w)
        return w, keys

    def feedback(self, keys, sequence, gamma_r=0.25):
        payload = struct.pack("<dBBH5dQqqd", gamma_r, 0, 3, 0, 5.0, 0.1, 0.1, 0.38, 40.0, 0, 0, 0, 0.0)
        return wire.seal(keys.responder_to_initiator, wire.header(wire.TYPE_FEEDBACK, keys.session_id, sequence, 1),
                         payload)


class ClientStates(unittest.TestCase):
    def setUp(self):
        self.psk = os.urandom(32)
        self.remote = Responder(self.psk)
        self.clock = FakeClock()
        self.client = OperatorClient(self.remote.address, self.psk, hello_retry_s=1.8, rekey_after_silence_s=3.6,
                                     retry_interval_s=0.25, rekey_after_s=10.0, bind=("127.0.0.1", 0), clock_ns=self.clock,
                                     wall_clock_ns=lambda: 1_800_000_000 * S)
        self.client_address = self.client.sock.getsockname()
        self.addCleanup(self.client.close)
        self.addCleanup(self.remote.sock.close)

    def deliver(self, d):
        self.remote.sock.sendto(d, self.client_address)
        for _ in range(200):  # the datagram is on loopback: wait for it to be readable, not for time
            self.client.sock.setblocking(True)
            self.client.sock.settimeout(1.0)
            try:
                data = self.client.sock.recv(512, socket.MSG_PEEK)
            finally:
                self.client.sock.setblocking(False)
            if data:
                break
        return self.client.poll()

    def establish(self):
        """The client's first HELLO answered with a COOKIE, the second with a WELCOME: the live
        session's keys."""
        self.client.poll()
        first, _ = self.remote.receive(wire.TYPE_HELLO)
        self.assertEqual(first[132:148], bytes(16))  # no cookie yet
        self.deliver(wire.build_cookie(self.remote.hs, first, b"C" * 16))
        hello, _ = self.remote.receive(wire.TYPE_HELLO)  # at once, on the same poll
        self.assertEqual(hello[132:148], b"C" * 16)
        self.assertEqual(hello[68:100], wire.identity("local"))
        self.assertEqual(hello[100:132], wire.identity("remote"))
        welcome, keys = self.remote.welcome(hello)
        self.deliver(welcome)
        return keys

    def test_a_cookie_answers_only_the_newest_hello_once(self):
        self.client.poll()
        first, _ = self.remote.receive(wire.TYPE_HELLO)
        cookie = wire.build_cookie(self.remote.hs, first, b"C" * 16)
        self.deliver(cookie)
        self.remote.receive(wire.TYPE_HELLO)
        self.deliver(cookie)  # replayed: it answers nothing outstanding now
        self.assertTrue(self.remote.nothing_waiting())
        self.assertEqual(self.client.counters["cookies_accepted"], 1)
        self.assertEqual(self.client.counters["rejected_handshake_replay"], 1)

    def test_a_re_key_after_its_time_keeps_the_old_session_for_feedback_in_flight(self):
        keys = self.establish()
        for seq in range(1, 10):  # feedback every second: no silence re-key
            self.clock.now += S
            self.assertIsNotNone(self.deliver(self.remote.feedback(keys, seq)))
        self.clock.now += int(0.9 * S)
        self.client.poll()
        self.assertTrue(self.remote.nothing_waiting())
        self.clock.now += int(0.1 * S)  # 10 s: due
        self.client.poll()
        hello, _ = self.remote.receive(wire.TYPE_HELLO)
        self.assertEqual(struct.unpack_from("<Q", hello, 60)[0], keys.session_id)  # it names what it re-keys
        welcome, keys2 = self.remote.welcome(hello, continues=keys.session_id)
        self.deliver(welcome)
        self.assertEqual(self.client.keys, keys2)
        self.assertEqual(self.client.counters["rekeys"], 1)
        self.assertIsNotNone(self.deliver(self.remote.feedback(keys, 10)))  # sent before the remote saw it
        self.assertIsNotNone(self.deliver(self.remote.feedback(keys2, 11)))
        self.assertIsNone(self.deliver(self.remote.feedback(keys, 12)))  # the stream moved on: stale
        self.assertTrue(self.client.send(0.1))
        cmd, _ = self.remote.receive(wire.TYPE_COMMAND)
        self.assertEqual(struct.unpack_from("<Q", cmd, 4)[0], keys2.session_id)
        self.clock.now += int(15.1 * S)  # no re-key answered for 1.5 x 10 s: the session ends
        self.assertFalse(self.client.send(0.1))

    def test_an_unanswered_hello_is_resent_after_the_retry_time_and_both_stay_answerable(self):
        self.client.poll()
        first, _ = self.remote.receive(wire.TYPE_HELLO)
        self.clock.now += int(1.7 * S)
        self.client.poll()
        self.assertTrue(self.remote.nothing_waiting())  # not before hello_retry
        self.clock.now += int(0.2 * S)
        self.client.poll()
        second, _ = self.remote.receive(wire.TYPE_HELLO)
        self.assertGreater(struct.unpack_from("<q", second, 52)[0], struct.unpack_from("<q", first, 52)[0])
        welcome, keys = self.remote.welcome(first)  # the older one is answered
        self.deliver(welcome)
        self.assertTrue(self.client.live)
        self.assertEqual(self.client.keys, keys)

    def test_a_welcome_or_retry_that_answers_nothing_is_rejected_and_changes_nothing(self):
        self.client.poll()
        hello, _ = self.remote.receive(wire.TYPE_HELLO)
        forged = bytearray(self.remote.welcome(hello)[0])
        forged[30] ^= 1
        self.deliver(bytes(forged))
        other_hello = wire.build_hello(self.remote.hs, bytes(16), wire.public_key(os.urandom(32)), 1)
        stranger = self.remote.welcome(other_hello)[0]  # authentic, but for a HELLO never sent
        self.deliver(stranger)
        self.deliver(wire.build_retry(self.remote.hs, 1234, bytes(16)))
        self.assertFalse(self.client.live)
        self.assertEqual(self.client.counters["rejected_bad_mac"], 1)
        self.assertEqual(self.client.counters["rejected_handshake_replay"], 2)

    def test_a_retry_for_the_live_session_re_keys_at_once_within_its_rate(self):
        keys = self.establish()
        self.clock.now += int(0.1 * S)  # 0.1 s after the HELLO: inside retry_interval
        self.deliver(wire.build_retry(self.remote.hs, keys.session_id, b"R" * 16))
        self.assertTrue(self.remote.nothing_waiting())
        self.clock.now += int(0.2 * S)
        self.client.poll()
        again, _ = self.remote.receive(wire.TYPE_HELLO)
        self.assertEqual(again[132:148], b"R" * 16)  # the RETRY's cookie: no COOKIE round
        welcome2, keys2 = self.remote.welcome(again)
        self.deliver(welcome2)
        self.assertEqual(self.client.keys, keys2)
        self.assertEqual(self.client.counters["retries_accepted"], 1)

    def test_silence_re_keys_and_feedback_is_checked_for_session_and_replay(self):
        keys = self.establish()
        self.assertIsNotNone(self.deliver(self.remote.feedback(keys, 7)))
        self.assertIsNone(self.deliver(self.remote.feedback(keys, 7)))  # the same sequence again
        other = wire.SessionKeys(keys.initiator_to_responder, keys.responder_to_initiator, keys.session_id + 1)
        self.assertIsNone(self.deliver(self.remote.feedback(other, 8)))
        self.assertEqual(self.client.counters["rejected_replay"], 1)
        self.assertEqual(self.client.counters["rejected_unknown_session"], 1)
        self.assertTrue(self.client.link_ok())
        self.clock.now += int(1.1 * S)
        self.assertFalse(self.client.link_ok())  # link_timeout 1 s
        self.clock.now += int(2.4 * S)
        self.client.poll()
        self.assertTrue(self.remote.nothing_waiting())  # 3.5 s of silence: not yet
        self.clock.now += int(0.2 * S)
        self.client.poll()
        self.remote.receive(wire.TYPE_HELLO)  # 3.7 s: the re-key
        self.assertTrue(self.client.send(0.1))  # the old session still carries commands meanwhile
        cmd, _ = self.remote.receive(wire.TYPE_COMMAND)
        self.assertEqual(struct.unpack_from("<Q", cmd, 4)[0], keys.session_id)


if __name__ == "__main__":
    unittest.main(verbosity=2)
