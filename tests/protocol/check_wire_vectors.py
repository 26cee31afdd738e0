#!/usr/bin/python3
"""An independent implementation of the v5 wire format (protocol/include/telemanip/protocol/
handshake.hpp and session_cipher.hpp), written from its documentation, not from the C++ code:
hashlib's BLAKE2b (keyed, with salt and personalisation for libsodium's crypto_kdf) and
python3-cryptography's X25519 and ChaCha20-Poly1305. It recomputes every value of
wire_v5_vectors.txt from the fixed inputs and exits 1 on any difference (77 when the
cryptography package is missing); with --write it writes the file instead (after a
deliberate change of the format)."""
import hashlib
import os
import struct
import sys

try:
    from cryptography.hazmat.primitives.asymmetric.x25519 import X25519PrivateKey, X25519PublicKey
    from cryptography.hazmat.primitives.ciphers.aead import ChaCha20Poly1305
    from cryptography.hazmat.primitives import serialization
except ImportError:
    print("SKIP: python3-cryptography is not installed")
    sys.exit(77)

RAW = serialization.Encoding.Raw


def counting(first, n):
    return bytes((first + i) & 0xFF for i in range(n))


def blake2b(data, key=b"", size=32, salt=b"", person=b""):
    return hashlib.blake2b(data, digest_size=size, key=key, salt=salt, person=person).digest()


def kdf(master, subkey_id, context, size):
    """libsodium crypto_kdf_derive_from_key: BLAKE2b keyed with the master key, empty message,
    salt = subkey id (u64 LE) padded to 16 bytes, personal = 8-byte context padded to 16."""
    return blake2b(b"", key=master, size=size, salt=struct.pack("<Q", subkey_id) + bytes(8), person=context + bytes(8))


def x25519_public(secret):
    return X25519PrivateKey.from_private_bytes(secret).public_key().public_bytes(RAW, serialization.PublicFormat.Raw)


def x25519(secret, public):
    return X25519PrivateKey.from_private_bytes(secret).exchange(X25519PublicKey.from_public_bytes(public))


PREFIX = bytes([0x54, 0x4D, 5])


def main():
    psk = counting(0x00, 32)
    handshake_key = kdf(psk, 1, b"TMhshake", 32)
    mac = lambda body: blake2b(body, key=handshake_key)  # noqa: E731
    ei, er = counting(0x20, 32), counting(0x60, 32)
    ei_pub, er_pub = x25519_public(ei), x25519_public(er)

    initiator_id, responder_id = b"local".ljust(32, b"\0"), b"remote".ljust(32, b"\0")
    rekeys = 0x1122334455667788
    hello_body = (PREFIX + bytes([3]) + counting(0x40, 16) + ei_pub + struct.pack("<qQ", 1_700_000_000_123_456_789, rekeys)
                  + initiator_id + responder_id + counting(0xC0, 16))
    hello = hello_body + mac(hello_body)
    welcome_body = PREFIX + bytes([4]) + counting(0x80, 16) + er_pub + blake2b(hello) + struct.pack("<Q", rekeys)
    welcome = welcome_body + mac(welcome_body)

    shared = x25519(ei, er_pub)
    assert shared == x25519(er, ei_pub)
    transcript = blake2b(hello + welcome)
    master = blake2b(shared + transcript + initiator_id + responder_id, key=psk)
    k_i2r = kdf(master, 1, b"TMsessn5", 32)
    k_r2i = kdf(master, 2, b"TMsessn5", 32)
    session_id = struct.unpack("<Q", kdf(master, 3, b"TMsessn5", 16)[:8])[0] or 1

    retry_body = PREFIX + bytes([5]) + struct.pack("<Q", session_id) + counting(0xA0, 16)
    retry = retry_body + mac(retry_body)
    cookie_body = PREFIX + bytes([6]) + blake2b(hello) + counting(0xD0, 16)
    cookie = cookie_body + mac(cookie_body)

    def seal(key, msg_type, seq, send_ns, payload):
        header = PREFIX + bytes([msg_type]) + struct.pack("<QQq", session_id, seq, send_ns)
        nonce = bytes(4) + struct.pack("<Q", seq)
        return header + ChaCha20Poly1305(key).encrypt(nonce, payload, header)  # ciphertext || tag

    command = seal(k_i2r, 1, 3, 1000, struct.pack("<ddd", 0.5, 1.0, 0.25) + bytes([2, 1]))
    feedback_payload = (struct.pack("<d", -0.5) + bytes([1, 3]) + struct.pack("<H", 0) +
                        struct.pack("<ddddd", 5.0, 0.0, 0.0, 0.0, 40.0) + struct.pack("<Qqq", 3, 0, 0) + struct.pack("<d", -1.5))
    feedback = seal(k_r2i, 2, 0x0A0B, 2_000_000_000, feedback_payload)

    computed = {
        "hello": hello.hex(), "welcome": welcome.hex(), "retry": retry.hex(), "cookie": cookie.hex(),
        "key_initiator_to_responder": k_i2r.hex(), "key_responder_to_initiator": k_r2i.hex(),
        "session_id": str(session_id), "command_sealed": command.hex(), "feedback_sealed": feedback.hex(),
    }
    args = [a for a in sys.argv[1:] if a != "--write"]
    path = args[0] if args else os.path.join(os.path.dirname(__file__), "wire_v5_vectors.txt")
    if "--write" in sys.argv[1:]:
        with open(path) as f:
            head = [line for line in f if line.startswith("#")]
        with open(path, "w") as f:
            f.writelines(head)
            f.writelines(f"{n} = {computed[n]}\n" for n in sorted(computed))
        print(f"wrote {len(computed)} vectors to {path}")
        return 0
    expected = {}
    for line in open(path):
        if line.strip() and not line.startswith("#"):
            name, _, value = line.split()
            expected[name] = value
    bad = [n for n in computed if expected.get(n) != computed[n]]
    for n in bad:
        print(f"MISMATCH {n}:\n  file     {expected.get(n)}\n  computed {computed[n]}")
    print(f"{len(computed) - len(bad)} of {len(computed)} wire-format vectors reproduced independently")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
