// A real Foxglove client (@foxglove/ws-protocol over ws) of pomnet view:
// subscribes to every advertised channel and decodes each message with the
// schema the server advertised (protobuf: the FileDescriptorSet, with
// protobufjs; omgidl/cdr: @foxglove/omgidl-*; json). Writes a summary to OUT:
//   {channels: [{topic, encoding, schemaName, count, errors, firstError}],
//    detections: [{channel, logTime, setTimeNs, people: [{x, y, tag}]}]}
// for the CDR detections channels (decoded pomnet::Detections) and the scene
// channels (decoded foxglove.SceneUpdate), for the test to compare with DDS.
// usage: node foxglove_client.mjs ws://HOST:PORT/ OUT.json SECONDS
import { writeFileSync } from "node:fs";
import wsProtocol from "@foxglove/ws-protocol"; // CommonJS: no named exports
import WebSocket from "ws";

const { FoxgloveClient } = wsProtocol;
import protobuf from "protobufjs";
import descriptor from "protobufjs/ext/descriptor/index.js";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";

const [url, out, seconds] = process.argv.slice(2);
const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
const client = new FoxgloveClient({ ws });
const channels = new Map(); // subscription id -> state
const detections = [];
let serverName = null;
const statuses = [];

function decoderFor(ch) {
  if (ch.encoding === "protobuf" && ch.schemaEncoding === "protobuf") {
    const set = descriptor.FileDescriptorSet.decode(Buffer.from(ch.schema, "base64"));
    const root = protobuf.Root.fromDescriptor(set);
    root.resolveAll();
    const type = root.lookupType(ch.schemaName);
    return (bytes) => type.toObject(type.decode(bytes), { longs: String, defaults: true });
  }
  if (ch.encoding === "cdr" && ch.schemaEncoding === "omgidl") {
    const reader = new MessageReader(ch.schemaName, parseIDL(ch.schema));
    return (bytes) => reader.readMessage(bytes);
  }
  if (ch.encoding === "json") return (bytes) => JSON.parse(new TextDecoder().decode(bytes));
  throw new Error(`no decoder for ${ch.encoding}/${ch.schemaEncoding}`);
}

client.on("serverInfo", (info) => { serverName = info.name; });
client.on("status", (s) => statuses.push(s));
client.on("error", (e) => console.error("client error:", e.message ?? e));
client.on("advertise", (list) => {
  for (const ch of list) {
    const state = { topic: ch.topic, encoding: ch.encoding, schemaName: ch.schemaName, count: 0, errors: 0,
                    firstError: null, decode: null };
    try {
      state.decode = decoderFor(ch);
    } catch (e) {
      state.errors++;
      state.firstError = "schema: " + e.message;
    }
    channels.set(client.subscribe(ch.id), state);
  }
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const state = channels.get(subscriptionId);
  if (!state || !state.decode) return;
  const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
  let msg;
  try {
    msg = state.decode(bytes);
  } catch (e) {
    state.errors++;
    state.firstError ??= e.message;
    return;
  }
  state.count++;
  if (state.encoding === "cdr" && state.schemaName === "pomnet::Detections") {
    detections.push({ channel: state.topic, logTime: String(timestamp), setTimeNs: String(msg.set_time_ns),
                      people: msg.detections.map((d) => ({ x: d.x, y: d.y, tag: d.tag })) });
  } else if (state.topic.endsWith("/detections/scene")) {
    detections.push({ channel: state.topic, logTime: String(timestamp), setTimeNs: String(timestamp),
                      people: msg.entities.map((e) => ({
                        x: e.cylinders[0].pose.position.x, y: e.cylinders[0].pose.position.y,
                        tag: (e.metadata.find((kv) => kv.key === "tag") || { value: "" }).value })) });
  } else if (state.schemaName === "foxglove.Grid") {
    const rowStride = msg.row_stride ?? msg.rowStride; // field names as the descriptor has them
    const columns = msg.column_count ?? msg.columnCount;
    const rows = msg.data.length / rowStride;
    if (!(columns > 0 && Number.isInteger(rows) && rowStride === 4 * columns)) {
      state.errors++;
      state.firstError ??= `grid shape: ${columns} columns, row stride ${rowStride}, ${msg.data.length} bytes`;
    }
  } else if (state.schemaName === "foxglove.RawImage") {
    if (msg.data.length !== msg.step * msg.height || msg.encoding !== "mono8") {
      state.errors++;
      state.firstError ??= "image size";
    }
  }
});

const timer = setTimeout(() => {
  client.close();
  const summary = {
    serverName, statuses,
    channels: [...channels.values()].map(({ decode, ...rest }) => rest),
    detections,
  };
  writeFileSync(out, JSON.stringify(summary));
  console.log(`foxglove client: ${channels.size} channels, ` +
              [...channels.values()].map((c) => `${c.topic} ${c.count}${c.errors ? " (" + c.errors + " errors)" : ""}`).join(", "));
  process.exit(0);
}, Number(seconds) * 1000);
ws.on("error", (e) => { console.error("websocket error:", e.message); clearTimeout(timer); process.exit(1); });
