#!/usr/bin/env node
// The independent reader of tt-record's tests: Foxglove's own libraries (@mcap/core, @foxglove/omgidl-parser,
// @foxglove/omgidl-serialization), none of our code. Reads FILE twice (the indexed reader through the summary
// and chunk indexes, and the streaming reader through every record with CRC checks), decodes every message of
// every channel with the schema recorded in the file, and, given EXPECTED.json (written by the C++ test: for
// each topic, the published values in order), compares every decoded value with what was published.
//
//   node check_mcap.js FILE [EXPECTED.json]
//
// stdout: one JSON line {"channels":N,"messages":N,"per_topic":{...}}. Exit 0: all good; 1: a value or count
// differs (each difference on stderr); 2: the file cannot be read or decoded.
"use strict";

const fs = require("fs");
const { McapIndexedReader, McapStreamReader } = require("@mcap/core");
const { parseIDL } = require("@foxglove/omgidl-parser");
const { MessageReader } = require("@foxglove/omgidl-serialization");
const fzstd = require("fzstd");
const lz4js = require("lz4js");

const decompressHandlers = {
  zstd: (buffer, size) => {
    const out = fzstd.decompress(buffer, new Uint8Array(Number(size)));
    return out;
  },
  lz4: (buffer, size) => Uint8Array.from(lz4js.decompress(buffer, Number(size))),
};

function fail(code, text) {
  process.stderr.write(`check_mcap: ${text}\n`);
  process.exit(code);
}

// Deep comparison of a decoded value with the expected JSON value. 64-bit integers come back as BigInt and are
// written as decimal strings in the JSON; doubles must be equal bit for bit (JSON carries 17 digits).
function compare(decoded, expected, path, out) {
  if (typeof decoded === "bigint") {
    if (decoded.toString() !== String(expected)) out.push(`${path}: ${decoded} != ${expected}`);
    return;
  }
  if (ArrayBuffer.isView(decoded)) decoded = Array.from(decoded);
  if (Array.isArray(expected)) {
    if (!Array.isArray(decoded)) return void out.push(`${path}: not an array`);
    if (decoded.length !== expected.length) {
      return void out.push(`${path}: length ${decoded.length} != ${expected.length}`);
    }
    expected.forEach((e, i) => compare(decoded[i], e, `${path}[${i}]`, out));
    return;
  }
  if (expected !== null && typeof expected === "object") {
    if (decoded === null || typeof decoded !== "object") return void out.push(`${path}: not a struct`);
    for (const key of Object.keys(expected)) {
      if (!(key in decoded)) out.push(`${path}.${key}: missing`);
      else compare(decoded[key], expected[key], `${path}.${key}`, out);
    }
    for (const key of Object.keys(decoded)) {
      if (!(key in expected)) out.push(`${path}.${key}: not expected`);
    }
    return;
  }
  if (typeof expected === "string" && typeof decoded === "number") {
    // a 64-bit integer that the decoder returned as a Number (only safe when exact)
    if (String(decoded) !== expected) out.push(`${path}: ${decoded} != ${expected}`);
    return;
  }
  if (!Object.is(decoded, expected)) out.push(`${path}: ${JSON.stringify(decoded)} != ${JSON.stringify(expected)}`);
}

async function main() {
  const [file, expectedFile] = process.argv.slice(2);
  if (!file) fail(2, "usage: check_mcap.js FILE [EXPECTED.json]");
  let bytes;
  try {
    bytes = fs.readFileSync(file);
  } catch (e) {
    fail(2, `cannot read ${file}: ${e.message}`);
  }

  // 1. Streaming reader: every record, CRCs checked.
  const streamed = [];
  const schemas = new Map();
  const channels = new Map();
  try {
    const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
    stream.append(bytes);
    let record;
    while ((record = stream.nextRecord()) !== undefined) {
      if (record.type === "Schema") schemas.set(record.id, record);
      else if (record.type === "Channel") channels.set(record.id, record);
      else if (record.type === "Message") streamed.push(record);
    }
    if (!stream.done()) fail(2, `${file}: truncated (the streaming reader did not reach the end magic)`);
  } catch (e) {
    fail(2, `${file}: ${e.message}`);
  }

  // 2. Indexed reader: summary, chunk indexes, message indexes.
  let indexed;
  const viaIndex = [];
  try {
    indexed = await McapIndexedReader.Initialize({
      readable: {
        size: async () => BigInt(bytes.length),
        read: async (offset, size) => new Uint8Array(bytes.buffer, bytes.byteOffset + Number(offset), Number(size)),
      },
      decompressHandlers,
    });
    for await (const m of indexed.readMessages({ validateCrcs: true })) viaIndex.push(m);
  } catch (e) {
    fail(2, `${file}: indexed reader: ${e.message}`);
  }
  if (viaIndex.length !== streamed.length) {
    fail(2, `${file}: the index lists ${viaIndex.length} messages, the data section holds ${streamed.length}`);
  }
  if (indexed.statistics && Number(indexed.statistics.messageCount) !== streamed.length) {
    fail(2, `${file}: statistics count ${indexed.statistics.messageCount}, the file holds ${streamed.length}`);
  }

  // 3. Decode every message with the schema the file carries.
  const readers = new Map();
  for (const [id, channel] of channels) {
    const schema = schemas.get(channel.schemaId);
    if (!schema) fail(2, `channel ${channel.topic}: schema ${channel.schemaId} missing`);
    if (schema.encoding !== "omgidl" || channel.messageEncoding !== "cdr") {
      fail(2, `channel ${channel.topic}: encoding ${schema.encoding}/${channel.messageEncoding}, expected omgidl/cdr`);
    }
    try {
      const definitions = parseIDL(new TextDecoder().decode(schema.data));
      readers.set(id, new MessageReader(schema.name, definitions));
    } catch (e) {
      fail(2, `channel ${channel.topic}: schema ${schema.name} does not parse: ${e.message}`);
    }
  }
  const decoded = new Map();  // topic -> [values]
  for (const m of streamed) {
    const channel = channels.get(m.channelId);
    if (!channel) fail(2, `message on unknown channel ${m.channelId}`);
    let value;
    try {
      value = readers.get(m.channelId).readMessage(m.data);
    } catch (e) {
      fail(2, `${channel.topic} #${m.sequence}: does not decode: ${e.message}`);
    }
    if (!decoded.has(channel.topic)) decoded.set(channel.topic, []);
    decoded.get(channel.topic).push(value);
  }

  const perTopic = {};
  for (const [topic, values] of decoded) perTopic[topic] = values.length;
  const firstTopic = streamed.length > 0 ? channels.get(streamed[0].channelId).topic : null;
  process.stdout.write(JSON.stringify({ channels: channels.size, messages: streamed.length, first_topic: firstTopic,
                                        per_topic: perTopic }) + "\n");

  if (!expectedFile) return;
  const expected = JSON.parse(fs.readFileSync(expectedFile, "utf8"));
  const differences = [];
  for (const [topic, values] of Object.entries(expected.topics)) {
    const got = decoded.get(topic) || [];
    if (got.length !== values.length) {
      differences.push(`${topic}: ${got.length} messages decoded, ${values.length} published`);
      continue;
    }
    values.forEach((v, i) => compare(got[i], v, `${topic}[${i}]`, differences));
  }
  for (const topic of decoded.keys()) {
    if (!(topic in expected.topics)) differences.push(`${topic}: recorded but nothing was published`);
  }
  if (expected.first_topic && firstTopic !== expected.first_topic) {
    differences.push(`first message is on ${firstTopic}, expected ${expected.first_topic}`);
  }
  if (differences.length > 0) {
    for (const d of differences.slice(0, 50)) process.stderr.write(`check_mcap: ${d}\n`);
    fail(1, `${differences.length} difference(s) between the recording and what was published`);
  }
}

main().catch((e) => fail(2, e.stack || String(e)));
