#!/usr/bin/env node
// SPDX-License-Identifier: Apache-2.0
// Independent check of an MCAP file with the MCAP reference TypeScript reader (@mcap/core,
// @mcap/nodejs; @mcap/support for the zstd/lz4 decompressors). Install with tests/mcap/install.sh.
//
//   node tests/mcap/validate.mjs FILE [--expect-counts topic=N,...] [--recovered]
//                                     [--decode-every K --decode-out OUT.json]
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
// --decode-every K: every message whose channel is `cdr` with an `omgidl` schema is decoded
// with that schema's own text (@foxglove/omgidl-parser + @foxglove/omgidl-serialization, not
// the recorder's code); a message that does not decode fails the check. Every K-th message of
// each topic (0, K, 2K, ...) is written, decoded, to --decode-out as {topic: [message, ...]}
// (64-bit integers as strings, arrays as lists), for the caller to compare with what the
// nodes logged. A `json` channel with a `jsonschema` schema (the derived tool frames) is parsed as
// JSON, message and schema, and kept the same way.
//
// Prints a JSON summary (topics, counts, time range) and exits 0; on any inconsistency prints
// one line "validate.mjs: FILE: reason" to stderr and exits 1 (2 for bad usage).
import { open, readFile, writeFile } from "node:fs/promises";
import process from "node:process";

import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { FileHandleReadable } from "@mcap/nodejs";
import { loadDecompressHandlers } from "@mcap/support";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";

const USAGE =
  "usage: node validate.mjs FILE [--expect-counts topic=N,...] [--recovered] " +
  "[--decode-every K --decode-out OUT.json]";

class Invalid extends Error {}
const check = (ok, reason) => {
  if (!ok) throw new Invalid(reason);
};

function parseArgs(argv) {
  const args = { file: undefined, expect: undefined, recovered: false, every: 0, out: undefined };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    if (a === "--recovered") {
      args.recovered = true;
    } else if (a === "--decode-every" && i + 1 < argv.length && /^[1-9]\d*$/.test(argv[i + 1])) {
      args.every = Number(argv[++i]);
    } else if (a === "--decode-out" && i + 1 < argv.length) {
      args.out = argv[++i];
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
  if ((args.every > 0) !== (args.out !== undefined)) return undefined;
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

/// Decodes CDR messages with their channel's OMG IDL schema; keeps every K-th per topic.
class Decoder {
  constructor(every, schemas, channels) {
    this.every = every;
    this.schemas = schemas;
    this.channels = channels;
    this.readers = new Map();
    this.seen = new Map();
    this.kept = {};
    this.decoded = 0;
  }
  add(message) {
    if (this.every === 0) return;
    const channel = this.channels.get(message.channelId);
    const schema = this.schemas.get(channel.schemaId);
    if (channel.messageEncoding === "json" && schema !== undefined &&
        schema.encoding === "jsonschema") {
      // A derived channel (the tool frames): its messages must be JSON, its schema too.
      let value;
      try {
        JSON.parse(new TextDecoder().decode(schema.data));
        value = JSON.parse(new TextDecoder().decode(message.data));
      } catch (e) {
        throw new Invalid(`a ${channel.topic} message (sequence ${message.sequence}) or its ` +
          `schema ${schema.name} is not JSON: ${e.message}`);
      }
      this.keep(channel.topic, value);
      return;
    }
    if (channel.messageEncoding !== "cdr" || schema === undefined || schema.encoding !== "omgidl") {
      return;
    }
    let reader = this.readers.get(schema.id);
    if (reader === undefined) {
      try {
        reader = new MessageReader(schema.name, parseIDL(new TextDecoder().decode(schema.data)));
      } catch (e) {
        throw new Invalid(`schema ${schema.id} (${schema.name}) does not parse as OMG IDL: ${e.message}`);
      }
      this.readers.set(schema.id, reader);
    }
    let value;
    try {
      value = reader.readMessage(message.data);
    } catch (e) {
      throw new Invalid(`a ${channel.topic} message (sequence ${message.sequence}) does not decode ` +
        `with its schema ${schema.name}: ${e.message}`);
    }
    this.keep(channel.topic, value);
  }
  keep(topic, value) {
    this.decoded += 1;
    const index = this.seen.get(topic) ?? 0;
    this.seen.set(topic, index + 1);
    if (index % this.every === 0) (this.kept[topic] ??= []).push(value);
  }
  json() {
    return JSON.stringify(this.kept, (_, x) =>
      typeof x === "bigint" ? x.toString() : ArrayBuffer.isView(x) ? Array.from(x) : x);
  }
}

async function validateIndexed(file, bytes, decompressHandlers, every) {
  const MAGIC = [0x89, 0x4d, 0x43, 0x41, 0x50, 0x30, 0x0d, 0x0a];
  check(bytes.length > 0, "empty file");
  const tail = bytes.subarray(Math.max(0, bytes.length - 8));
  check(tail.length === 8 && MAGIC.every((b, i) => tail[i] === b),
    "no trailing magic: the file was not closed (a truncated recording? use --recovered)");
  const handle = await open(file, "r");
  let reader;
  const tally = new Tally();
  let decoder;
  try {
    reader = await McapIndexedReader.Initialize({
      readable: new FileHandleReadable(handle),
      decompressHandlers,
    });
    decoder = new Decoder(every, reader.schemasById, reader.channelsById);
    for await (const m of reader.readMessages({ validateCrcs: true })) {
      check(reader.channelsById.has(m.channelId), `message on channel ${m.channelId}, not in the summary`);
      tally.add(m);
      decoder.add(m);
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
    decoder,
    channels: reader.channelsById,
  };
}

function validateRecovered(bytes, decompressHandlers, every) {
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  stream.append(bytes);
  const channels = new Map();
  const schemas = new Map();
  const tally = new Tally();
  const decoder = new Decoder(every, schemas, channels);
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
        decoder.add(r);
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
    decoder,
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
      ? validateRecovered(bytes, decompressHandlers, args.every)
      : await validateIndexed(args.file, bytes, decompressHandlers, args.every);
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
    const { tally, channels, decoder, ...rest } = result;
    if (args.out !== undefined) await writeFile(args.out, decoder.json());
    console.log(JSON.stringify({
      file: args.file,
      ...rest,
      messages: Number(tally.total),
      topics: Object.fromEntries([...topics].map(([t, n]) => [t, Number(n)])),
      start_ns: tally.start?.toString() ?? null,
      end_ns: tally.end?.toString() ?? null,
      decoded: decoder.decoded,
    }));
  } catch (e) {
    const reason = (e instanceof Error ? e.message : String(e)).replace(/\s+/g, " ").trim();
    console.error(`validate.mjs: ${args.file}: ${reason}`);
    process.exit(1);
  }
}

await main();
