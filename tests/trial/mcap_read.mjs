// Reads an MCAP file with the reference TypeScript reader (@mcap/core, both
// its stream reader and its indexed reader, CRCs validated) and prints a JSON
// summary for tests/trial/test_trials_mcap.cpp to compare with the LCM log.
//
//   node tests/trial/mcap_read.mjs NPM_PREFIX FILE.mcap
//
// NPM_PREFIX is the folder `npm install --prefix` put @mcap/core in. Times are
// strings (they are u64 nanoseconds); payloads are the messages' text as
// written (JSON.parse would round 64-bit integers).
import { createRequire } from "node:module";
import { readFileSync } from "node:fs";
import { join, resolve } from "node:path";
import { crc32 } from "node:zlib";

const [prefix, file] = process.argv.slice(2);
if (!prefix || !file) {
  console.error("usage: node mcap_read.mjs NPM_PREFIX FILE.mcap");
  process.exit(2);
}
const require = createRequire(join(resolve(prefix), "package.json"));
const { McapStreamReader, McapIndexedReader } = require("@mcap/core");

const bytes = new Uint8Array(readFileSync(file));
const text = new TextDecoder("utf-8", { fatal: true });

function parses(data) {
  try {
    JSON.parse(text.decode(data));
    return true;
  } catch {
    return false;
  }
}
const schemaOut = (s) => ({ id: s.id, name: s.name, encoding: s.encoding, data: text.decode(s.data), parses: parses(s.data) });
const channelOut = (c) => ({
  id: c.id,
  topic: c.topic,
  schema_id: c.schemaId,
  message_encoding: c.messageEncoding,
  metadata: Object.fromEntries(c.metadata),
});

// Messages: [topic, log time, publish time, sequence], payload text of the
// first few per topic, and whether every payload parses as JSON.
function collector() {
  return { messages: [], payloads: {}, counts: {}, all_parse: true };
}
function add(out, topic, m) {
  out.messages.push([topic, m.logTime.toString(), m.publishTime.toString(), m.sequence]);
  out.counts[topic] = (out.counts[topic] ?? 0) + 1;
  const ok = parses(m.data);
  if (!ok) out.all_parse = false;
  const p = (out.payloads[topic] ??= []);
  if (p.length < 3) p.push(ok ? text.decode(m.data) : null);
}

// ---- stream reader: every record front to back ----------------------------
const stream = { ...collector(), schemas: [], channels: [], metadata: {}, records: {} };
{
  const reader = new McapStreamReader({ validateCrcs: true });
  reader.append(bytes);
  const channels = new Map();
  for (let r; (r = reader.nextRecord()); ) {
    stream.records[r.type] = (stream.records[r.type] ?? 0) + 1;
    if (r.type === "Header") stream.header = { profile: r.profile, library: r.library };
    else if (r.type === "Schema") stream.schemas.push(schemaOut(r));
    else if (r.type === "Channel") {
      channels.set(r.id, r);
      stream.channels.push(channelOut(r));
    } else if (r.type === "Message") add(stream, channels.get(r.channelId).topic, r);
    else if (r.type === "Metadata") stream.metadata[r.name] = Object.fromEntries(r.metadata);
    else if (r.type === "DataEnd") stream.data_section_crc = r.dataSectionCrc;
  }
  stream.done = reader.done();
}

// ---- indexed reader: footer, summary, chunk and message indexes -----------
const indexed = { ...collector(), metadata: {} };
{
  const readable = {
    size: async () => BigInt(bytes.length),
    read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
  };
  const reader = await McapIndexedReader.Initialize({ readable });
  indexed.header = { profile: reader.header.profile, library: reader.header.library };
  indexed.schemas = [...reader.schemasById.values()].map(schemaOut);
  indexed.channels = [...reader.channelsById.values()].map(channelOut);
  const st = reader.statistics;
  const topicOf = (id) => reader.channelsById.get(id).topic;
  indexed.statistics = {
    message_count: st.messageCount.toString(),
    schema_count: st.schemaCount,
    channel_count: st.channelCount,
    metadata_count: st.metadataCount,
    chunk_count: st.chunkCount,
    message_start_time: st.messageStartTime.toString(),
    message_end_time: st.messageEndTime.toString(),
    channel_message_counts: Object.fromEntries(
      [...st.channelMessageCounts].map(([id, n]) => [topicOf(id), n.toString()]),
    ),
  };
  indexed.chunk_indexes = reader.chunkIndexes.length;
  indexed.metadata_indexes = reader.metadataIndexes.length;
  for await (const m of reader.readMessages()) add(indexed, topicOf(m.channelId), m);
  for await (const md of reader.readMetadata()) indexed.metadata[md.name] = Object.fromEntries(md.metadata);
  // The data section's CRC (the readers do not check it): every byte before
  // the Data End record, which ends right where the summary starts.
  const dataEnd = Number(reader.footer.summaryStart) - 13;
  indexed.data_section_crc_ok = crc32(bytes.subarray(0, dataEnd)) === stream.data_section_crc;
}

console.log(JSON.stringify({ stream, indexed }));
