#!/usr/bin/env node
// Reads tt-view's page probe (<output id="probe">) from a running Chromium over its DevTools protocol, in real
// time (a --virtual-time-budget run has a virtual clock, useless for latencies).
//
//   node page_probe.js DEVTOOLS_PORT SECONDS [SCREENSHOT.png]
//
// Waits SECONDS, then prints the probe's JSON on stdout (and writes a screenshot of the page, when asked).
// Exit 1 when there is no page or no probe.
"use strict";

const WebSocket = require("ws");

const fs = require("fs");

const [port, seconds, screenshot] = process.argv.slice(2);
if (!(Number(port) > 0) || !(Number(seconds) > 0)) {
  process.stderr.write("usage: page_probe.js DEVTOOLS_PORT SECONDS\n");
  process.exit(2);
}

async function main() {
  await new Promise((resolve) => setTimeout(resolve, Number(seconds) * 1000));
  const targets = await (await fetch(`http://127.0.0.1:${port}/json/list`)).json();
  const page = targets.find((t) => t.type === "page");
  if (!page) throw new Error("no page in Chromium");
  const ws = new WebSocket(page.webSocketDebuggerUrl);
  await new Promise((resolve, reject) => { ws.once("open", resolve); ws.once("error", reject); });
  let nextId = 0;
  const call = (method, params) => new Promise((resolve) => {
    const id = ++nextId;
    const onMessage = (data) => {
      const m = JSON.parse(data.toString());
      if (m.id !== id) return;
      ws.off("message", onMessage);
      resolve(m);
    };
    ws.on("message", onMessage);
    ws.send(JSON.stringify({ id, method, params }));
  });
  const reply = await call("Runtime.evaluate",
                           { expression: "document.getElementById('probe').textContent", returnByValue: true });
  if (screenshot) {
    const shot = await call("Page.captureScreenshot", { format: "png" });
    fs.writeFileSync(screenshot, Buffer.from(shot.result.data, "base64"));
  }
  ws.close();
  const text = reply.result && reply.result.result && reply.result.result.value;
  if (!text) throw new Error(`no probe on the page: ${JSON.stringify(reply).slice(0, 300)}`);
  process.stdout.write(text + "\n");
}

main().catch((e) => { process.stderr.write(`page_probe: ${e.message}\n`); process.exit(1); });
