"""An operator station in Python: the initiator of docs/PROTOCOL.md section 5.1 over one UDP
socket. It handshakes, re-keys on RETRY and on silence, seals commands and keeps the newest
authentic feedback (sample and hold). Single-threaded: call poll() often (every tick), send()
when you have a command. Times: time.monotonic_ns for the link, time.time_ns for HELLOs."""
import collections
import os
import socket
import struct
import time

from . import wire


class OperatorClient:
    def __init__(self, remote, psk=None, *, hello_retry_s=1.8, rekey_after_silence_s=3.6, retry_interval_s=0.25,
                 link_timeout_s=1.0, bind=("0.0.0.0", 0), clock_ns=time.monotonic_ns, wall_clock_ns=time.time_ns,
                 random_bytes=os.urandom):
        """remote: (host, port). psk: the 32-byte key (wire.read_key_file), or None for a
        remote started with --insecure. hello_retry_s: T^l + T^r bounds + 0.5 s (section 5.1)."""
        self.remote = remote
        self.psk = psk
        self.hs_key = wire.handshake_key(psk) if psk is not None else None
        self.hello_retry_ns = int(hello_retry_s * 1e9)
        self.rekey_after_silence_ns = int(rekey_after_silence_s * 1e9)
        self.retry_interval_ns = int(retry_interval_s * 1e9)
        self.link_timeout_ns = int(link_timeout_s * 1e9)
        self.clock_ns, self.wall_clock_ns, self.random = clock_ns, wall_clock_ns, random_bytes
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(bind)
        self.sock.setblocking(False)
        self.keys = None  # the live session (wire.SessionKeys)
        self.insecure_id = struct.unpack("<Q", random_bytes(8))[0] or 1
        self.outstanding = collections.deque(maxlen=2)  # (secret, hello bytes, hello hash), newest last
        self.last_hello_ns = None
        self.last_hello_timestamp_ns = 0
        self.last_authentic_ns = None
        self.retry_requested = False
        self.sequence = 0  # one counter for the process: never reused under any key
        self.last_send_ns = None  # the newest command's send time (its header's)
        self.stream_session = 0
        self.newest_sequence = 0
        self.feedback = None  # the newest accepted wire.Feedback
        self.feedback_receive_ns = None
        self.counters = collections.Counter()

    # The link -----------------------------------------------------------------------------
    @property
    def secure(self):
        return self.psk is not None

    @property
    def live(self):
        return not self.secure or self.keys is not None

    def link_ok(self):
        """Authentic feedback within link_timeout_s."""
        now = self.clock_ns()
        return self.feedback_receive_ns is not None and now - self.feedback_receive_ns <= self.link_timeout_ns

    def poll(self):
        """Reads every waiting datagram, then sends a HELLO if one is due. Returns the newest
        feedback accepted by this call, or None."""
        fresh = None
        while True:
            try:
                d, _ = self.sock.recvfrom(wire.MAX_DATAGRAM + 1)
            except BlockingIOError:
                break
            self.counters["datagrams"] += 1
            try:
                fb = self._on_datagram(d)
            except wire.Rejected as r:
                self.counters["rejected_" + r.reason] += 1
                continue
            if fb is not None:
                fresh = fb
        self._maybe_hello()
        return fresh

    def send(self, gamma_l_rad, q_l_rad=0.0, port_value=0.0, port=wire.PORT_POSITION):
        """Seals and sends one COMMAND; False while no session is live (nothing leaves unsealed)."""
        if not self.live:
            return False
        self.sequence += 1
        sid = self.keys.session_id if self.secure else self.insecure_id
        key = self.keys.initiator_to_responder if self.secure else None
        self.last_send_ns = self.clock_ns()
        self.sock.sendto(wire.command(key, sid, self.sequence, self.last_send_ns, gamma_l_rad, q_l_rad, port_value,
                                      port), self.remote)
        self.counters["commands_sent"] += 1
        return True

    def close(self):
        self.sock.close()

    # Section 5.1 ----------------------------------------------------------------------------
    def _maybe_hello(self):
        if not self.secure:
            return
        now = self.clock_ns()
        silent = self.keys is not None and self.last_authentic_ns is not None and \
            now - self.last_authentic_ns > self.rekey_after_silence_ns
        if self.keys is not None and not self.retry_requested and not silent:
            return
        wait = self.retry_interval_ns if self.retry_requested else self.hello_retry_ns
        if self.last_hello_ns is not None and now - self.last_hello_ns < wait:
            return
        secret = self.random(32)
        timestamp = max(self.wall_clock_ns(), self.last_hello_timestamp_ns + 1)
        self.last_hello_timestamp_ns = timestamp
        hello = wire.build_hello(self.hs_key, self.random(16), wire.public_key(secret), timestamp)
        self.outstanding.append((secret, hello, wire.blake2b(hello)))
        self.last_hello_ns = now
        self.retry_requested = False
        self.sock.sendto(hello, self.remote)
        self.counters["hellos_sent"] += 1

    def _on_datagram(self, d):
        if len(d) >= 4 and d[0:2] == b"TM" and d[2] == wire.VERSION and d[3] in (wire.TYPE_WELCOME, wire.TYPE_RETRY):
            if not self.secure:
                raise wire.Rejected("bad_type")
            if d[3] == wire.TYPE_WELCOME:
                self._on_welcome(d)
            else:
                self._on_retry(d)
            return None
        return self._on_feedback(d)

    def _on_welcome(self, d):
        peer_public, hello_hash = wire.parse_welcome(self.hs_key, d)
        match = next((o for o in self.outstanding if wire.equal(o[2], hello_hash)), None)
        if match is None:
            raise wire.Rejected("handshake_replay")
        self.keys = wire.derive_session(self.psk, match[0], peer_public, match[1], bytes(d))
        self.outstanding.clear()  # forward secrecy: the secrets go
        self.last_authentic_ns = self.clock_ns()
        self.retry_requested = False
        self.counters["welcomes_accepted"] += 1

    def _on_retry(self, d):
        session_id = wire.parse_retry(self.hs_key, d)
        if self.keys is None or session_id != self.keys.session_id:
            raise wire.Rejected("handshake_replay")
        self.retry_requested = True
        self.counters["retries_accepted"] += 1

    def _on_feedback(self, d):
        # Section 6's order: the frame (steps 1-6), then the session (7), then open and decode.
        wire.check_prefix(d, wire.TYPE_FEEDBACK, wire.FEEDBACK_SIZE)
        if self.secure:
            if self.keys is None or struct.unpack_from("<Q", d, 4)[0] != self.keys.session_id:
                raise wire.Rejected("unknown_session")
            fb = wire.decode_feedback(self.keys.responder_to_initiator, d)
        else:
            fb = wire.decode_feedback(None, d)
        if fb.session_id != self.stream_session:  # a newly live session (insecure: the remote's own id)
            self.stream_session, self.newest_sequence = fb.session_id, 0
        if fb.sequence <= self.newest_sequence:
            raise wire.Rejected("replay")
        self.newest_sequence = fb.sequence
        now = self.clock_ns()
        self.last_authentic_ns = now
        self.feedback, self.feedback_receive_ns = fb, now
        self.counters["feedback_accepted"] += 1
        return fb
