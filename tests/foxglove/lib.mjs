// Shared by the Foxglove tests: start dualposed with its Foxglove server, run the dualpose CLI,
// connect the real @foxglove/ws-protocol client. Paths come from ctest (tests/foxglove/CMakeLists.txt).
import { spawn, spawnSync } from "node:child_process";
import { mkdtempSync, readFileSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { setTimeout as sleep } from "node:timers/promises";

import foxglove from "@foxglove/ws-protocol"; // CommonJS
const { FoxgloveClient } = foxglove;
import WebSocket from "ws";

export const DUALPOSED = process.env.DUALPOSED_PATH;
export const DUALPOSE = process.env.DUALPOSE_CLI_PATH;
export const SOURCE_DIR = process.env.DUALPOSE_SOURCE_DIR;
export const OUT_DIR = process.env.DUALPOSE_TEST_OUT ?? tmpdir();

/// Networked tests run only inside tools/netns.sh (no packet may leave the machine).
export const skipOutsideNetns =
  process.env.DUALPOSE_IN_NETNS === "1" ? false : "not inside tools/netns.sh (run: bash tools/netns.sh ctest -L foxglove)";

export function scratch(name) {
  return mkdtempSync(join(tmpdir(), `dualpose-foxglove-${name}-`));
}

export function env() {
  return { ...process.env, CYCLONEDDS_URI: `file://${SOURCE_DIR}/deploy/cyclonedds-loopback.xml` };
}

/// Waits until pred() is truthy (polling), or throws after timeoutMs naming what.
export async function waitFor(what, pred, timeoutMs = 30000) {
  const deadline = Date.now() + timeoutMs;
  for (;;) {
    const v = pred();
    if (v) return v;
    if (Date.now() > deadline) throw new Error(`timed out waiting for ${what}`);
    await sleep(20);
  }
}

/// dualposed with --foxglove 0 (a free port) and the given extra arguments; resolves once its log
/// names the port. stop() sends SIGINT and resolves with the exit code.
export async function startService(dir, args) {
  const logPath = join(dir, "dualposed.log");
  const child = spawn(DUALPOSED, ["--foxglove", "0", ...args], { env: env(), stdio: ["ignore", "ignore", "pipe"] });
  let log = "";
  child.stderr.on("data", (d) => {
    log += d.toString();
    writeFileSync(logPath, log);
  });
  const exited = new Promise((resolve) => child.on("exit", (code, signal) => resolve(code ?? 128 + (signal === "SIGKILL" ? 9 : 2))));
  const port = Number(
    (await waitFor("dualposed's Foxglove port in its log", () => /foxglove\.websocket\.v1 on ws:\/\/127\.0\.0\.1:(\d+)/.exec(log)))[1],
  );
  await waitFor("dualposed running", () => log.includes("running:"));
  return {
    port,
    url: `ws://127.0.0.1:${port}`,
    log: () => log,
    logPath,
    async stop() {
      child.kill("SIGINT");
      return exited;
    },
  };
}

/// `dualpose ARGS` with `input` on stdin; its stdout (throws on a non-zero exit).
export function cli(args, input = "") {
  const r = spawnSync(DUALPOSE, args, { input, env: env(), encoding: "utf8", maxBuffer: 1 << 28 });
  if (r.status !== 0) throw new Error(`dualpose ${args.join(" ")} exited ${r.status}: ${r.stderr}`);
  return r.stdout;
}

/// `dualpose ARGS` in the background.
export function cliBackground(args, input) {
  const child = spawn(DUALPOSE, args, { env: env(), stdio: [input === undefined ? "ignore" : "pipe", "pipe", "pipe"] });
  let out = "", err = "";
  child.stdout.on("data", (d) => (out += d));
  child.stderr.on("data", (d) => (err += d));
  if (input !== undefined) child.stdin.end(input);
  const exited = new Promise((resolve) => child.on("exit", (code) => resolve(code)));
  return { child, exited, out: () => out, err: () => err };
}

export function jsonLines(text) {
  return text
    .split("\n")
    .filter((l) => l.trim())
    .map((l) => JSON.parse(l));
}

/// A user's Foxglove: FoxgloveClient over the `ws` package, every advertised channel recorded and
/// (optionally) subscribed; every message kept with its text and parsed JSON (json channels) or
/// its bytes (any other encoding).
export function connect(url, { subscribe = () => true } = {}) {
  const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const client = new FoxgloveClient({ ws });
  const decoder = new TextDecoder();
  const c = { client, ws, serverInfo: null, channels: new Map(), bySubscription: new Map(), messages: new Map(), unadvertised: [], statuses: [], errors: [] };
  client.on("serverInfo", (info) => (c.serverInfo = info));
  client.on("status", (s) => c.statuses.push(s));
  client.on("error", (e) => c.errors.push(e));
  client.on("advertise", (channels) => {
    for (const channel of channels) {
      c.channels.set(channel.topic, channel);
      c.messages.set(channel.topic, []);
      if (subscribe(channel)) c.bySubscription.set(client.subscribe(channel.id), channel);
    }
  });
  // A channel the server withdrew (a body's own channels, when the body is gone): its id is kept in
  // `unadvertised`; its record and messages stay, for the test to read.
  client.on("unadvertise", (ids) => c.unadvertised.push(...ids));
  client.on("message", ({ subscriptionId, timestamp, data }) => {
    const channel = c.bySubscription.get(subscriptionId);
    if (channel.encoding !== "json") {
      // Binary (ROS 2 CDR): the bytes, copied out of the frame.
      c.messages.get(channel.topic).push({ logTime: timestamp, bytes: new Uint8Array(data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength)) });
      return;
    }
    const text = decoder.decode(data);
    c.messages.get(channel.topic).push({ logTime: timestamp, text, json: JSON.parse(text) });
  });
  c.opened = new Promise((resolve) => client.on("open", resolve));
  c.count = (topic) => c.messages.get(topic)?.length ?? 0;
  c.close = () => client.close();
  return c;
}

/// Deterministic twist samples (docs/protocol.md §Twist samples): bodies in both frames, stamps above 2^53 ns
/// (a real epoch clock) so that the exactness of "timestamp" and of the Message Data log time is
/// tested where a JavaScript number could not hold stamp_ns.
export function makeTwists(samplesPerBody) {
  const bodies = [
    ["arm", "space"],
    ["tool", "body"],
    ["probe", "body"],
  ];
  const t0 = 1765000000123456789n;
  const lines = [];
  for (let i = 0; i < samplesPerBody; i++) {
    bodies.forEach(([body, frame], b) => {
      const t = i * 1e-3;
      const stamp = t0 + BigInt(i) * 1000000n + BigInt(b) * 17n;
      const w = [0.4 * Math.sin(2 * t + b), 0.9 * Math.cos(3 * t), 0.3 + 0.2 * b];
      const v = [0.5 + 0.1 * b, 0.2 * Math.sin(5 * t), -0.1 * Math.cos(t + b)];
      lines.push(`{"body":"${body}","stamp_ns":${stamp},"seq":${i + 1},"frame":"${frame}","twist":{"primal":[${w}],"dual":[${v}]}}`);
    });
  }
  return lines.join("\n") + "\n";
}

export function readText(path) {
  return readFileSync(path, "utf8");
}
