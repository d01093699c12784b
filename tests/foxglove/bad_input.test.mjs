// Bad input to the Foxglove server gets a clear answer and changes nothing: protocol errors are
// answered with a "status" message on the same connection (which keeps working), a WebSocket
// without the foxglove.websocket.v1 subprotocol is refused with 400, unknown paths are 404 and
// nothing outside the page's files is served.
import assert from "node:assert/strict";
import { test } from "node:test";

import WebSocket from "ws";

import { cliBackground, scratch, skipOutsideNetns, startService, waitFor } from "./lib.mjs";

const DOMAIN = "113";

test("protocol errors are answered and the connection keeps working", { skip: skipOutsideNetns, timeout: 120000 }, async () => {
  const service = await startService(scratch("bad"), ["--domain", DOMAIN]);
  try {
    const ws = new WebSocket(service.url, ["foxglove.websocket.v1"]);
    const texts = [], binaries = [];
    ws.on("message", (data, isBinary) => (isBinary ? binaries.push(data) : texts.push(JSON.parse(data.toString()))));
    await new Promise((resolve) => ws.once("open", resolve));
    assert.equal(ws.protocol, "foxglove.websocket.v1");
    await waitFor("advertise", () => texts.some((m) => m.op === "advertise"));
    const channels = texts.find((m) => m.op === "advertise").channels;
    const pq = channels.find((c) => c.topic === "dualpose/pose/position_quaternion");
    const statuses = () => texts.filter((m) => m.op === "status");

    const answers = [
      ["not json", /not a foxglove\.websocket\.v1 message: not JSON/, 2],
      ["[1,2]", /not a JSON object/, 2],
      [JSON.stringify({ op: "subscribe" }), /"subscriptions" must be an array/, 2],
      [JSON.stringify({ op: "subscribe", subscriptions: [{ id: -1, channelId: pq.id }] }), /"id" must be an integer/, 2],
      [JSON.stringify({ op: "subscribe", subscriptions: [{ id: 1, channelId: 9999 }] }), /no channel 9999/, 1],
      [JSON.stringify({ op: "getParameters", parameterNames: [] }), /"getParameters" is not supported/, 1],
      [JSON.stringify({ op: "subscribe", subscriptions: [{ id: 7, channelId: pq.id }] }), null, 0],
      [JSON.stringify({ op: "subscribe", subscriptions: [{ id: 7, channelId: pq.id }] }), /subscription id 7 is in use/, 1],
    ];
    for (const [text, pattern, level] of answers) {
      const before = statuses().length;
      ws.send(text);
      if (!pattern) continue;
      await waitFor(`an answer to ${text}`, () => statuses().length > before);
      const s = statuses().at(-1);
      assert.match(s.message, pattern, text);
      assert.equal(s.level, level, text);
    }
    const before = statuses().length;
    ws.send(Buffer.from([1, 0, 0, 0, 0, 42])); // Client Message Data: no clientPublish capability
    await waitFor("an answer to a binary message", () => statuses().length > before);
    assert.match(statuses().at(-1).message, /binary client messages are not supported/);

    // Still subscribed (id 7), still served.
    const sender = cliBackground(["send", "--domain", DOMAIN, "--motion", "screw", "--count", "20", "--rate", "200", "--wait-readers", "1", "--quiet"]);
    assert.equal(await sender.exited, 0, sender.err());
    await waitFor("20 poses on subscription 7", () => binaries.length >= 20);
    for (const b of binaries) {
      assert.equal(b[0], 0x01);
      assert.equal(b.readUInt32LE(1), 7);
    }
    // Unsubscribing twice is allowed; after it nothing more comes.
    ws.send(JSON.stringify({ op: "unsubscribe", subscriptionIds: [7, 7] }));
    ws.close();

    // Plain HTTP.
    const base = `http://127.0.0.1:${service.port}`;
    const page = await fetch(`${base}/`);
    assert.equal(page.status, 200);
    assert.match(page.headers.get("content-type"), /^text\/html/);
    assert.match(await page.text(), /<script type="module" src="\/view.js">/);
    assert.equal((await fetch(`${base}/vendor/three/LICENSE`)).status, 200);
    const head = await fetch(`${base}/view.js`, { method: "HEAD" });
    assert.equal(head.status, 200);
    assert.ok(Number(head.headers.get("content-length")) > 1000);
    for (const path of ["/nothing", "/../schemas/FrameTransforms.json", "/schemas/FrameTransforms.json", "/%2e%2e/schemas/LICENSE"])
      assert.equal((await fetch(`${base}${path}`)).status, 404, path);
    assert.equal((await fetch(`${base}/`, { method: "POST", body: "x" })).status, 405);
    // A WebSocket that does not offer the subprotocol is refused.
    const plain = new WebSocket(service.url);
    const refused = await new Promise((resolve) => plain.once("unexpected-response", (_req, res) => resolve(res.statusCode)));
    assert.equal(refused, 400);
  } finally {
    assert.equal(await service.stop(), 0, service.log());
  }
});
