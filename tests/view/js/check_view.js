#!/usr/bin/env node
// The independent client of tt-view's tests: Foxglove's own libraries (@foxglove/ws-protocol's client,
// @foxglove/omgidl-parser, @foxglove/omgidl-serialization), none of our code.
//
//   node check_view.js compare URL TTCTL COUNT
//       Subscribes to every cdr channel and to json/tt/rig/state, decodes every message with the schema the
//       server advertised, and, once RigStates arrive, runs `TTCTL echo tt/rig/state --count COUNT` beside it
//       (DDS settings from the environment): every RigState both saw (matched by header.seq) must be equal,
//       value for value, and equal to the json channel's. Fails when no sample could be compared.
//   node check_view.js abuse URL
//       Sends malformed and refused messages (unknown op, bad JSON, unknown channel and subscription, a frame
//       over the server's limit, a binary frame of an unknown opcode, an advertise while control is off, a
//       handshake without our subprotocol, a frame over the hard limit); each must get its error (a status of
//       level 2, an HTTP refusal, or the connection closed), and the server must still serve a RigState after.
//   node check_view.js control URL
//       Against tt-view --allow-control: serverInfo offers clientPublish; a RigControl with a request msgjson
//       refuses and a goal without goal_id get their errors; an e-stop is sent, acknowledged, and the json
//       channel then shows the rig in estop.
//
// stdout: one JSON line of counts. Exit 0: all good; 1: a check failed (each on stderr); 2: usage or setup.
"use strict";

const { spawn } = require("child_process");
const WebSocket = require("ws");
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const { parseIDL } = require("@foxglove/omgidl-parser");
const { MessageReader } = require("@foxglove/omgidl-serialization");

const TT_TOPICS = ["tt/rig/description", "tt/plan/goal", "tt/plan/goal_status", "tt/plan/setpoint", "tt/ik/command",
                   "tt/ik/status", "tt/rig/state", "tt/rig/control", "tt/twin/truth", "tt/health"];
const TIMEOUT_MS = 20000;

function fail(code, text) {
  process.stderr.write(`check_view: ${text}\n`);
  process.exit(code);
}

// ---------------------------------------------------------------------------------------- value mapping

// tt::msgjson writes an enum as its enumerator's name in lower case without the type's prefix
// (RIG_MODE_ENABLED -> "enabled"); the CDR decoder gives its number. This maps the number to that name from
// the advertised schema alone.
function enumName(definitions, enumType, value) {
  const module = definitions.find((d) => d.name === enumType);
  const constant = module && module.definitions.find((c) => c.isConstant && c.value === value);
  if (!constant) return value;  // out of range: msgjson writes the number
  const base = enumType.split("::").pop().replace(/([a-z0-9])([A-Z])/g, "$1_$2").toUpperCase() + "_";
  return constant.name.startsWith(base) ? constant.name.slice(base.length).toLowerCase() : constant.name;
}

// A decoded message in msgjson's form: enums as names, typed arrays as arrays, NaN as null, 64-bit integers as
// decimal strings.
function canonical(definitions, typeName, value) {
  const type = definitions.find((d) => d.name === typeName);
  const out = {};
  for (const field of type.definitions) {
    if (field.isConstant) continue;
    const one = (v) => {
      if (field.isComplex) return canonical(definitions, field.type, v);
      if (field.enumType) return enumName(definitions, field.enumType, v);
      if (typeof v === "bigint") return v.toString();
      if (typeof v === "number" && !Number.isFinite(v)) return null;
      return v;
    };
    const v = value[field.name];
    out[field.name] = field.isArray ? Array.from(v, one) : one(v);
  }
  return out;
}

// An echo line with every integer of 16 digits or more kept as a string (JSON.parse would round it).
function parseExact(line) {
  return JSON.parse(line.replace(/([:\[,]\s*)(-?\d{16,})(?=\s*[,\]}])/g, '$1"$2"'));
}

function differences(a, b, path, out) {
  if (Array.isArray(a) || Array.isArray(b)) {
    if (!Array.isArray(a) || !Array.isArray(b) || a.length !== b.length) return void out.push(`${path}: ${JSON.stringify(a)} != ${JSON.stringify(b)}`);
    a.forEach((x, i) => differences(x, b[i], `${path}[${i}]`, out));
  } else if (a !== null && b !== null && typeof a === "object" && typeof b === "object") {
    for (const k of new Set([...Object.keys(a), ...Object.keys(b)])) differences(a[k], b[k], `${path}.${k}`, out);
  } else if (typeof a === "string" || typeof b === "string") {
    if (String(a) !== String(b)) out.push(`${path}: ${JSON.stringify(a)} != ${JSON.stringify(b)}`);
  } else if (!Object.is(a, b)) {
    out.push(`${path}: ${JSON.stringify(a)} != ${JSON.stringify(b)}`);
  }
}

// ------------------------------------------------------------------------------------------------ compare

function checkAdvertised(channels, problems) {
  for (const topic of TT_TOPICS) {
    const cdr = channels.find((c) => c.topic === topic);
    if (!cdr) problems.push(`${topic}: no cdr channel advertised`);
    else if (cdr.encoding !== "cdr" || cdr.schemaEncoding !== "omgidl" || !cdr.schemaName.startsWith("tt::")) {
      problems.push(`${topic}: advertised as ${cdr.encoding}/${cdr.schemaEncoding} ${cdr.schemaName}`);
    }
    const json = channels.find((c) => c.topic === `json/${topic}`);
    if (!json || json.encoding !== "json") problems.push(`json/${topic}: no json channel advertised`);
  }
}

function runEcho(ttctl, count) {
  const lines = new Map();  // seq -> parsed line
  const child = spawn(ttctl, ["echo", "tt/rig/state", "--count", String(count), "--timeout", "10"],
                      { stdio: ["ignore", "pipe", "inherit"] });
  let rest = "";
  child.stdout.on("data", (chunk) => {
    const parts = (rest + chunk.toString()).split("\n");
    rest = parts.pop();
    for (const l of parts) if (l) { const m = parseExact(l); lines.set(String(m.header.seq), m); }
  });
  const done = new Promise((resolve) => child.on("exit", (code) => resolve(code)));
  return { lines, done, child };
}

async function compare(url, ttctl, count) {
  const problems = [];
  const readers = new Map();     // channel id -> {topic, reader, definitions, schemaName}
  const decodedCount = {};
  const cdrStates = new Map();   // seq -> canonical RigState from the cdr channel
  const jsonStates = new Map();  // seq -> RigState from the json channel
  let newestState = 0n;          // the highest RigState seq from the cdr channel
  // The echo starts once tt-view delivers RigStates, so that both see the same stretch of the stream.
  let echo = null;
  let echoStarted;
  const echoRunning = new Promise((resolve) => { echoStarted = resolve; });
  const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
  const subscriptions = new Map();  // subscription id -> channel id
  client.on("error", (e) => fail(1, `connection: ${e.message || e}`));
  client.on("status", (s) => problems.push(`unexpected status from the server: ${s.message}`));
  client.on("advertise", (channels) => {
    checkAdvertised(channels, problems);
    for (const c of channels) {
      if (c.encoding === "cdr") {
        try {
          const definitions = parseIDL(c.schema);
          readers.set(c.id, { topic: c.topic, definitions, schemaName: c.schemaName,
                              reader: new MessageReader(c.schemaName, definitions) });
        } catch (e) {
          problems.push(`${c.topic}: schema ${c.schemaName} does not parse: ${e.message}`);
          continue;
        }
        subscriptions.set(client.subscribe(c.id), c.id);
      } else if (c.topic === "json/tt/rig/state") {
        subscriptions.set(client.subscribe(c.id), c.id);
      }
    }
  });
  client.on("message", ({ subscriptionId, data }) => {
    const channelId = subscriptions.get(subscriptionId);
    const r = readers.get(channelId);
    const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
    if (!r) {  // the json channel
      const m = parseExact(new TextDecoder().decode(bytes));
      jsonStates.set(String(m.header.seq), m);
      return;
    }
    let value;
    try {
      value = r.reader.readMessage(bytes);
    } catch (e) {
      problems.push(`${r.topic}: a message does not decode: ${e.message}`);
      return;
    }
    decodedCount[r.topic] = (decodedCount[r.topic] || 0) + 1;
    if (r.topic === "tt/rig/state") {
      const c = canonical(r.definitions, r.schemaName, value);
      cdrStates.set(String(c.header.seq), c);
      if (value.header.seq > newestState) newestState = value.header.seq;
      if (!echo) echoStarted(echo = runEcho(ttctl, count));
    }
  });

  const timer = setTimeout(() => fail(1, `timed out: echo printed ${echo ? echo.lines.size : "nothing (not started)"}, ` +
                                         `the cdr channel gave ${cdrStates.size} RigStates`), TIMEOUT_MS);
  const echoStatus = await (await echoRunning).done;
  if (echoStatus !== 0) fail(1, `ttctl echo exited with status ${echoStatus}`);
  // The echo is complete; wait for the view to deliver up to its last sample (a client on a loaded machine
  // reads behind the stream), within the overall timeout.
  const lastEchoed = [...echo.lines.keys()].reduce((a, k) => (BigInt(k) > a ? BigInt(k) : a), 0n);
  while (newestState < lastEchoed) await new Promise((resolve) => setTimeout(resolve, 50));
  clearTimeout(timer);
  client.close();

  let withEcho = 0, withJson = 0;
  for (const [seq, c] of cdrStates) {
    if (echo.lines.has(seq)) { ++withEcho; differences(c, echo.lines.get(seq), `seq ${seq} cdr vs echo`, problems); }
    if (jsonStates.has(seq)) { ++withJson; differences(c, jsonStates.get(seq), `seq ${seq} cdr vs json`, problems); }
  }
  if (withEcho === 0) problems.push(`no RigState was seen by both ttctl echo (${echo.lines.size}) and tt-view (${cdrStates.size})`);
  if (withJson === 0) problems.push("no RigState came on both the cdr and the json channel");
  process.stdout.write(JSON.stringify({ compared_with_echo: withEcho, compared_with_json_channel: withJson,
                                        echo_lines: echo.lines.size, decoded: decodedCount }) + "\n");
  if (problems.length > 0) {
    for (const p of problems.slice(0, 40)) process.stderr.write(`check_view: ${p}\n`);
    fail(1, `${problems.length} problem(s)`);
  }
}

// -------------------------------------------------------------------------------------------------- abuse

// A connection whose text and binary messages are queued from the start (a message that arrives with the
// handshake's answer comes before any listener added after `open`).
function open(url, protocols) {
  return new Promise((resolve, reject) => {
    const ws = new WebSocket(url, protocols, { maxPayload: 64 * 1024 * 1024 });
    const conn = { ws, queue: [], waiter: null };
    ws.on("message", (data, binary) => {
      conn.queue.push(binary ? { binary: data } : JSON.parse(data.toString()));
      if (conn.waiter) conn.waiter();
    });
    ws.once("open", () => resolve(conn));
    ws.once("unexpected-response", (_req, res) => reject(new Error(`HTTP ${res.statusCode}`)));
    ws.once("error", reject);
  });
}

// The next message of `conn` that satisfies `want` (earlier ones are dropped), within the timeout.
function next(conn, want, what) {
  return new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`no ${what} within ${TIMEOUT_MS} ms`)), TIMEOUT_MS);
    const look = () => {
      while (conn.queue.length > 0) {
        const m = conn.queue.shift();
        if (!want(m)) continue;
        clearTimeout(timer);
        conn.waiter = null;
        return void resolve(m);
      }
    };
    conn.waiter = look;
    look();
  });
}

async function abuse(url) {
  const problems = [];
  const conn = await open(url, ["foxglove.websocket.v1"]);
  const ws = conn.ws;
  const advertised = await next(conn, (m) => m.op === "advertise", "advertise");
  const state = advertised.channels.find((c) => c.topic === "tt/rig/state");
  const bad = [
    ["unknown op", JSON.stringify({ op: "launchRocket" }), "unknown or unsupported op"],
    ["bad JSON", "{\"op\": \"subscribe\", ", "bad JSON"],
    ["not an object", "[1, 2, 3]", "JSON object"],
    ["unknown channel", JSON.stringify({ op: "subscribe", subscriptions: [{ id: 1, channelId: 424242 }] }), "no channel 424242"],
    ["unknown subscription", JSON.stringify({ op: "unsubscribe", subscriptionIds: [77] }), "no subscription 77"],
    ["huge text frame", JSON.stringify({ op: "subscribe", pad: "x".repeat(1 << 20) }), "over the limit"],
    ["huge binary frame", Buffer.alloc(1 << 20, 1), "over the limit"],
    ["unknown binary opcode", Buffer.from([0x09, 0, 0, 0, 0]), "unsupported binary opcode"],
    ["advertise with control off", JSON.stringify({ op: "advertise", channels: [{ id: 1, topic: "tt/rig/control", encoding: "json", schemaName: "tt::RigControl" }] }), "--allow-control"],
  ];
  let answered = 0;
  for (const [what, message, expected] of bad) {
    const reply = next(conn, (m) => m.op === "status", `status for ${what}`);
    ws.send(message);
    const status = await reply;
    if (status.level !== 2 || !status.message.includes(expected)) {
      problems.push(`${what}: got status level ${status.level} "${status.message}", expected an error with "${expected}"`);
    } else {
      ++answered;
    }
  }
  // Over the hard limit (16 MiB) the frame is not read at all: the connection is closed with 1009.
  const closed = new Promise((resolve) => ws.once("close", (code) => resolve(code)));
  ws.send(Buffer.alloc(17 << 20, 1));
  const code = await closed;
  // 1009 when the close frame arrives before the client has finished sending; 1006 when the server's close of
  // the socket cuts the rest of the frame short. Either way the server ended that connection and goes on.
  if (code !== 1009 && code !== 1006) problems.push(`a 17 MiB frame: close code ${code}, expected 1009 or 1006`);

  let refused = "";
  try {
    (await open(url, ["not.a.protocol"])).ws.close();
  } catch (e) {
    refused = e.message;
  }
  if (!refused.startsWith("HTTP 4")) problems.push(`a handshake without our subprotocol was not refused (${refused || "accepted"})`);

  // Still serving: a new client subscribes and gets a RigState.
  const again = await open(url, ["foxglove.sdk.v1"]);
  await next(again, (m) => m.op === "advertise", "advertise on reconnection");
  const data = next(again, (m) => m.binary !== undefined, "a RigState after the bad messages");
  again.ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 5, channelId: state.id }] }));
  const frame = (await data).binary;
  if (frame[0] !== 0x01 || frame.readUInt32LE(1) !== 5) problems.push("the data frame after the bad messages is malformed");
  again.ws.close();
  process.stdout.write(JSON.stringify({ errors_answered: answered, bad_messages: bad.length, oversize_close_code: code,
                                        handshake_refusal: refused, served_after: frame.length }) + "\n");
  if (problems.length > 0) {
    for (const p of problems) process.stderr.write(`check_view: ${p}\n`);
    fail(1, `${problems.length} problem(s)`);
  }
}

// ------------------------------------------------------------------------------------------------ control

async function control(url) {
  const problems = [];
  const conn = await open(url, ["foxglove.websocket.v1"]);
  const info = await next(conn, (m) => m.op === "serverInfo", "serverInfo");
  if (!(info.capabilities || []).includes("clientPublish")) problems.push("serverInfo does not offer clientPublish");
  const advertised = await next(conn, (m) => m.op === "advertise", "advertise");
  const state = advertised.channels.find((c) => c.topic === "json/tt/rig/state");
  conn.ws.send(JSON.stringify({ op: "advertise", channels: [
    { id: 1, topic: "tt/rig/control", encoding: "json", schemaName: "tt::RigControl" },
    { id: 2, topic: "tt/plan/goal", encoding: "json", schemaName: "tt::Goal" }] }));
  const publish = (channel, message) => {
    const body = Buffer.from(JSON.stringify(message));
    const frame = Buffer.alloc(5 + body.length);
    frame[0] = 0x01;
    frame.writeUInt32LE(channel, 1);
    body.copy(frame, 5);
    conn.ws.send(frame);
  };
  const expectStatus = async (what, level, fragment) => {
    const s = await next(conn, (m) => m.op === "status", `status for ${what}`);
    if (s.level !== level || !s.message.includes(fragment)) {
      problems.push(`${what}: status level ${s.level} "${s.message}", expected level ${level} with "${fragment}"`);
    }
  };
  publish(1, { request: "fly" });
  await expectStatus("a request msgjson refuses", 2, "tt/rig/control");
  publish(2, { kind: "hold" });
  await expectStatus("a goal without goal_id", 2, "goal_id");
  publish(1, { request: "estop", reason: "tt-view test" });
  await expectStatus("an e-stop", 0, "sent on tt/rig/control");
  conn.ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 1, channelId: state.id }] }));
  const decoder = new TextDecoder();
  const estopped = await next(conn, (m) => m.binary !== undefined &&
                                   JSON.parse(decoder.decode(m.binary.subarray(13))).mode === "estop", "a RigState in estop");
  conn.ws.close();
  process.stdout.write(JSON.stringify({ client_publish: true, estop_seen_in: estopped.binary.length }) + "\n");
  if (problems.length > 0) {
    for (const p of problems) process.stderr.write(`check_view: ${p}\n`);
    fail(1, `${problems.length} problem(s)`);
  }
}

const [mode, url, ...rest] = process.argv.slice(2);
if (mode === "compare" && url && rest.length === 2) {
  compare(url, rest[0], Number(rest[1])).catch((e) => fail(1, e.stack || String(e)));
} else if (mode === "abuse" && url) {
  abuse(url).catch((e) => fail(1, e.stack || String(e)));
} else if (mode === "control" && url) {
  control(url).catch((e) => fail(1, e.stack || String(e)));
} else {
  fail(2, "usage: check_view.js compare URL TTCTL COUNT | abuse URL | control URL");
}
