// Reads an MCAP file with the specification's reference reader (@mcap/core, from npm:
// tools/node, installed by scripts/install_deps.sh) twice: streamed from the first byte to the
// last, every record parsed and every chunk's CRC validated, and through its summary and
// indexes as a viewer seeks; the data section's and the summary's CRCs are checked here. Prints one JSON line: message counts per
// topic both ways, chunks, schemas, metadata names, and whether the two reads agree.
// Exit 1 on any error, 77 when the reference reader is not installed.
//
//   node tools/mcap_check.mjs FILE.mcap
import { createRequire } from "node:module";
import { readFileSync } from "node:fs";
import { crc32 } from "node:zlib";
import { fileURLToPath } from "node:url";
import path from "node:path";

const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, "node", "package.json"));
let mcap, fzstd;
try {
  mcap = require("@mcap/core");
  fzstd = require("fzstd");
} catch (e) {
  console.log(`SKIP: @mcap/core is not installed (npm install in tools/node): ${e.message}`);
  process.exit(77);
}
const decompressHandlers = {
  zstd: (buffer, size) => {
    const out = fzstd.decompress(buffer);
    if (BigInt(out.length) !== size) throw new Error(`zstd chunk: ${out.length} bytes, want ${size}`);
    return out;
  },
};

const file = process.argv[2];
const bytes = new Uint8Array(readFileSync(file));

// 0. The two whole-file CRCs, which the reference reader does not check itself: Data End's over
// every byte before it, the Footer's over the summary through its own summary offset field.
const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
const footerAt = bytes.length - 8 - 29;
const summaryStart = Number(view.getBigUint64(footerAt + 9, true));
const summaryCrc = view.getUint32(footerAt + 25, true);
const dataEndAt = (summaryStart || footerAt) - 13;
if (bytes[dataEndAt] !== 0x0f) throw new Error("no Data End record before the summary");
const dataCrc = view.getUint32(dataEndAt + 9, true);
if (dataCrc !== 0 && crc32(bytes.subarray(0, dataEndAt)) !== dataCrc) throw new Error("data section CRC mismatch");
const summaryFrom = summaryStart || footerAt;
if (summaryCrc !== 0 && crc32(bytes.subarray(summaryFrom, footerAt + 25)) !== summaryCrc)
  throw new Error("summary CRC mismatch");

// 1. Streamed, with every chunk's CRC checked by the reference reader.
const stream = new mcap.McapStreamReader({ validateCrcs: true, decompressHandlers, includeChunks: true });
stream.append(bytes);
const channels = new Map();
const streamed = {};
const last = {};  // the last message of each topic, decoded (a JSON channel)
let chunks = 0, schemas = 0, footer = false;
const metadata = [];
for (let rec; (rec = stream.nextRecord()); ) {
  if (rec.type === "Channel") channels.set(rec.id, rec.topic);
  else if (rec.type === "Schema") schemas++;
  else if (rec.type === "Chunk") chunks++;
  else if (rec.type === "Metadata") metadata.push(rec.name);
  else if (rec.type === "Message") {
    const topic = channels.get(rec.channelId);
    streamed[topic] = (streamed[topic] ?? 0) + 1;
    try {
      last[topic] = JSON.parse(new TextDecoder().decode(rec.data));
    } catch {
      last[topic] = null;
    }
  } else if (rec.type === "Footer") footer = true;
}
if (!stream.done()) throw new Error("the stream reader did not reach the end of the file");

// 2. Through the summary and the indexes.
const readable = {
  size: async () => BigInt(bytes.length),
  read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
};
const indexed = await mcap.McapIndexedReader.Initialize({ readable, decompressHandlers });
const seeked = {};
for await (const m of indexed.readMessages()) {
  const topic = indexed.channelsById.get(m.channelId).topic;
  seeked[topic] = (seeked[topic] ?? 0) + 1;
}
const stats = indexed.statistics;
const agree = JSON.stringify(Object.entries(streamed).sort()) === JSON.stringify(Object.entries(seeked).sort());
console.log(JSON.stringify({
  messages: Object.values(streamed).reduce((a, b) => a + b, 0), topics: streamed, chunks, schemas, metadata, footer,
  indexed_agree: agree, chunk_indexes: indexed.chunkIndexes.length,
  statistics_messages: stats ? Number(stats.messageCount) : null, last,
}));
process.exit(agree && footer ? 0 : 1);
