"""An operator station in Python: the initiator of docs/PROTOCOL.md section 5.1 over one UDP
socket. It handshakes (answering a COOKIE at once), re-keys on RETRY, on silence and after
rekey_after_s (the replaced session still opens feedback for hello_retry_s), seals commands
and keeps the newest authentic feedback (sample and hold). Single-threaded: call poll() often (every tick), send()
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
                 random_bytes=os.urandom, identity="local", remote_identity="remote", rekey_after_s=120.0):
        """remote: (host, port). psk: the 32-byte key (wire.read_key_file), or None for a
        remote started with --insecure. hello_retry_s: T^l + T^r bounds + 0.5 s (section 5.1).
        identity, remote_identity: this station's --identity and the remote's (section 4.5)."""
        self.remote = remote
        self.psk = psk
        self.hs_key = wire.handshake_key(psk) if psk is not None else None
        self.hello_retry_ns = int(hello_retry_s * 1e9)
        self.rekey_after_silence_ns = int(rekey_after_silence_s * 1e9)
        self.retry_interval_ns = int(retry_interval_s * 1e9)
        self.link_timeout_ns = int(link_timeout_s * 1e9)
        self.rekey_after_ns = int(rekey_after_s * 1e9)
        self.reject_after_ns = int(1.5 * rekey_after_s * 1e9)
        self.identity, self.remote_identity = wire.identity(identity), wire.identity(remote_identity)
        self.clock_ns, self.wall_clock_ns, self.random = clock_ns, wall_clock_ns, random_bytes
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(bind)
        self.sock.setblocking(False)
        self.keys = None  # the live session (wire.SessionKeys)
        self.keys_since_ns = None
        self.previous = None  # the session a re-key replaced: opens feedback until previous_until_ns
        self.previous_until_ns = None
        self.cookie = bytes(wire.COOKIE_BYTES)  # the remote's newest cookie for this address
        self.cookie_requested = False
        self.awaiting_answer = False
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
        if self.secure:
            self._expire(self.clock_ns())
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
    def _expire(self, now):
        """Section 5.3: a replaced session opens until its time is up; a session ends at 1.5 x rekey_after_s."""
        if self.previous is not None and now >= self.previous_until_ns:
            self.previous = None
        if self.keys is not None and now - self.keys_since_ns >= self.reject_after_ns:
            self.keys = None
            self.counters["sessions_expired"] += 1

    def _maybe_hello(self):
        if not self.secure:
            return
        now = self.clock_ns()
        self._expire(now)
        silent = self.keys is not None and self.last_authentic_ns is not None and \
            now - self.last_authentic_ns > self.rekey_after_silence_ns
        rekey_due = self.keys is not None and now - self.keys_since_ns >= self.rekey_after_ns
        if self.keys is not None and not (self.retry_requested or self.cookie_requested or silent or rekey_due):
            return
        if self.cookie_requested:
            wait = 0
        elif self.retry_requested:
            wait = self.retry_interval_ns
        else:
            wait = self.hello_retry_ns if self.awaiting_answer else 0
        if self.last_hello_ns is not None and now - self.last_hello_ns < wait:
            return
        secret = self.random(32)
        timestamp = max(self.wall_clock_ns(), self.last_hello_timestamp_ns + 1)
        self.last_hello_timestamp_ns = timestamp
        rekeys = self.keys.session_id if self.keys is not None else 0
        hello = wire.build_hello(self.hs_key, self.random(16), wire.public_key(secret), timestamp, rekeys, self.identity,
                                 self.remote_identity, self.cookie)
        self.outstanding.append((secret, hello, wire.blake2b(hello)))
        self.last_hello_ns = now
        self.retry_requested = self.cookie_requested = False
        self.awaiting_answer = True
        self.sock.sendto(hello, self.remote)
        self.counters["hellos_sent"] += 1

    def _on_datagram(self, d):
        handshake_types = (wire.TYPE_WELCOME, wire.TYPE_RETRY, wire.TYPE_COOKIE)
        if len(d) >= 4 and d[0:2] == b"TM" and d[2] == wire.VERSION and d[3] in handshake_types:
            if not self.secure:
                raise wire.Rejected("bad_type")
            {wire.TYPE_WELCOME: self._on_welcome, wire.TYPE_RETRY: self._on_retry,
             wire.TYPE_COOKIE: self._on_cookie}[d[3]](d)
            return None
        return self._on_feedback(d)

    def _on_welcome(self, d):
        peer_public, hello_hash, continues = wire.parse_welcome(self.hs_key, d)
        match = next((o for o in self.outstanding if wire.equal(o[2], hello_hash)), None)
        if match is None:
            raise wire.Rejected("handshake_replay")
        keys = wire.derive_session(self.psk, match[0], peer_public, match[1], bytes(d))
        now = self.clock_ns()
        # A re-key of the same two processes: the old session still opens what was sent under it.
        rekey = self.keys is not None and continues == self.keys.session_id
        self.previous, self.previous_until_ns = (self.keys, now + self.hello_retry_ns) if rekey else (None, None)
        self.keys, self.keys_since_ns = keys, now
        self.outstanding.clear()  # forward secrecy: the secrets go
        self.last_authentic_ns = now
        self.retry_requested = self.cookie_requested = self.awaiting_answer = False
        self.counters["welcomes_accepted"] += 1
        self.counters["rekeys"] += int(rekey)

    def _on_retry(self, d):
        session_id, cookie = wire.parse_retry(self.hs_key, d)
        if self.keys is None or session_id != self.keys.session_id:
            raise wire.Rejected("handshake_replay")
        self.retry_requested, self.cookie = True, cookie
        self.counters["retries_accepted"] += 1

    def _on_cookie(self, d):
        hello_hash, cookie = wire.parse_cookie(self.hs_key, d)
        if not self.outstanding or not wire.equal(self.outstanding[-1][2], hello_hash):
            raise wire.Rejected("handshake_replay")  # only the newest HELLO, once
        self.outstanding.pop()  # the remote did no X25519 for it: no WELCOME will come
        self.cookie, self.cookie_requested = cookie, True
        self.counters["cookies_accepted"] += 1

    def _on_feedback(self, d):
        # Section 6's order: the frame (steps 1-6), then the session (7), then open and decode.
        wire.check_prefix(d, wire.TYPE_FEEDBACK, wire.FEEDBACK_SIZE)
        if self.secure:
            sid = struct.unpack_from("<Q", d, 4)[0]
            held = [k for k in (self.keys, self.previous) if k is not None and k.session_id == sid]
            if not held:
                raise wire.Rejected("unknown_session")
            fb = wire.decode_feedback(held[0].responder_to_initiator, d)
            if held[0] is self.previous and sid != self.stream_session:
                raise wire.Rejected("replay")  # the replaced session, after the stream moved on: stale
        else:
            fb = wire.decode_feedback(None, d)
        if fb.session_id != self.stream_session:  # a newly live session (insecure: the remote's own id)
            # A re-key goes on with the remote's one sequence counter; a restarted remote starts again.
            continued = self.previous is not None and self.previous.session_id == self.stream_session
            self.stream_session = fb.session_id
            if not continued:
                self.newest_sequence = 0
        if fb.sequence <= self.newest_sequence:
            raise wire.Rejected("replay")
        self.newest_sequence = fb.sequence
        now = self.clock_ns()
        self.last_authentic_ns = now
        self.feedback, self.feedback_receive_ns = fb, now
        self.counters["feedback_accepted"] += 1
        return fb
