#!/usr/bin/env node
// SPDX-License-Identifier: Apache-2.0
// teleop_record --serve seen by Foxglove's own client library (@foxglove/ws-protocol's
// FoxgloveClient over the `ws` WebSocket) and Foxglove's own decoder for our channels
// (@foxglove/omgidl-parser + @foxglove/omgidl-serialization on the advertised IDL text), not by
// anything of ours. Install with tests/liveview/install.sh.
//
//   node client.mjs watch URL --out OUT.json [--topics a,b] [--max-s S]
//       Subscribes to every advertised channel (or the listed topics), decodes every message with
//       its channel's schema (a json channel's is parsed as JSON), and when the server closes (or after --max-s) writes
//       {serverInfo, channels, statuses, times, messages: {topic: [decoded, ...]}} (64-bit
//       integers as strings). Fails if a message does not decode, arrives on a subscription it
//       did not make, or the server's time goes backwards.
//   node client.mjs stuck URL
//       Subscribes to every channel, then never reads again (its socket paused): a stuck viewer.
//       Prints "stuck: subscribed N" and waits to be killed.
//   node client.mjs hostile URL
//       Bad client input, one case per connection: each must get a status message of level
//       error (or a closed connection where the case is past a bound) while the server keeps
//       serving a well-behaved client. Prints one line per case and exits 0 when all held.
//
// Exit 1 with one line "client.mjs: reason" on any failed expectation, 2 for bad usage.
import { writeFile } from "node:fs/promises";
import process from "node:process";

import wsProtocol from "@foxglove/ws-protocol";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import WebSocket from "ws";

const { FoxgloveClient } = wsProtocol; // a CommonJS package
const SUB = FoxgloveClient.SUPPORTED_SUBPROTOCOL;

class Failed extends Error {}
const check = (ok, reason) => {
  if (!ok) throw new Failed(reason);
};
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

function plain(value) {
  if (typeof value === "bigint") return value.toString();
  if (ArrayBuffer.isView(value)) return Array.from(value, plain);
  if (Array.isArray(value)) return value.map(plain);
  if (value && typeof value === "object") {
    const out = {};
    for (const [k, v] of Object.entries(value)) out[k] = plain(v);
    return out;
  }
  return value;
}

function connect(url, protocols = [SUB]) {
  const ws = new WebSocket(url, protocols, { maxPayload: 256 * 1024 * 1024 });
  const client = new FoxgloveClient({ ws });
  return { ws, client };
}

async function watch(url, outPath, topics, maxS) {
  const { client } = connect(url);
  const out = { serverInfo: null, channels: [], statuses: [], times: 0, lastTime: null,
                messages: {} };
  const readers = new Map(); // subscription id -> {topic, reader}
  let lastTime = 0n;
  let failure = null;
  const fail = (reason) => { failure ??= reason; };
  const closed = new Promise((resolve) => {
    client.on("close", resolve);
    client.on("error", (e) => fail(`websocket error: ${e.message}`));
  });
  client.on("serverInfo", (info) => { out.serverInfo = info; });
  client.on("status", (s) => { out.statuses.push(s); });
  client.on("time", (t) => {
    if (t.timestamp < lastTime) fail(`server time went backwards: ${t.timestamp} < ${lastTime}`);
    lastTime = t.timestamp;
    out.times += 1;
    out.lastTime = t.timestamp.toString();
  });
  client.on("advertise", (channels) => {
    for (const ch of channels) {
      out.channels.push({ id: ch.id, topic: ch.topic, encoding: ch.encoding,
                          schemaName: ch.schemaName, schemaEncoding: ch.schemaEncoding });
      if (topics && !topics.includes(ch.topic)) continue;
      if (ch.encoding === "json" && ch.schemaEncoding === "jsonschema") {
        // A derived channel (the task-space tool frames): its schema and messages are JSON.
        try {
          JSON.parse(ch.schema);
        } catch (e) {
          fail(`channel ${ch.topic}: its schema is not JSON: ${e.message}`);
          continue;
        }
        const id = client.subscribe(ch.id);
        readers.set(id, { topic: ch.topic, json: true });
        out.messages[ch.topic] ??= [];
        continue;
      }
      if (ch.encoding !== "cdr" || ch.schemaEncoding !== "omgidl") {
        fail(`channel ${ch.topic}: encoding ${ch.encoding}/${ch.schemaEncoding}`);
        continue;
      }
      // Subscribed first: the IDL is parsed after, once per schema text, so a slow parse does
      // not delay the subscription.
      const id = client.subscribe(ch.id);
      readers.set(id, { topic: ch.topic, schemaName: ch.schemaName, schema: ch.schema });
      out.messages[ch.topic] ??= [];
    }
    const parsed = new Map();
    for (const r of readers.values()) {
      if (r.reader || r.json) continue;
      if (!parsed.has(r.schema)) parsed.set(r.schema, parseIDL(r.schema));
      r.reader = new MessageReader(r.schemaName, parsed.get(r.schema));
    }
  });
  client.on("message", ({ subscriptionId, timestamp, data }) => {
    const r = readers.get(subscriptionId);
    if (!r) return fail(`message on subscription ${subscriptionId}, which this client never made`);
    try {
      const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
      const decoded = r.json ? JSON.parse(new TextDecoder().decode(bytes))
                             : r.reader.readMessage(bytes);
      decoded.__log_time = timestamp.toString();
      out.messages[r.topic].push(plain(decoded));
    } catch (e) {
      fail(`${r.topic}: message does not decode with its schema: ${e.message}`);
    }
  });
  const timeout = sleep(maxS * 1000).then(() => client.close());
  await Promise.race([closed, timeout]);
  check(failure === null, failure);
  check(out.serverInfo !== null, "no serverInfo");
  await writeFile(outPath, JSON.stringify(out));
  const counts = Object.fromEntries(Object.entries(out.messages).map(([k, v]) => [k, v.length]));
  console.log(JSON.stringify({ channels: out.channels.length, counts, times: out.times }));
  process.exit(0);
}

async function stuck(url) {
  const { ws, client } = connect(url);
  let n = 0;
  client.on("advertise", (channels) => {
    for (const ch of channels) {
      client.subscribe(ch.id);
      n += 1;
    }
    console.log(`stuck: subscribed ${n}`);
    // Once subscribed, never read again: the kernel buffers fill, then the server's queue for
    // this client.
    if (n > 0) setTimeout(() => ws._socket.pause(), 200);
  });
  client.on("error", () => {});
  // A paused socket does not keep node's event loop alive: this does, until the test kills us.
  setInterval(() => {}, 1000);
  await new Promise(() => {});
}

/// One connection: sends `send(ws)` once open, then resolves with what came back when `until(got)`
/// holds, the connection closes, or `ms` passed.
function exchange(url, send, ms = 3000, protocols = [SUB], until = () => false) {
  return new Promise((resolve) => {
    const got = { statuses: [], serverInfo: false, advertise: 0, closeCode: null, refused: null,
                  opened: false };
    const ws = new WebSocket(url, protocols);
    const done = () => { clearTimeout(timer); try { ws.terminate(); } catch {} resolve(got); };
    const timer = setTimeout(done, ms);
    ws.on("unexpected-response", (_req, res) => { got.refused = res.statusCode; done(); });
    ws.on("error", () => {});
    ws.on("open", () => { got.opened = true; });
    ws.on("message", (data, isBinary) => {
      if (isBinary) return;
      const m = JSON.parse(data.toString());
      if (m.op === "serverInfo") got.serverInfo = true;
      if (m.op === "status") got.statuses.push(m);
      if (m.op === "advertise") {
        got.advertise += 1;
        if (got.advertise === 1) send(ws, m);
      }
      if (until(got)) done();
    });
    ws.on("close", (code) => { got.closeCode = code; done(); });
  });
}

function errorStatus(got, pattern) {
  return got.statuses.some((s) => s.level === 2 && pattern.test(s.message));
}

async function hostile(url) {
  const results = [];
  const expect = (name, ok, detail) => {
    results.push(name);
    check(ok, `${name}: ${detail}`);
    console.log(`ok: ${name}`);
  };
  const text = (payload) => (ws) => ws.send(payload);
  const cases = [
    ["garbage JSON", text("{this is not json"), /not valid JSON/],
    ["a JSON array", text("[1,2,3]"), /JSON object/],
    ["no op", text('{"subscriptions": []}'), /string 'op'/],
    ["unknown op", text('{"op": "frobnicate"}'), /unknown op 'frobnicate'/],
    ["an op of a capability not offered", text('{"op": "getParameters", "parameterNames": []}'),
     /capability 'parameters'/],
    ["unknown channel id", text('{"op":"subscribe","subscriptions":[{"id":1,"channelId":99999}]}'),
     /unknown channel id 99999/],
    ["negative and fractional ids",
     text('{"op":"subscribe","subscriptions":[{"id":-1,"channelId":1.5}]}'), /whole numbers/],
    ["string ids", text('{"op":"subscribe","subscriptions":[{"id":"a","channelId":"b"}]}'),
     /whole numbers/],
    ["unsubscribe of an unknown subscription", text('{"op":"unsubscribe","subscriptionIds":[7]}'),
     /unknown subscription id 7/],
    ["a reused subscription id", (ws, adv) => {
      const ch = adv.channels[0]?.id ?? 1;
      ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 5, channelId: ch }] }));
      ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 5, channelId: ch + 1 }] }));
    }, /already in use/],
    ["deep nesting", text("[".repeat(5000) + "]".repeat(5000)), /nested deeper/],
    ["a binary message", (ws) => ws.send(Buffer.from([0x01, 0, 0, 0, 0, 1, 2, 3])),
     /binary opcode 0x01/],
    ["an empty binary message", (ws) => ws.send(Buffer.alloc(0)), /empty binary/],
  ];
  for (const [name, send, pattern] of cases) {
    const got = await exchange(url, send, 10000, [SUB], (g) => errorStatus(g, pattern));
    expect(name, got.serverInfo && errorStatus(got, pattern),
           `no error status matching ${pattern}: ${JSON.stringify(got.statuses)}`);
  }
  {
    const got = await exchange(url, (ws) => ws.send(Buffer.alloc(100 * 1024 * 1024, 0x7b)), 10000);
    // 1009 (too big) when the close frame gets through, 1006 when the server ends the TCP
    // connection under the rest of the 100 MB (the test checks the server's memory).
    expect("a 100 MB message", got.closeCode === 1009 || got.closeCode === 1006,
           `expected the connection closed, got ${got.closeCode}`);
  }
  {
    const got = await exchange(url, (ws) => { for (let i = 0; i < 2000; i++) ws.send("{}"); }, 5000);
    // 1008 (policy) when the close frame gets through; 1006 when the server ends the TCP
    // connection because the client is still flooding after it (the test counts the drop).
    expect("a flood of messages", got.closeCode === 1008 || got.closeCode === 1006,
           `expected the connection closed, got ${got.closeCode}`);
  }
  {
    const got = await exchange(url, () => {}, 10000, []);
    expect("no subprotocol", got.refused === 400, `expected HTTP 400, got ${got.refused}`);
  }
  {
    // A thousand connections at once: some served (up to the bound), the rest refused with
    // HTTP 503 or closed; none left hanging, and the server serves a client afterwards.
    const all = await Promise.all(Array.from({ length: 1000 }, () =>
      exchange(url, () => {}, 8000)));
    const served = all.filter((g) => g.serverInfo).length;
    const refused = all.filter((g) => g.refused === 503).length;
    const other = all.length - served - refused;
    expect("a thousand connections", served >= 1 && served <= 64 && refused >= 900 && other <= 50,
           `served ${served}, refused ${refused}, other ${other}`);
    console.log(`   (served ${served}, refused with 503 ${refused}, other ${other})`);
  }
  await sleep(500);
  {
    const got = await exchange(url, () => {}, 10000, [SUB], (g) => g.serverInfo && g.advertise);
    expect("a client after all that", got.serverInfo && got.advertise >= 1,
           `serverInfo ${got.serverInfo}, advertise ${got.advertise}`);
  }
  console.log(`hostile: ${results.length} cases held`);
  process.exit(0);
}

const USAGE = "usage: node client.mjs watch URL --out OUT.json [--topics a,b] [--max-s S] | " +
              "stuck URL | hostile URL";
async function main() {
  const [mode, url, ...rest] = process.argv.slice(2);
  if (!mode || !url) {
    console.error(USAGE);
    process.exit(2);
  }
  if (mode === "watch") {
    let out;
    let topics;
    let maxS = 120;
    for (let i = 0; i < rest.length; i += 2) {
      if (rest[i] === "--out") out = rest[i + 1];
      else if (rest[i] === "--topics") topics = rest[i + 1].split(",");
      else if (rest[i] === "--max-s") maxS = Number(rest[i + 1]);
      else { console.error(USAGE); process.exit(2); }
    }
    if (!out) { console.error(USAGE); process.exit(2); }
    return watch(url, out, topics, maxS);
  }
  if (mode === "stuck") return stuck(url);
  if (mode === "hostile") return hostile(url);
  console.error(USAGE);
  process.exit(2);
}

main().catch((e) => {
  console.error(`client.mjs: ${e instanceof Failed ? e.message : e.stack ?? e}`);
  process.exit(1);
});
