#!/usr/bin/python3
"""The MCAP writer against the specification's reference reader (@mcap/core under Node, from
tools/node): a sample recording of 10 s (three channels at 1 kHz, 200 Hz and 30 Hz, zstd
chunks, metadata) reads streamed with every CRC validated and through its indexes, with the
message counts the writer reports; the zstd chunks are at least 3x smaller. The same file cut
in half is not taken for a whole one (its complete chunks are checked to parse by
mcap_writer_test.cpp). Exit 77 when Node or the reference reader is missing."""
import json
import os
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
SAMPLE = sys.argv[1]
if shutil.which("node") is None or not os.path.isdir(os.path.join(ROOT, "tools", "node", "node_modules", "@mcap")):
    print("SKIP: node or @mcap/core (tools/node) missing: run scripts/install_deps.sh")
    sys.exit(77)
with tempfile.TemporaryDirectory() as tmp:
    path = os.path.join(tmp, "sample.mcap")
    wrote = json.loads(subprocess.run([SAMPLE, path, "10"], check=True, capture_output=True, text=True).stdout)
    r = subprocess.run(["node", os.path.join(ROOT, "tools", "mcap_check.mjs"), path], capture_output=True, text=True)
    if r.returncode != 0:
        print(r.stdout, r.stderr)
        sys.exit(1)
    read = json.loads(r.stdout)
    failures = []
    if read["topics"] != wrote["per_topic"]:
        failures.append(f"per topic: read {read['topics']}, written {wrote['per_topic']}")
    if read["chunks"] != wrote["chunks"] or read["chunk_indexes"] != wrote["chunks"]:
        failures.append(f"chunks: read {read['chunks']} ({read['chunk_indexes']} indexed), written {wrote['chunks']}")
    if read["statistics_messages"] != wrote["messages"] or not read["indexed_agree"]:
        failures.append(f"statistics / indexed read: {read}")
    if read["metadata"] != ["run"]:
        failures.append(f"metadata: {read['metadata']}")
    ratio = wrote["uncompressed_chunk_bytes"] / wrote["compressed_chunk_bytes"]
    if ratio < 3:
        failures.append(f"zstd chunks only {ratio:.1f}x smaller")
    with open(path, "rb") as f:
        data = f.read()
    cut = os.path.join(tmp, "cut.mcap")
    with open(cut, "wb") as f:
        f.write(data[:len(data) // 2])
    c = subprocess.run(["node", os.path.join(ROOT, "tools", "mcap_check.mjs"), cut], capture_output=True, text=True)
    if c.returncode == 0:
        failures.append("a file cut in half was read as whole")
    for f_ in failures:
        print("FAIL:", f_)
    print(f"reference reader: {read['messages']} messages in {read['chunks']} chunks, CRCs valid, indexed read agrees; "
          f"{wrote['bytes']} bytes, zstd chunks {ratio:.1f}x smaller than their records")
    sys.exit(1 if failures else 0)
