"""The telemanip wire protocol, version 5, written from docs/PROTOCOL.md alone: the datagram
layouts (section 2-3), the key schedule (section 4) and the AEAD (section 2.4). Pure functions;
PyNaCl (Debian python3-nacl) for X25519 and ChaCha20-Poly1305, hashlib for BLAKE2b."""
import dataclasses
import hashlib
import math
import struct

from nacl import bindings

VERSION = 5
TYPE_COMMAND, TYPE_FEEDBACK, TYPE_HELLO, TYPE_WELCOME, TYPE_RETRY, TYPE_COOKIE = 1, 2, 3, 4, 5, 6
HEADER_SIZE, TAG_SIZE, MAC_SIZE = 28, 16, 32
COMMAND_SIZE, FEEDBACK_SIZE = 70, 128
HELLO_SIZE, WELCOME_SIZE, RETRY_SIZE, COOKIE_SIZE = 180, 124, 60, 84
IDENTITY_SIZE, COOKIE_BYTES = 32, 16
MAX_DATAGRAM = 256
PORT_POSITION, PORT_WAVE, PORT_ENERGY = 0, 1, 2
GRASP_STATES = ("idle", "closing", "raising-force", "holding", "LOST")
FLAG_BITS = ("command_timeout", "safe_stop", "no_command_yet", "refused_positive", "refused_negative",
             "cause_reach", "cause_friction_cone", "cause_no_contact", "cause_slip", "hand_fault")


class Rejected(Exception):
    """A datagram a receiver must drop; .reason is the spec's counter name (section 6)."""

    def __init__(self, reason):
        super().__init__(reason)
        self.reason = reason


def prefix(kind):
    return bytes([0x54, 0x4D, VERSION, kind])


def blake2b(data, key=b"", size=32, salt=b"", person=b""):
    return hashlib.blake2b(data, digest_size=size, key=key, salt=salt, person=person).digest()


def kdf(master, subkey_id, context, size):
    """libsodium's crypto_kdf_derive_from_key (section 4.1)."""
    return blake2b(b"", key=master, size=size, salt=struct.pack("<Q", subkey_id) + bytes(8),
                   person=context + bytes(8))


def handshake_key(psk):
    return kdf(psk, 1, b"TMhshake", 32)


def mac(hs_key, body):
    return blake2b(body, key=hs_key)


def public_key(secret):
    return bindings.crypto_scalarmult_base(secret)


@dataclasses.dataclass
class SessionKeys:
    initiator_to_responder: bytes
    responder_to_initiator: bytes
    session_id: int


def identity(name):
    """Section 4.5: 1-32 characters of A-Z a-z 0-9 . _ -, zero-padded to 32 bytes."""
    raw = name.encode("ascii")
    if not 1 <= len(raw) <= IDENTITY_SIZE or any(not (chr(c).isalnum() or chr(c) in "._-") for c in raw):
        raise ValueError(f"an identity must be 1-32 characters of A-Z a-z 0-9 . _ -, got {name!r}")
    return raw.ljust(IDENTITY_SIZE, b"\0")


def derive_session(psk, own_secret, peer_public, hello, welcome):
    """Section 4.2-4.4; raises Rejected('bad_key') for a low-order peer key. The identities are
    the HELLO's own (bytes 68-131)."""
    try:
        shared = bindings.crypto_scalarmult(own_secret, peer_public)
    except Exception as e:  # libsodium refuses an all-zero result
        raise Rejected("bad_key") from e
    if shared == bytes(32):
        raise Rejected("bad_key")
    transcript = blake2b(hello + welcome)
    master = blake2b(shared + transcript + bytes(hello[68:132]), key=psk)
    i2r = kdf(master, 1, b"TMsessn5", 32)
    r2i = kdf(master, 2, b"TMsessn5", 32)
    sid = struct.unpack("<Q", kdf(master, 3, b"TMsessn5", 16)[:8])[0]
    return SessionKeys(i2r, r2i, sid or 1)


def build_hello(hs_key, nonce, ephemeral_public, timestamp_ns, rekeys_session=0, initiator=identity("local"),
                responder=identity("remote"), cookie=bytes(COOKIE_BYTES)):
    body = (prefix(TYPE_HELLO) + nonce + ephemeral_public + struct.pack("<qQ", timestamp_ns, rekeys_session) + initiator
            + responder + cookie)
    return body + mac(hs_key, body)


def build_welcome(hs_key, nonce, ephemeral_public, hello, continues_session=0):
    body = prefix(TYPE_WELCOME) + nonce + ephemeral_public + blake2b(hello) + struct.pack("<Q", continues_session)
    return body + mac(hs_key, body)


def build_retry(hs_key, session_id, cookie):
    body = prefix(TYPE_RETRY) + struct.pack("<Q", session_id) + cookie
    return body + mac(hs_key, body)


def build_cookie(hs_key, hello, cookie):
    body = prefix(TYPE_COOKIE) + blake2b(hello) + cookie
    return body + mac(hs_key, body)


def check_prefix(d, kind, size):
    """Section 6, steps 1-6, for one expected type."""
    if len(d) > MAX_DATAGRAM:
        raise Rejected("oversized")
    if len(d) < 4:
        raise Rejected("truncated")
    if d[0:2] != b"TM":
        raise Rejected("bad_magic")
    if d[2] != VERSION:
        raise Rejected("bad_version")
    if d[3] != kind:
        raise Rejected("bad_type")
    if len(d) != size:
        raise Rejected("truncated" if len(d) < size else "bad_length")


def equal(a, b):
    """Constant-time comparison of two byte strings of one length (MACs, hashes)."""
    return bindings.sodium_memcmp(bytes(a), bytes(b))


def check_mac(hs_key, d):
    if not equal(mac(hs_key, d[:-MAC_SIZE]), d[-MAC_SIZE:]):
        raise Rejected("bad_mac")


def parse_welcome(hs_key, d):
    """Returns (responder public key, hash of the HELLO it answers, the session it continues)."""
    check_prefix(d, TYPE_WELCOME, WELCOME_SIZE)
    check_mac(hs_key, d)
    return d[20:52], d[52:84], struct.unpack_from("<Q", d, 84)[0]


def parse_retry(hs_key, d):
    """Returns (the session id the responder could not open, its cookie for this address)."""
    check_prefix(d, TYPE_RETRY, RETRY_SIZE)
    check_mac(hs_key, d)
    return struct.unpack_from("<Q", d, 4)[0], bytes(d[12:28])


def parse_cookie(hs_key, d):
    """Returns (hash of the HELLO it answers, the cookie to echo)."""
    check_prefix(d, TYPE_COOKIE, COOKIE_SIZE)
    check_mac(hs_key, d)
    return bytes(d[4:36]), bytes(d[36:52])


def nonce_of(d):
    return bytes(4) + bytes(d[12:20])


def header(kind, session_id, sequence, send_time_ns):
    return prefix(kind) + struct.pack("<QQq", session_id, sequence, send_time_ns)


def seal(key, head, payload):
    """Section 2.4: the header is the associated data; None key = insecure (zero tag)."""
    if key is None:
        return head + payload + bytes(TAG_SIZE)
    return head + bindings.crypto_aead_chacha20poly1305_ietf_encrypt(payload, head, nonce_of(head), key)


def open_sealed(key, d):
    head = bytes(d[:HEADER_SIZE])
    if key is None:
        return head, bytes(d[HEADER_SIZE:-TAG_SIZE])
    try:
        return head, bindings.crypto_aead_chacha20poly1305_ietf_decrypt(bytes(d[HEADER_SIZE:]), head, nonce_of(head), key)
    except Exception as e:
        raise Rejected("bad_mac") from e


def command(key, session_id, sequence, send_time_ns, gamma_l_rad, q_l_rad=0.0, port_value=0.0, port=PORT_POSITION,
            flags=0):
    """A sealed COMMAND (section 2.2); flags bit 0 = this operator's device is faulted (the remote holds)."""
    payload = struct.pack("<dddBB", gamma_l_rad, q_l_rad, port_value, port, flags)
    return seal(key, header(TYPE_COMMAND, session_id, sequence, send_time_ns), payload)


@dataclasses.dataclass
class Feedback:
    """A decoded FEEDBACK (section 2.3). Angles [rad], force [N], d_k [mm], times [ns]."""
    session_id: int
    sequence: int
    send_time_ns: int
    gamma_r_rad: float
    b: int
    grasp_state: str
    flags: int
    f_k_n: float
    beta1_rad: float
    beta2_rad: float
    alpha_rad: float
    d_k_mm: float
    echo_sequence: int
    echo_send_time_ns: int
    echo_hold_ns: int
    port_value: float

    def flag(self, name):
        return bool(self.flags & (1 << FLAG_BITS.index(name)))


def decode_feedback(key, d):
    """Opens and decodes a FEEDBACK; raises Rejected with the spec's reason."""
    check_prefix(d, TYPE_FEEDBACK, FEEDBACK_SIZE)
    head, p = open_sealed(key, d)
    sid, seq, sent = struct.unpack_from("<QQq", head, 4)
    gamma_r, b, state, flags = struct.unpack_from("<dBBH", p, 0)
    f_k, beta1, beta2, alpha, d_k = struct.unpack_from("<5d", p, 12)
    echo_seq, echo_sent, echo_hold, port_value = struct.unpack_from("<Qqqd", p, 52)
    if not all(math.isfinite(v) for v in (gamma_r, f_k, beta1, beta2, alpha, d_k, port_value)):
        raise Rejected("non_finite")
    if b > 1 or state >= len(GRASP_STATES) or echo_hold < 0:
        raise Rejected("out_of_range")
    return Feedback(sid, seq, sent, gamma_r, b, GRASP_STATES[state], flags, f_k, beta1, beta2, alpha, d_k, echo_seq,
                    echo_sent, echo_hold, port_value)


def read_key_file(path):
    """Section 4.1: 64 hex characters and an optional newline, mode 0600."""
    import os
    import stat
    st = os.stat(path)
    if not stat.S_ISREG(st.st_mode):
        raise ValueError(f"key file '{path}' is not a regular file")
    if st.st_mode & 0o077:
        raise ValueError(f"key file '{path}' is accessible by group or others: chmod 600 it")
    with open(path, "rb") as f:
        text = f.read(70)
    text = text[:-1] if text.endswith(b"\n") else text
    text = text[:-1] if text.endswith(b"\r") else text
    if len(text) != 64:
        raise ValueError(f"key file '{path}' must hold exactly 64 hex characters and a newline")
    return bytes.fromhex(text.decode("ascii"))


def parse_address(text):
    """"HOST:PORT" -> (host, port), for the examples' --remote."""
    host, _, port = text.rpartition(":")
    return host, int(port)
