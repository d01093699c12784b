// A client that stops reading must cost only itself: it loses frames (its queue is bounded, the
// drops are counted in the log and in the status JSON), while a client that reads gets every pose
// in order, every twist is integrated and published on DDS, and the service stops cleanly. A
// client that vanishes (killed mid-stream) is dropped from the server.
import assert from "node:assert/strict";
import { writeFileSync } from "node:fs";
import { join } from "node:path";
import { test } from "node:test";

import WebSocket from "ws";

import { cliBackground, connect, jsonLines, scratch, skipOutsideNetns, startService, waitFor } from "./lib.mjs";

const DOMAIN = "111";
const RATE = 500; // per body
const COUNT = 2000; // samples per body: 4 s
const BODIES = 2;

test("a client that stops reading loses only its own frames", { skip: skipOutsideNetns, timeout: 180000 }, async () => {
  const dir = scratch("slow");
  const config = join(dir, "dualposed.toml");
  writeFileSync(config, "[foxglove]\nclient_queue = 2048\n");
  const service = await startService(dir, ["--domain", DOMAIN, "--config", config, "--log-level", "info"]);
  try {
    // The reader: the real client, one channel.
    const reader = connect(service.url, { subscribe: (ch) => ch.topic === "dualpose/pose/position_quaternion" || ch.topic === "dualpose/status" });
    // The staller: a plain WebSocket that subscribes to every channel, then never reads again.
    const staller = new WebSocket(service.url, ["foxglove.websocket.v1"]);
    await new Promise((resolve, reject) => {
      staller.once("error", reject);
      staller.on("message", (data, isBinary) => {
        if (isBinary) return;
        const m = JSON.parse(data.toString());
        if (m.op !== "advertise") return;
        staller.send(JSON.stringify({ op: "subscribe", subscriptions: m.channels.map((c) => ({ id: c.id, channelId: c.id })) }));
        staller._socket.pause(); // stop reading: the kernel buffers fill, then the server's queue
        resolve();
      });
    });
    // The vanishing one: another process, killed mid-stream.
    const script = `const W=require(${JSON.stringify(require_ws())});const w=new W(${JSON.stringify(service.url)},["foxglove.websocket.v1"]);` +
      `w.on("message",(d,b)=>{if(b)return;const m=JSON.parse(d);if(m.op==="advertise")w.send(JSON.stringify({op:"subscribe",subscriptions:m.channels.map(c=>({id:c.id,channelId:c.id}))}))});`;
    const { spawn } = await import("node:child_process");
    const ghost = spawn(process.execPath, ["-e", script], { stdio: "ignore" });
    await waitFor("three clients", () => (service.log().match(/foxglove: client .* connected/g) ?? []).length >= 3);

    const sender = cliBackground(["send", "--domain", DOMAIN, "--motion", "coning", "--bodies", String(BODIES), "--rate", String(RATE),
      "--count", String(COUNT), "--wait-readers", "1", "--quiet"]);
    await new Promise((r) => setTimeout(r, 1500));
    ghost.kill("SIGKILL"); // mid-stream
    assert.equal(await sender.exited, 0, sender.err());
    // A late DDS reader gets the latest pose of every body (transient-local).
    const echo = cliBackground(["echo", "--domain", DOMAIN, "--topic", "position_quaternion", "--count", String(BODIES), "--timeout", "60"]);
    assert.equal(await echo.exited, 0, echo.err());

    const total = BODIES * COUNT;
    await waitFor(`the reader's ${total} poses`, () => reader.count("dualpose/pose/position_quaternion") >= total, 60000);
    const statusOfAll = () => reader.messages.get("dualpose/status").find((m) => m.json.twists_received === total);
    await waitFor("a status counting every twist", statusOfAll, 10000);
    await waitFor("the drop line in the log", () => /foxglove: \d+ frames dropped so far/.test(service.log()), 10000);
    await waitFor("the killed client gone", () => (service.log().match(/foxglove: client .* disconnected/g) ?? []).length >= 1, 10000);

    // The reader: every pose, in order, none missing.
    const seqs = new Map();
    for (const m of reader.messages.get("dualpose/pose/position_quaternion")) {
      const next = (seqs.get(m.json.body) ?? 0) + 1;
      assert.equal(m.json.seq, next, `${m.json.body}: seq ${m.json.seq} after ${next - 1}`);
      seqs.set(m.json.body, next);
    }
    assert.equal(seqs.size, BODIES);
    for (const n of seqs.values()) assert.equal(n, COUNT);
    // The DDS side: every twist integrated, none rejected, the last poses on DDS too.
    const status = statusOfAll().json;
    assert.equal(status.twists_rejected, 0);
    const last = jsonLines(echo.out());
    assert.deepEqual(last.map((l) => l.seq), Array(BODIES).fill(COUNT));
    // The staller: counted, and still connected (its frames were dropped, not the connection).
    assert.ok(status.foxglove.messages_dropped > 0);
    assert.equal(status.foxglove.updates_dropped, 0);
    const dropLine = [...service.log().matchAll(/foxglove: (\d+) frames dropped so far[^\n]*open:([^\n]*)/g)].at(-1);
    assert.ok(dropLine && Number(dropLine[1]) > 0, service.log());
    assert.match(dropLine[2], new RegExp(`127\\.0\\.0\\.1:${staller._socket.localPort}=\\d+`), "the staller named with its drops");
    assert.doesNotMatch(dropLine[2], new RegExp(`127\\.0\\.0\\.1:${reader.ws._socket.localPort}=`), "no drop for the reader");
    staller.terminate();
    reader.close();
  } finally {
    assert.equal(await service.stop(), 0, service.log());
  }
});

function require_ws() {
  return new URL("./node_modules/ws/index.js", import.meta.url).pathname;
}
