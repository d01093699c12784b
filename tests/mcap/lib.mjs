// Shared by the MCAP node tests: the real dualposed and dualpose as processes, MCAP files read with
// the reference libraries (@mcap/core's indexed reader, @mcap/support's decompressors), CDR decoded
// with @foxglove/omgidl-serialization from the schema the file carries. Paths come from ctest
// (tests/mcap/CMakeLists.txt).
import assert from "node:assert/strict";
import { spawn, spawnSync } from "node:child_process";
import { mkdtempSync, readFileSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { setTimeout as sleep } from "node:timers/promises";

import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader as IdlReader } from "@foxglove/omgidl-serialization";
import { parse as parseRosMsg } from "@foxglove/rosmsg";
import { MessageReader as Ros2Reader } from "@foxglove/rosmsg2-serialization";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { loadDecompressHandlers } from "@mcap/support";

export const DUALPOSED = process.env.DUALPOSED_PATH;
export const DUALPOSE = process.env.DUALPOSE_CLI_PATH;
export const SOURCE_DIR = process.env.DUALPOSE_SOURCE_DIR;

/// Networked tests run only inside tools/netns.sh (no packet may leave the machine).
export const skipOutsideNetns =
  process.env.DUALPOSE_IN_NETNS === "1" ? false : "not inside tools/netns.sh (run: bash tools/netns.sh ctest -L mcap)";

export const scratch = (name) => mkdtempSync(join(tmpdir(), `dualpose-mcap-${name}-`));
const env = () => ({ ...process.env, CYCLONEDDS_URI: `file://${SOURCE_DIR}/deploy/cyclonedds-loopback.xml` });

export async function waitFor(what, pred, timeoutMs = 30000) {
  const deadline = Date.now() + timeoutMs;
  for (;;) {
    const v = pred();
    if (v) return v;
    if (Date.now() > deadline) throw new Error(`timed out waiting for ${what}`);
    await sleep(20);
  }
}

/// A child process with its streams collected; exited resolves with its exit code. `input`: what
/// goes to its stdin (undefined: nothing; null: a pipe the caller writes to, child.stdin).
export function start(path, args, input) {
  const child = spawn(path, args, { env: env(), stdio: [input === undefined ? "ignore" : "pipe", "pipe", "pipe"] });
  let out = "", err = "";
  child.stdout.on("data", (d) => (out += d));
  child.stderr.on("data", (d) => (err += d));
  if (input !== undefined && input !== null) child.stdin.end(input);
  const exited = new Promise((resolve) => child.on("exit", (code, signal) => resolve(code ?? `signal ${signal}`)));
  return { child, exited, out: () => out, err: () => err, stop: () => (child.kill("SIGINT"), exited) };
}

/// dualposed on `domain` with `args`, once it runs.
export async function startService(domain, args = []) {
  const s = start(DUALPOSED, ["--domain", domain, "--log-level", "info", ...args]);
  await waitFor("dualposed running", () => s.err().includes("running:"));
  return s;
}

/// `dualpose record FILE --domain D ARGS`, once it has made its readers.
export async function startRecord(file, domain, args = []) {
  const r = start(DUALPOSE, ["record", file, "--domain", domain, ...args]);
  await waitFor(`dualpose record ${file}`, () => r.err().includes("recording") || r.child.exitCode !== null);
  return r;
}

/// `dualpose ARGS` with `input` on stdin; its stdout (throws on a non-zero exit).
export function cli(args, input = "") {
  const r = spawnSync(DUALPOSE, args, { input, env: env(), encoding: "utf8", maxBuffer: 1 << 28 });
  if (r.status !== 0) throw new Error(`dualpose ${args.join(" ")} exited ${r.status}: ${r.stderr}`);
  return r.stdout;
}

export const jsonLines = (text) => text.split("\n").filter((l) => l.trim()).map((l) => JSON.parse(l));

/// Twist samples of three bodies (docs/protocol.md §Twist samples), stamps 1 ms apart from 1 s (exact
/// in a JavaScript number), both frames.
export function makeTwists(perBody, bodies = ["arm", "tool", "probe"]) {
  const lines = [];
  for (let i = 0; i < perBody; i++)
    bodies.forEach((body, b) => {
      const t = i * 1e-3;
      const w = [0.4 * Math.sin(2 * t + b), 0.9 * Math.cos(3 * t), 0.3 + 0.2 * b];
      const v = [0.5 + 0.1 * b, 0.2 * Math.sin(5 * t), -0.1 * Math.cos(t + b)];
      lines.push({ body, stamp_ns: 1000000000 + i * 1000000 + b, seq: i + 1, frame: b === 1 ? "space" : "body", twist: { primal: w, dual: v } });
    });
  return lines;
}
export const toJsonl = (lines) => lines.map((l) => JSON.stringify(l)).join("\n") + "\n";

/// An @mcap/core IReadable over a file's bytes.
export function readable(path) {
  const bytes = readFileSync(path);
  return { size: async () => BigInt(bytes.byteLength), read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)) };
}

let handlers;
export async function decompressHandlers() {
  handlers ??= await loadDecompressHandlers();
  return handlers;
}

/// The reference indexed reader over a file.
export async function openIndexed(path) {
  return McapIndexedReader.Initialize({ readable: readable(path), decompressHandlers: await decompressHandlers() });
}

/// Every record of a file through the reference streaming reader (CRCs validated).
export async function streamRecords(path) {
  const reader = new McapStreamReader({ decompressHandlers: await decompressHandlers(), validateCrcs: true });
  reader.append(readFileSync(path));
  const records = [];
  for (let r; (r = reader.nextRecord()); ) records.push(r);
  assert.ok(reader.done(), `the stream reader did not reach the end of ${path}`);
  return records;
}

/// A decoder of one channel's messages from the schema the file carries, as Foxglove decodes them.
export function decoderOf(channel, schema) {
  const text = schema ? new TextDecoder().decode(schema.data) : "";
  if (channel.messageEncoding === "json") return (data) => JSON.parse(new TextDecoder().decode(data));
  assert.equal(channel.messageEncoding, "cdr", channel.topic);
  if (schema.encoding === "omgidl") {
    const reader = new IdlReader(schema.name, parseIDL(text));
    return (data) => reader.readMessage(data);
  }
  assert.equal(schema.encoding, "ros2msg", channel.topic);
  const reader = new Ros2Reader(parseRosMsg(text, { ros2: true }));
  return (data) => reader.readMessage(data);
}

/// |a - b| <= tol for numbers (NaN equals NaN, a null of the JSON form is NaN on DDS).
export function near(a, b, tol, what) {
  const x = a === null ? NaN : Number(a), y = b === null ? NaN : Number(b);
  if (Number.isNaN(x) && Number.isNaN(y)) return;
  assert.ok(Math.abs(x - y) <= tol, `${what}: ${x} vs ${y}`);
}

export const readText = (p) => readFileSync(p, "utf8");
export const writeText = (p, t) => writeFileSync(p, t);

/// The rosbag2 form of a .msg definition and its dependencies (the test's own reading of rosbag2).
export function ros2msg(type) {
  const read = (t) => readFileSync(join(SOURCE_DIR, "idl/ros2/msg", t.split("/")[0], "msg", `${t.split("/").at(-1)}.msg`), "utf8");
  const primitives = new Set(["bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16", "int32", "uint32", "int64", "uint64", "string"]);
  const seen = new Set();
  const text = (t) => {
    let out = read(t);
    const pkg = t.split("/")[0];
    const deps = new Set();
    for (const m of out.matchAll(/(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+/g)) if (!primitives.has(m[1])) deps.add(m[1].includes("/") ? m[1] : `${pkg}/${m[1]}`);
    for (const d of [...deps].sort()) if (!seen.has(d)) seen.add(d), (out += `\n${"=".repeat(80)}\nMSG: ${d}\n${text(d)}`);
    return out;
  };
  return text(type);
}
