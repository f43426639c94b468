#!/usr/bin/env node
// Reads tt-view's page probe (<output id="probe">) from a running Chromium over its DevTools protocol, in real
// time (a --virtual-time-budget run has a virtual clock, useless for latencies and for counting samples).
//
//   node page_probe.js DEVTOOLS_PORT SECONDS [SCREENSHOT.png]
//
// Waits (up to 30 s) for Chromium's page and for the page to connect to tt-view, then SECONDS more, then
// prints the probe's JSON on stdout (and writes a screenshot of the page, when asked). Exit 1 when there is no
// page or no probe.
"use strict";

const fs = require("fs");
const WebSocket = require("ws");

const STARTUP_MS = 30000;
const [port, seconds, screenshot] = process.argv.slice(2);
if (!(Number(port) > 0) || !(Number(seconds) > 0)) {
  process.stderr.write("usage: page_probe.js DEVTOOLS_PORT SECONDS [SCREENSHOT.png]\n");
  process.exit(2);
}
const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));
const deadline = Date.now() + STARTUP_MS;

// Chromium's page target, once its DevTools endpoint answers (it starts slowly on a loaded machine).
async function pageTarget() {
  for (;;) {
    try {
      const targets = await (await fetch(`http://127.0.0.1:${port}/json/list`)).json();
      const page = targets.find((t) => t.type === "page" && t.url.startsWith("http"));
      if (page) return page;
    } catch (e) {
      // not listening yet
    }
    if (Date.now() > deadline) throw new Error(`no page on Chromium's DevTools port ${port} within ${STARTUP_MS} ms`);
    await sleep(100);
  }
}

async function main() {
  const ws = new WebSocket((await pageTarget()).webSocketDebuggerUrl);
  await new Promise((resolve, reject) => { ws.once("open", resolve); ws.once("error", reject); });
  let nextId = 0;
  const call = (method, params) => new Promise((resolve) => {
    const id = ++nextId;
    const onMessage = (data) => {
      const m = JSON.parse(data.toString());
      if (m.id !== id) return;
      ws.off("message", onMessage);
      resolve(m.result);
    };
    ws.on("message", onMessage);
    ws.send(JSON.stringify({ id, method, params }));
  });
  const probe = async () => {
    const r = await call("Runtime.evaluate", {
      expression: "(document.getElementById('probe') || {}).textContent || ''", returnByValue: true });
    return r && r.result ? r.result.value : "";
  };
  while (!(await probe()).includes('"connected":true')) {
    if (Date.now() > deadline) throw new Error(`the page did not connect to tt-view within ${STARTUP_MS} ms`);
    await sleep(100);
  }
  await sleep(Number(seconds) * 1000);
  const text = await probe();
  if (screenshot) fs.writeFileSync(screenshot, Buffer.from((await call("Page.captureScreenshot", { format: "png" })).data, "base64"));
  ws.close();
  if (!text) throw new Error("no probe on the page");
  process.stdout.write(text + "\n");
}

main().catch((e) => { process.stderr.write(`page_probe: ${e.message}\n`); process.exit(1); });
