// The web view in Debian's headless Chromium (playwright-core, executablePath /usr/bin/chromium, a
// fresh profile, no network but the loopback): dualposed serves the page and everything it
// imports; the page connects back over foxglove.websocket.v1 and draws the demo's bodies (the
// coning source of `dualpose demo`). The test reads the page's own state (bodies seen, last seq,
// pose) and checks it against the real @foxglove/ws-protocol client on the same server, checks
// that the canvas shows the bodies' colours, that nothing was requested from another host, and
// writes a screenshot (DUALPOSE_SCREENSHOT=path also copies it there, e.g. for the README).
import assert from "node:assert/strict";
import { copyFileSync, mkdtempSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { test } from "node:test";

import { chromium } from "playwright-core";

import { OUT_DIR, cliBackground, connect, scratch, skipOutsideNetns, startService, waitFor } from "./lib.mjs";

const DOMAIN = "112";
const BODIES = 3;
const RATE = 100;
const COUNT = 800; // 8 s at 100 Hz: the trails grow while the page is watched
const FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
  "--disable-component-update", "--disable-sync"];

test("the page draws every body live and its state matches the server's", { skip: skipOutsideNetns, timeout: 200000 }, async () => {
  const dir = scratch("page");
  const service = await startService(dir, ["--domain", DOMAIN]);
  const profile = mkdtempSync(join(tmpdir(), "dualpose-chromium-"));
  const browser = await chromium.launchPersistentContext(profile, {
    executablePath: "/usr/bin/chromium",
    headless: true,
    args: FLAGS,
    viewport: { width: 1200, height: 720 },
  });
  try {
    const page = browser.pages()[0] ?? (await browser.newPage());
    const requests = [];
    page.on("request", (r) => requests.push(r.url()));
    const consoleErrors = [];
    page.on("console", (m) => m.type() === "error" && consoleErrors.push(m.text()));
    page.on("pageerror", (e) => consoleErrors.push(String(e)));
    await page.goto(`http://127.0.0.1:${service.port}/`);
    await page.waitForFunction(() => window.dualposeView?.connected === true, null, { timeout: 30000 });

    const reference = connect(service.url, { subscribe: (ch) => ch.topic === "dualpose/pose/position_quaternion" });
    const sender = cliBackground(["send", "--domain", DOMAIN, "--motion", "coning", "--bodies", String(BODIES), "--rate", String(RATE),
      "--count", String(COUNT), "--wait-readers", "1", "--quiet"]);
    assert.equal(await sender.exited, 0, sender.err());
    await waitFor("the reference client's last poses", () => reference.count("dualpose/pose/position_quaternion") >= BODIES * COUNT, 30000);
    await page.waitForFunction((n) => Object.values(window.dualposeView.bodies).filter((b) => b.seq === n).length === 3, COUNT, {
      timeout: 30000,
    });
    await page.waitForTimeout(500); // a few frames drawn with the final poses

    // The page's own state against the server's stream.
    const state = await page.evaluate(() => JSON.parse(JSON.stringify(window.dualposeView)));
    const names = Array.from({ length: BODIES }, (_, i) => `coning-${i}`);
    assert.deepEqual(Object.keys(state.bodies).sort(), names);
    const last = new Map(reference.messages.get("dualpose/pose/position_quaternion").map((m) => [m.json.body, m.json]));
    for (const name of names) {
      const b = state.bodies[name], want = last.get(name);
      assert.equal(b.seq, COUNT, name);
      assert.equal(b.seq, want.seq, name);
      assert.deepEqual(b.position, want.position_quaternion.position, `${name}: drawn where the server says`);
      assert.deepEqual(b.orientation, want.position_quaternion.orientation, name);
      assert.ok(b.updates >= COUNT, `${name}: ${b.updates} updates`);
      assert.ok(Math.abs(b.rate_hz - RATE) < 0.05 * RATE, `${name}: rate ${b.rate_hz} Hz`);
    }
    assert.deepEqual(state.errors, []);
    assert.deepEqual(consoleErrors, []);
    assert.ok(state.topics.includes("dualpose/tf"));
    // Served by dualposed alone.
    assert.ok(requests.length >= 5, requests.join("\n"));
    for (const url of requests) assert.ok(url.startsWith(`http://127.0.0.1:${service.port}/`), `fetched from elsewhere: ${url}`);

    // The canvas shows the bodies: pixels of each trail colour, and of the axes.
    const colours = await page.evaluate(() => {
      const canvas = document.querySelector("#view canvas");
      const c2 = document.createElement("canvas");
      c2.width = canvas.width, c2.height = canvas.height;
      const ctx = c2.getContext("2d");
      ctx.drawImage(canvas, 0, 0);
      const px = ctx.getImageData(0, 0, c2.width, c2.height).data;
      const near = (i, rgb) => Math.abs(px[i] - rgb[0]) + Math.abs(px[i + 1] - rgb[1]) + Math.abs(px[i + 2] - rgb[2]) < 40;
      const targets = { trail0: [0x88, 0xc0, 0xd0], trail1: [0xeb, 0xcb, 0x8b], trail2: [0xb4, 0x8e, 0xad], x: [0xe0, 0x6c, 0x75], z: [0x61, 0xaf, 0xef] };
      const counts = Object.fromEntries(Object.keys(targets).map((k) => [k, 0]));
      for (let i = 0; i < px.length; i += 4) for (const [k, rgb] of Object.entries(targets)) if (near(i, rgb)) counts[k]++;
      return counts;
    });
    for (const [k, n] of Object.entries(colours)) assert.ok(n > 30, `${k}: ${n} pixels of its colour in ${JSON.stringify(colours)}`);
    const labels = await page.$$eval(".label", (ls) => ls.map((l) => l.textContent));
    for (const name of names) assert.ok(labels.some((l) => l.startsWith(name) && /\d+ Hz/.test(l)), `label of ${name}: ${labels}`);

    const shot = join(OUT_DIR, "foxglove-web-view.png");
    await page.screenshot({ path: shot });
    if (process.env.DUALPOSE_SCREENSHOT) copyFileSync(shot, process.env.DUALPOSE_SCREENSHOT);
    reference.close();
  } finally {
    await browser.close();
    assert.equal(await service.stop(), 0, service.log());
  }
});
