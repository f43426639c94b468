#!/usr/bin/env node
// A client that stops reading: for bench/RESULTS.md ("Live view", slow client). Subscribes to every channel,
// stops reading its socket after 0.5 s, resumes after 16 s, and prints how it was closed.
//
//   node slow_client.js URL
"use strict";

const WebSocket = require("ws");

const ws = new WebSocket(process.argv[2], ["foxglove.websocket.v1"]);
let received = 0;
ws.on("message", (data, binary) => {
  if (binary) return void ++received;
  const m = JSON.parse(data.toString());
  if (m.op !== "advertise") return;
  ws.send(JSON.stringify({ op: "subscribe", subscriptions: m.channels.map((c, i) => ({ id: i + 1, channelId: c.id })) }));
  setTimeout(() => { console.log(`pausing after ${received} messages`); ws._socket.pause(); }, 500);
  setTimeout(() => { console.log("resuming"); ws._socket.resume(); }, 16000);
});
ws.on("close", (code, reason) => {
  console.log(`closed ${code} "${reason}" after ${received} messages`);
  process.exit(0);
});
setTimeout(() => { console.log(`not closed after 25 s (${received} messages)`); process.exit(1); }, 25000);
