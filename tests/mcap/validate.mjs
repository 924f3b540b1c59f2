#!/usr/bin/env node
// Independent check of an MCAP file with the MCAP reference TypeScript reader (@mcap/core,
// @mcap/nodejs; @mcap/support for the zstd/lz4 decompressors). Install with tests/mcap/install.sh.
//
//   node tests/mcap/validate.mjs FILE [--expect-counts topic=N,...] [--recovered]
//
// Default (a closed file): McapIndexedReader over a FileHandleReadable reads the footer and the
// summary (checking the summary CRC), then every message through the chunk indexes with chunk
// CRCs validated; the Statistics must match the messages actually read, the chunk indexes must
// point at Chunk records with matching sizes, the summary offsets at their groups, and the Data
// End CRC must match the data section. McapStreamReader then parses every record of the file
// front to back and must reach the footer with the same message count.
// --recovered (a truncated recording): McapStreamReader over the bytes, chunk CRCs validated; a
// missing summary/footer is accepted, every record before the cut must parse, and every message
// must follow its Channel record.
//
// Prints a JSON summary (topics, counts, time range) and exits 0; on any inconsistency prints
// one line "validate.mjs: FILE: reason" to stderr and exits 1 (2 for bad usage).
import { open, readFile } from "node:fs/promises";
import process from "node:process";

import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { FileHandleReadable } from "@mcap/nodejs";
import { loadDecompressHandlers } from "@mcap/support";

const USAGE = "usage: node validate.mjs FILE [--expect-counts topic=N,...] [--recovered]";

class Invalid extends Error {}
const check = (ok, reason) => {
  if (!ok) throw new Invalid(reason);
};

function parseArgs(argv) {
  const args = { file: undefined, expect: undefined, recovered: false };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    if (a === "--recovered") {
      args.recovered = true;
    } else if (a === "--expect-counts" && i + 1 < argv.length) {
      args.expect = new Map();
      for (const item of argv[++i].split(",").filter((s) => s.length > 0)) {
        const eq = item.lastIndexOf("=");
        if (eq <= 0 || !/^\d+$/.test(item.slice(eq + 1))) return undefined;
        args.expect.set(item.slice(0, eq), BigInt(item.slice(eq + 1)));
      }
    } else if (!a.startsWith("--") && args.file === undefined) {
      args.file = a;
    } else {
      return undefined;
    }
  }
  return args.file === undefined ? undefined : args;
}

// CRC32 (IEEE, reflected 0xEDB88320), as the spec uses; written here so that the data section
// check does not depend on the library under test.
const CRC_TABLE = (() => {
  const t = new Uint32Array(256);
  for (let i = 0; i < 256; i++) {
    let c = i;
    for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
    t[i] = c >>> 0;
  }
  return t;
})();
function crc32(bytes) {
  let c = 0xffffffff;
  for (let i = 0; i < bytes.length; i++) c = CRC_TABLE[(c ^ bytes[i]) & 0xff] ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}

const u64 = (bytes, at) => new DataView(bytes.buffer, bytes.byteOffset).getBigUint64(Number(at), true);

class Tally {
  constructor() {
    this.byChannel = new Map();
    this.total = 0n;
    this.start = undefined;
    this.end = undefined;
  }
  add(message) {
    this.byChannel.set(message.channelId, (this.byChannel.get(message.channelId) ?? 0n) + 1n);
    this.total += 1n;
    const t = message.logTime;
    if (this.start === undefined || t < this.start) this.start = t;
    if (this.end === undefined || t > this.end) this.end = t;
  }
  byTopic(channels) {
    const topics = new Map();
    for (const [id, n] of this.byChannel) {
      const topic = channels.get(id).topic;
      topics.set(topic, (topics.get(topic) ?? 0n) + n);
    }
    return topics;
  }
}

async function validateIndexed(file, bytes, decompressHandlers) {
  const MAGIC = [0x89, 0x4d, 0x43, 0x41, 0x50, 0x30, 0x0d, 0x0a];
  check(bytes.length > 0, "empty file");
  const tail = bytes.subarray(Math.max(0, bytes.length - 8));
  check(tail.length === 8 && MAGIC.every((b, i) => tail[i] === b),
    "no trailing magic: the file was not closed (a truncated recording? use --recovered)");
  const handle = await open(file, "r");
  let reader;
  const tally = new Tally();
  try {
    reader = await McapIndexedReader.Initialize({
      readable: new FileHandleReadable(handle),
      decompressHandlers,
    });
    for await (const m of reader.readMessages({ validateCrcs: true })) {
      check(reader.channelsById.has(m.channelId), `message on channel ${m.channelId}, not in the summary`);
      tally.add(m);
    }
  } finally {
    await handle.close();
  }

  const st = reader.statistics;
  check(st !== undefined, "the summary has no Statistics record");
  const said = (what, a, b) => check(a === b, `Statistics ${what} is ${a} but the file has ${b}`);
  said("message_count", st.messageCount, tally.total);
  said("channel_count", st.channelCount, reader.channelsById.size);
  said("schema_count", st.schemaCount, reader.schemasById.size);
  said("chunk_count", st.chunkCount, reader.chunkIndexes.length);
  if (tally.total > 0n) {
    said("message_start_time", st.messageStartTime, tally.start);
    said("message_end_time", st.messageEndTime, tally.end);
  }
  for (const [id, n] of st.channelMessageCounts) {
    said(`channel_message_counts[${id}]`, n, tally.byChannel.get(id) ?? 0n);
  }
  for (const [id, n] of tally.byChannel) {
    said(`channel_message_counts[${id}]`, st.channelMessageCounts.get(id) ?? 0n, n);
  }
  for (const ch of reader.channelsById.values()) {
    check(ch.schemaId === 0 || reader.schemasById.has(ch.schemaId),
      `channel ${ch.id} refers to schema ${ch.schemaId}, not in the summary`);
  }

  // Chunk Index records point at Chunk records, their Message Index records follow the chunk.
  let previousEnd = 0n;
  for (const ci of reader.chunkIndexes) {
    const at = ci.chunkStartOffset;
    check(at >= previousEnd, `chunk index at ${at} overlaps the previous chunk`);
    check(bytes[Number(at)] === 0x06, `chunk index points at ${at}, which is not a Chunk record`);
    check(u64(bytes, at + 1n) + 9n === ci.chunkLength, `chunk at ${at}: chunk_length mismatch`);
    let next = at + ci.chunkLength;
    for (const [channel, offset] of [...ci.messageIndexOffsets].sort((a, b) => (a[1] < b[1] ? -1 : 1))) {
      check(offset === next, `chunk at ${at}: message index for channel ${channel} is not back to back`);
      check(bytes[Number(offset)] === 0x07, `chunk at ${at}: message index offset ${offset} is not a Message Index`);
      next = offset + 9n + u64(bytes, offset + 1n);
    }
    check(next - (at + ci.chunkLength) === ci.messageIndexLength, `chunk at ${at}: message_index_length mismatch`);
    check(ci.messageStartTime <= ci.messageEndTime, `chunk at ${at}: start time after end time`);
    previousEnd = next;
  }
  // Summary Offset records point at groups of records with their opcode.
  for (const so of reader.summaryOffsetsByOpcode.values()) {
    let p = so.groupStart;
    while (p < so.groupStart + so.groupLength) {
      check(bytes[Number(p)] === so.groupOpcode, `summary offset group 0x${so.groupOpcode.toString(16)} has a foreign record at ${p}`);
      p += 9n + u64(bytes, p + 1n);
    }
    check(p === so.groupStart + so.groupLength, `summary offset group 0x${so.groupOpcode.toString(16)} length mismatch`);
  }
  // Data End: CRC32 of every byte from the start of the file to the Data End record.
  const dataEnd = Number(reader.dataEndOffset);
  if (reader.dataSectionCrc) {
    const computed = crc32(bytes.subarray(0, dataEnd));
    check(computed === reader.dataSectionCrc,
      `data section CRC mismatch (Data End says ${reader.dataSectionCrc}, computed ${computed})`);
  }

  // Every record, front to back, parses and the stream reaches the footer.
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  stream.append(bytes);
  let streamed = 0n;
  for (let r; (r = stream.nextRecord()) !== undefined; ) {
    if (r.type === "Message") streamed += 1n;
  }
  check(stream.done(), "the stream reader did not reach the footer");
  check(streamed === tally.total, `the stream reader found ${streamed} messages, the index ${tally.total}`);

  return {
    mode: "indexed",
    profile: reader.header.profile,
    library: reader.header.library,
    chunks: reader.chunkIndexes.length,
    compression: [...new Set(reader.chunkIndexes.map((c) => c.compression))],
    tally,
    channels: reader.channelsById,
  };
}

function validateRecovered(bytes, decompressHandlers) {
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  stream.append(bytes);
  const channels = new Map();
  const schemas = new Map();
  const tally = new Tally();
  let header;
  let dataEnd = false;
  for (let r; (r = stream.nextRecord()) !== undefined; ) {
    switch (r.type) {
      case "Header":
        header = r;
        break;
      case "Schema":
        schemas.set(r.id, r);
        break;
      case "Channel":
        check(r.schemaId === 0 || schemas.has(r.schemaId), `channel ${r.id} before its schema ${r.schemaId}`);
        channels.set(r.id, r);
        break;
      case "Message":
        check(channels.has(r.channelId), `message on channel ${r.channelId} before its Channel record`);
        tally.add(r);
        break;
      case "DataEnd":
        dataEnd = true;
        break;
      default:
        break;
    }
  }
  check(header !== undefined, "no Header record");
  return {
    mode: "recovered",
    profile: header.profile,
    library: header.library,
    complete: stream.done(),
    data_end: dataEnd,
    unparsed_tail_bytes: stream.bytesRemaining(),
    tally,
    channels,
  };
}

async function main() {
  const args = parseArgs(process.argv.slice(2));
  if (args === undefined) {
    console.error(USAGE);
    process.exit(2);
  }
  try {
    const bytes = new Uint8Array(await readFile(args.file));
    const decompressHandlers = await loadDecompressHandlers();
    const result = args.recovered
      ? validateRecovered(bytes, decompressHandlers)
      : await validateIndexed(args.file, bytes, decompressHandlers);
    const topics = result.tally.byTopic(result.channels);
    if (args.expect !== undefined) {
      for (const [topic, n] of args.expect) {
        const got = topics.get(topic) ?? 0n;
        check(got === n, `topic ${topic} has ${got} messages, expected ${n}`);
      }
      for (const [topic, n] of topics) {
        check(args.expect.has(topic), `unexpected topic ${topic} (${n} messages)`);
      }
    }
    const { tally, channels, ...rest } = result;
    console.log(JSON.stringify({
      file: args.file,
      ...rest,
      messages: Number(tally.total),
      topics: Object.fromEntries([...topics].map(([t, n]) => [t, Number(n)])),
      start_ns: tally.start?.toString() ?? null,
      end_ns: tally.end?.toString() ?? null,
    }));
  } catch (e) {
    const reason = (e instanceof Error ? e.message : String(e)).replace(/\s+/g, " ").trim();
    console.error(`validate.mjs: ${args.file}: ${reason}`);
    process.exit(1);
  }
}

await main();
