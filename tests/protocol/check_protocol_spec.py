#!/usr/bin/python3
"""docs/PROTOCOL.md against the code: its vectors block equals tests/protocol/wire_v5_vectors.txt
(which the C++ code checks), its size table equals the datagram sizes the C++ headers declare,
and the Python client (clients/python/telemanip_client, written from the spec) reproduces every
vector from the spec's inputs. Exit 77 when python3-nacl is missing."""
import os
import re
import struct
import sys

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
sys.path.insert(0, os.path.join(ROOT, "clients", "python"))
try:
    from telemanip_client import wire
except ImportError as e:
    print(f"SKIP: {e} (python3-nacl)")
    sys.exit(77)


def read(path):
    with open(os.path.join(ROOT, path)) as f:
        return f.read()


def vectors(text):
    return dict(line.strip().split(" = ", 1) for line in text.splitlines() if " = " in line and not line.startswith("#"))


def cpp_constant(text, name):
    return int(re.search(rf"constexpr std::size_t {name} = (\d+);", text).group(1))


def counting(first, n):
    return bytes((first + i) & 0xFF for i in range(n))


def main():
    failures = []
    spec = read("docs/PROTOCOL.md")
    block = re.search(r"<!-- vectors -->\n(.*?)<!-- /vectors -->", spec, re.S).group(1)
    want = vectors(read("tests/protocol/wire_v5_vectors.txt"))
    if vectors(block) != want:
        failures.append("the spec's vectors block differs from wire_v5_vectors.txt")
    # Sizes: the spec's table (section 1), the C++ headers, the client's constants.
    codec, handshake = read("protocol/include/telemanip/protocol/codec.hpp"), \
        read("protocol/include/telemanip/protocol/handshake.hpp")
    cpp = {"COMMAND": cpp_constant(codec, "kHeaderSize") + cpp_constant(codec, "kCommandPayloadSize") +
           cpp_constant(codec, "kTagSize"),
           "FEEDBACK": cpp_constant(codec, "kHeaderSize") + cpp_constant(codec, "kFeedbackPayloadSize") +
           cpp_constant(codec, "kTagSize"),
           "HELLO": cpp_constant(handshake, "kHelloSize"), "WELCOME": cpp_constant(handshake, "kWelcomeSize"),
           "RETRY": cpp_constant(handshake, "kRetrySize"), "COOKIE": cpp_constant(handshake, "kCookieMessageSize")}
    table = dict(re.findall(r"^\| \d ([A-Z]+) \| [^|]+\| (\d+) \|$", spec, re.M))
    client = {"COMMAND": wire.COMMAND_SIZE, "FEEDBACK": wire.FEEDBACK_SIZE, "HELLO": wire.HELLO_SIZE,
              "WELCOME": wire.WELCOME_SIZE, "RETRY": wire.RETRY_SIZE, "COOKIE": wire.COOKIE_SIZE}
    for name, size in cpp.items():
        if int(table.get(name, -1)) != size or client[name] != size:
            failures.append(f"{name}: C++ {size} B, spec {table.get(name)}, client {client[name]}")
    if int(re.search(r"wire version: \*\*(\d+)\*\*", spec).group(1)) != int(
            re.search(r"kWireVersion = (\d+);", codec).group(1)):
        failures.append("wire version differs between the spec and codec.hpp")
    # The README's sizes are the code's.
    readme = read("README.md")
    for claim in re.findall(r"feedback datagram[^.]*?(\d+) B", readme) + re.findall(r"datagram (\d+) B \+ 28 B", readme):
        if int(claim) not in (cpp["COMMAND"], cpp["FEEDBACK"]):
            failures.append(f"README states a datagram of {claim} B")
    # The client, from the spec's inputs (section 8).
    psk = counting(0x00, 32)
    hs = wire.handshake_key(psk)
    ei, er = counting(0x20, 32), counting(0x60, 32)
    rekeys = 0x1122334455667788
    hello = wire.build_hello(hs, counting(0x40, 16), wire.public_key(ei), 1_700_000_000_123_456_789, rekeys,
                             wire.identity("local"), wire.identity("remote"), counting(0xC0, 16))
    welcome = wire.build_welcome(hs, counting(0x80, 16), wire.public_key(er), hello, rekeys)
    keys = wire.derive_session(psk, ei, wire.public_key(er), hello, welcome)
    peer = wire.derive_session(psk, er, wire.public_key(ei), hello, welcome)
    retry = wire.build_retry(hs, keys.session_id, counting(0xA0, 16))
    cookie = wire.build_cookie(hs, hello, counting(0xD0, 16))
    cmd = wire.command(keys.initiator_to_responder, keys.session_id, 3, 1000, 0.5, 1.0, 0.25, wire.PORT_ENERGY, flags=1)
    fb_payload = struct.pack("<dBBH5dQqqd", -0.5, 1, 3, 0, 5.0, 0.0, 0.0, 0.0, 40.0, 3, 0, 0, -1.5)
    fb = wire.seal(keys.responder_to_initiator, wire.header(wire.TYPE_FEEDBACK, keys.session_id, 0x0A0B, 2_000_000_000),
                   fb_payload)
    got = {"hello": hello.hex(), "welcome": welcome.hex(), "retry": retry.hex(), "cookie": cookie.hex(),
           "key_initiator_to_responder": keys.initiator_to_responder.hex(),
           "key_responder_to_initiator": keys.responder_to_initiator.hex(), "session_id": str(keys.session_id),
           "command_sealed": cmd.hex(), "feedback_sealed": fb.hex()}
    for name, value in got.items():
        if want.get(name) != value:
            failures.append(f"client: {name} differs from the vector")
    if peer != keys:
        failures.append("client: the two sides derive different keys")
    decoded = wire.decode_feedback(keys.responder_to_initiator, bytes.fromhex(want["feedback_sealed"]))
    if (decoded.gamma_r_rad, decoded.b, decoded.grasp_state, decoded.d_k_mm, decoded.port_value) != (-0.5, 1, "holding",
                                                                                                       40.0, -1.5):
        failures.append(f"client: the feedback vector decodes to {decoded}")
    for f in failures:
        print("FAIL:", f)
    print(f"check_protocol_spec: {len(got)} vectors, {len(cpp)} sizes, {len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
