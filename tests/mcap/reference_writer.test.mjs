// Files the reference writer makes (@mcap/core's McapWriter, zstd chunks from @foxglove/wasm-zstd),
// with messages serialized by the reference serializers from their own schema text: dualpose reads
// them. `dualpose integrate --input` prints what integrate prints for the same samples as JSON
// lines; `dualpose play` into a dualposed makes it publish exactly those poses. The same for the
// ROS 2 profile: geometry_msgs/msg/TwistStamped (ros2msg, @foxglove/rosmsg2-serialization) played
// into dualposed --ros2, and integrated offline, each seq the stamp in ns as dualposed takes it.
import assert from "node:assert/strict";
import { writeFileSync } from "node:fs";
import { join } from "node:path";
import { test } from "node:test";

import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageWriter as IdlWriter } from "@foxglove/omgidl-serialization";
import { parse as parseRosMsg } from "@foxglove/rosmsg";
import { MessageWriter as Ros2Writer } from "@foxglove/rosmsg2-serialization";
import zstd from "@foxglove/wasm-zstd";
import { McapWriter } from "@mcap/core";

import { DUALPOSE, cli, jsonLines, makeTwists, ros2msg, scratch, skipOutsideNetns, start, startService, toJsonl, waitFor } from "./lib.mjs";

const DOMAIN = "101";
const ROS2_DOMAIN = "102";

// The test's own IDL of the type (as another program would write it), not the repository's.
const TWIST_IDL = `module dualpose { module msg {
  struct Vector3 { double x; double y; double z; };
  struct DualVector3 { Vector3 primal; Vector3 dual; };
  enum Frame { SPACE, BODY };
  struct Quaternion { double w; double x; double y; double z; };
  struct DualQuaternion { Quaternion real; Quaternion dual; };
  struct Twist { string<63> body; long long stamp_ns; unsigned long long seq; Frame frame; DualVector3 velocity; };
  struct DualQuaternionPose { string<63> body; long long stamp_ns; unsigned long long seq; DualQuaternion pose; };
}; };`;

/// An in-memory IWritable.
function memoryWritable() {
  const parts = [];
  let position = 0n;
  return {
    position: () => position,
    write: async (buffer) => {
      parts.push(Buffer.from(buffer));
      position += BigInt(buffer.byteLength);
    },
    bytes: () => Buffer.concat(parts),
  };
}

/// A file of the reference writer: `channels` [{topic, schemaName, schemaEncoding, schema, encode}],
/// `messages` [{channel (index), logTime, sequence, value}].
async function referenceFile(path, profile, channels, messages) {
  await zstd.isLoaded;
  const w = memoryWritable();
  const writer = new McapWriter({ writable: w, chunkSize: 4096, compressChunk: (data) => ({ compression: "zstd", compressedData: zstd.compress(data) }) });
  await writer.start({ profile, library: "@mcap/core McapWriter (dualpose tests)" });
  const ids = [];
  for (const c of channels) {
    const schemaId = await writer.registerSchema({ name: c.schemaName, encoding: c.schemaEncoding, data: new TextEncoder().encode(c.schema) });
    ids.push(await writer.registerChannel({ topic: c.topic, messageEncoding: "cdr", schemaId, metadata: new Map() }));
  }
  for (const m of messages)
    await writer.addMessage({ channelId: ids[m.channel], sequence: m.sequence, logTime: m.logTime, publishTime: m.logTime, data: channels[m.channel].encode(m.value) });
  await writer.end();
  writeFileSync(path, w.bytes());
}

const twistValue = (t) => ({
  body: t.body, stamp_ns: BigInt(t.stamp_ns), seq: BigInt(t.seq), frame: t.frame === "space" ? 0 : 1,
  velocity: { primal: { x: t.twist.primal[0], y: t.twist.primal[1], z: t.twist.primal[2] }, dual: { x: t.twist.dual[0], y: t.twist.dual[1], z: t.twist.dual[2] } },
});

/// `dualpose play FILE` into a dualposed on `domain`; what an echo of dual_quaternion printed.
async function playIntoService(file, domain, serviceArgs, count) {
  const service = await startService(domain, serviceArgs);
  try {
    const echo = start(DUALPOSE, ["echo", "--topic", "dual_quaternion", "--count", String(count), "--timeout", "60", "--domain", domain]);
    await waitFor("echo matched", () => echo.err().includes("matched"));
    const play = start(DUALPOSE, ["play", file, "--domain", domain, "--wait-readers", "1", "--rate", "5"]);
    assert.equal(await play.exited, 0, play.err());
    assert.equal(await echo.exited, 0, echo.err());
    return jsonLines(echo.out());
  } finally {
    assert.equal(await service.stop(), 0);
  }
}

const byBody = (lines) => {
  const m = new Map();
  for (const l of lines) m.set(l.body, [...(m.get(l.body) ?? []), l]);
  return m;
};

test("a reference-writer file of dualpose twists: integrate --input and play give integrate's poses", { skip: skipOutsideNetns, timeout: 180000 }, async () => {
  const dir = scratch("reference");
  const twists = makeTwists(100);
  const defs = parseIDL(TWIST_IDL);
  const twistWriter = new IdlWriter("dualpose::msg::Twist", defs);
  const poseWriter = new IdlWriter("dualpose::msg::DualQuaternionPose", defs);
  const channels = [
    { topic: "dualpose/twist", schemaName: "dualpose::msg::Twist", schemaEncoding: "omgidl", schema: TWIST_IDL, encode: (v) => twistWriter.writeMessage(v) },
    { topic: "dualpose/set_pose", schemaName: "dualpose::msg::DualQuaternionPose", schemaEncoding: "omgidl", schema: TWIST_IDL, encode: (v) => poseWriter.writeMessage(v) },
  ];
  const messages = twists.map((t, i) => ({ channel: 0, logTime: BigInt(t.stamp_ns), sequence: t.seq, value: twistValue(t), at: i }));

  // Twists only: played into a dualposed, its poses are integrate's, bit for bit.
  const plain = join(dir, "twists.mcap");
  await referenceFile(plain, "", channels, messages);
  const expected = jsonLines(cli(["integrate", "--to", "dual_quaternion"], toJsonl(twists)));
  assert.equal(cli(["integrate", "--input", plain, "--to", "dual_quaternion"]), cli(["integrate", "--to", "dual_quaternion"], toJsonl(twists)));
  const played = await playIntoService(plain, DOMAIN, [], twists.length);
  for (const [body, lines] of byBody(expected)) assert.deepEqual(byBody(played).get(body), lines, body);

  // With a set pose in the middle: integrate --input reads it where its log time puts it.
  const pose = { real: [Math.cos(0.2), 0, Math.sin(0.2), 0], dual: [0, 0.05, 0, -0.1] };
  const setAt = 150;
  const set = { body: "tool", stamp_ns: twists[setAt].stamp_ns, seq: 0 };  // between tool's samples 49 and 50
  const withSet = [...messages.slice(0, setAt + 1), {
    channel: 1, logTime: BigInt(set.stamp_ns), sequence: 0,
    value: { body: set.body, stamp_ns: BigInt(set.stamp_ns), seq: 0n, pose: { real: { w: pose.real[0], x: pose.real[1], y: pose.real[2], z: pose.real[3] }, dual: { w: pose.dual[0], x: pose.dual[1], y: pose.dual[2], z: pose.dual[3] } } },
  }, ...messages.slice(setAt + 1)];
  const setFile = join(dir, "with-set-pose.mcap");
  await referenceFile(setFile, "", channels, withSet);
  const jsonl = [...twists.slice(0, setAt + 1).map((t) => JSON.stringify(t)), JSON.stringify({ body: set.body, stamp_ns: set.stamp_ns, set_pose: { dual_quaternion: pose } }), ...twists.slice(setAt + 1).map((t) => JSON.stringify(t))].join("\n") + "\n";
  const offline = cli(["integrate", "--to", "dual_quaternion,screw"], jsonl);
  assert.equal(cli(["integrate", "--input", setFile, "--to", "dual_quaternion,screw"]), offline);
  assert.equal(jsonLines(offline).length, twists.length + 1);  // the corrected pose of the body that was set
});

test("a reference-writer file of ROS 2 twists: play into dualposed --ros2 and integrate --input agree", { skip: skipOutsideNetns, timeout: 180000 }, async () => {
  const dir = scratch("reference-ros2");
  const schema = ros2msg("geometry_msgs/msg/TwistStamped");
  const writer = new Ros2Writer(parseRosMsg(schema, { ros2: true }));
  const twists = makeTwists(80);
  const messages = twists.map((t) => ({
    channel: 0, logTime: BigInt(t.stamp_ns), sequence: 0,
    value: { header: { stamp: { sec: Math.floor(t.stamp_ns / 1e9), nanosec: t.stamp_ns % 1e9 }, frame_id: t.body },
             twist: { linear: { x: t.twist.dual[0], y: t.twist.dual[1], z: t.twist.dual[2] }, angular: { x: t.twist.primal[0], y: t.twist.primal[1], z: t.twist.primal[2] } } },
  }));
  const file = join(dir, "ros2.mcap");
  await referenceFile(file, "ros2", [{ topic: "/dualpose/twist", schemaName: "geometry_msgs/msg/TwistStamped", schemaEncoding: "ros2msg", schema, encode: (v) => writer.writeMessage(v) }], messages);
  // A TwistStamped is a body-frame twist whose seq is its stamp: the samples as dualposed --ros2 takes them.
  const asSamples = twists.map((t) => ({ ...t, frame: "body", seq: t.stamp_ns }));
  const expected = jsonLines(cli(["integrate", "--to", "dual_quaternion"], toJsonl(asSamples)));
  assert.deepEqual(jsonLines(cli(["integrate", "--input", file, "--to", "dual_quaternion"])), expected);
  const played = await playIntoService(file, ROS2_DOMAIN, ["--ros2"], twists.length);
  for (const [body, lines] of byBody(expected)) assert.deepEqual(byBody(played).get(body), lines, body);
});
