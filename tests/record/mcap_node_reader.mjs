// An independent reader: @mcap/core (with @mcap/support's decompressors)
// reads a pomnet recording with CRC validation, and
// @foxglove/omgidl-parser + @foxglove/omgidl-serialization decode its CDR
// messages from the omgidl schemas stored in the file. Checks the messages
// that record_dds_test publishes; prints counts; exit 1 on any mismatch.
import { readFile, open } from "node:fs/promises";
import { McapStreamReader, McapIndexedReader } from "@mcap/core";
import { FileHandleReadable } from "@mcap/nodejs";
import { loadDecompressHandlers } from "@mcap/support";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";

const path = process.argv[2];
const decompressHandlers = await loadDecompressHandlers();
const fail = (msg) => {
  console.error("FAIL: " + msg);
  process.exit(1);
};

// 1. Streaming, every record, CRCs validated (chunks, data section, summary).
const bytes = await readFile(path);
const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
stream.append(bytes);
const schemas = new Map();
const channels = new Map();
const readers = new Map();
const counts = {};
let records = 0;
let sawFooter = false;
let sil = 0;
let uwb = 0;
for (let rec; (rec = stream.nextRecord()); ) {
  records++;
  if (rec.type === "Schema") schemas.set(rec.id, rec);
  if (rec.type === "Channel") channels.set(rec.id, rec);
  if (rec.type === "Footer") sawFooter = true;
  if (rec.type !== "Message") continue;
  const ch = channels.get(rec.channelId);
  const schema = schemas.get(ch.schemaId);
  if (schema.encoding !== "omgidl") fail("schema encoding " + schema.encoding);
  if (!readers.has(schema.id)) {
    const text = new TextDecoder().decode(schema.data);
    readers.set(schema.id, new MessageReader(schema.name, parseIDL(text)));
  }
  const msg = readers.get(schema.id).readMessage(rec.data);
  counts[ch.topic] = (counts[ch.topic] ?? 0) + 1;
  if (ch.topic === "pomnet/silhouettes") {
    const i = Number(msg.frame_number);
    if (msg.room !== "lab") fail("room " + msg.room);
    if (msg.camera !== "cam" + (i % 3)) fail(`frame ${i}: camera ${msg.camera}`);
    if (msg.width !== 160 || msg.height !== 120) fail(`frame ${i}: size ${msg.width}x${msg.height}`);
    if (msg.mask.length !== 20 + (i % 17)) fail(`frame ${i}: mask length ${msg.mask.length}`);
    for (let k = 0; k < msg.mask.length; k++)
      if (msg.mask[k] !== ((k * 7 + i) & 255)) fail(`frame ${i}: mask[${k}] = ${msg.mask[k]}`);
    if (BigInt(rec.publishTime) !== BigInt(msg.capture_time_ns)) fail(`frame ${i}: publish time`);
    sil++;
  } else if (ch.topic === "pomnet/uwb") {
    if (msg.room !== "lab") fail("uwb room " + msg.room);
    if (!/^p[0-3]$/.test(msg.person)) fail("uwb person " + msg.person);
    uwb++;
  }
}
if (!stream.done()) fail("stream reader did not reach the end magic");
if (!sawFooter) fail("no footer");

// 2. Indexed: summary, chunk indexes, statistics.
const handle = await open(path, "r");
const indexed = await McapIndexedReader.Initialize({ readable: new FileHandleReadable(handle), decompressHandlers });
let indexedCount = 0;
for await (const _ of indexed.readMessages({ validateCrcs: true })) indexedCount++;
await handle.close();
const stats = indexed.statistics;
if (!stats) fail("no statistics");
if (Number(stats.messageCount) !== sil + uwb) fail(`statistics ${stats.messageCount} vs ${sil + uwb}`);
if (indexedCount !== sil + uwb) fail(`indexed read ${indexedCount} vs ${sil + uwb}`);
console.log(
  `OK records=${records} chunks=${indexed.chunkIndexes.length} silhouettes=${sil} uwb=${uwb} ` +
    `indexed=${indexedCount} topics=${JSON.stringify(counts)}`,
);
