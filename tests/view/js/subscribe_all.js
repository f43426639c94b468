#!/usr/bin/env node
// Load for tt-view's measurements (bench/RESULTS.md, "Live view"): N Foxglove WebSocket clients, each
// subscribed to every advertised channel (cdr and json), counting what they receive, for S seconds.
//
//   node subscribe_all.js URL N S
//
// stdout: one JSON line {"clients":N,"seconds":S,"messages":total,"bytes":total,"per_client_msg_s":[...]}.
"use strict";

const WebSocket = require("ws");
const { FoxgloveClient } = require("@foxglove/ws-protocol");

const [url, n, seconds] = process.argv.slice(2);
if (!url || !(Number(n) > 0) || !(Number(seconds) > 0)) {
  process.stderr.write("usage: subscribe_all.js URL N SECONDS\n");
  process.exit(2);
}

const counts = [];
const clients = [];
for (let i = 0; i < Number(n); ++i) {
  const count = { messages: 0, bytes: 0, status: 0 };
  counts.push(count);
  const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
  client.on("advertise", (channels) => channels.forEach((c) => client.subscribe(c.id)));
  client.on("message", ({ data }) => { count.messages += 1; count.bytes += data.byteLength; });
  client.on("status", () => { count.status += 1; });
  client.on("error", (e) => { process.stderr.write(`client ${i}: ${e.message || e}\n`); process.exit(1); });
  clients.push(client);
}

setTimeout(() => {
  const s = Number(seconds);
  process.stdout.write(JSON.stringify({
    clients: counts.length, seconds: s,
    messages: counts.reduce((a, c) => a + c.messages, 0), bytes: counts.reduce((a, c) => a + c.bytes, 0),
    statuses: counts.reduce((a, c) => a + c.status, 0),
    per_client_msg_s: counts.map((c) => Math.round(c.messages / s)),
  }) + "\n");
  clients.forEach((c) => c.close());
  process.exit(0);
}, Number(seconds) * 1000);
