// Connects to a --foxglove server with the protocol's reference client (@foxglove/ws-protocol,
// over the `ws` package: tools/node, installed by scripts/install_deps.sh), subscribes to every
// channel it advertises, and collects SECONDS of messages. Prints one JSON line: the server's
// name, each advertised channel's topic, schema name and whether its schema parses as a
// jsonschema object, the messages per topic, and the messages of the topics named in KEEP
// (comma-separated) as [receive timestamp ns, parsed message]. Exit 1 on any error (a refused
// connection, a message that is not JSON), 77 when the client is not installed.
//
//   node tools/foxglove_check.mjs ws://127.0.0.1:PORT/?token=T SECONDS [KEEP]
import { createRequire } from "node:module";
import { fileURLToPath } from "node:url";
import path from "node:path";

const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, "node", "package.json"));
let FoxgloveClient, WebSocket;
try {
  ({ FoxgloveClient } = require("@foxglove/ws-protocol"));
  WebSocket = require("ws");
} catch (e) {
  console.log(`SKIP: @foxglove/ws-protocol or ws is not installed (npm ci in tools/node): ${e.message}`);
  process.exit(77);
}

const [url, secondsText, keepText] = process.argv.slice(2);
const seconds = Number(secondsText ?? "2");
const keep = new Set((keepText ?? "").split(",").filter((t) => t));
const out = { server: null, channels: {}, counts: {}, kept: {} };
const topicOf = new Map();
const decoder = new TextDecoder();

const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
const client = new FoxgloveClient({ ws });
// process.exit() does not wait for a pipe to take what was written: exit once it has.
const finish = (obj, code) => process.stdout.write(JSON.stringify(obj) + "\n", () => process.exit(code));
const fail = (why) => finish({ error: String(why) }, 1);
client.on("error", (e) => fail(e?.message ?? e));
client.on("serverInfo", (info) => {
  out.server = info.name;
  setTimeout(() => {
    client.close();
    finish(out, 0);
  }, seconds * 1000);
});
client.on("advertise", (channels) => {
  for (const ch of channels) {
    let schemaOk = false;
    try {
      const s = JSON.parse(ch.schema);
      schemaOk = s.type === "object" && typeof s.properties === "object" && !ch.schema.includes("null");
    } catch {}
    out.channels[ch.topic] = { schemaName: ch.schemaName, encoding: ch.encoding, schemaOk };
    out.counts[ch.topic] = 0;
    topicOf.set(client.subscribe(ch.id), ch.topic);
  }
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const topic = topicOf.get(subscriptionId);
  if (topic === undefined) fail(`a message for subscription ${subscriptionId}, never made`);
  let msg;
  try {
    msg = JSON.parse(decoder.decode(data));
  } catch (e) {
    fail(`${topic}: not JSON: ${e.message}`);
  }
  out.counts[topic] += 1;
  if (keep.has(topic)) (out.kept[topic] ??= []).push([timestamp.toString(), msg]);
});
setTimeout(() => fail("no serverInfo within 10 s"), (seconds + 10) * 1000).unref();
