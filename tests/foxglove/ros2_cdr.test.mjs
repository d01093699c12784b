// With the ROS 2 profile on, the Foxglove server also offers the profile's messages as ROS 2 CDR,
// as a ROS 2 Foxglove bridge would: "/tf" (tf2_msgs/msg/TFMessage, encoding "cdr", schemaEncoding
// "ros2msg"). The real @foxglove/ws-protocol client subscribes; each message is decoded as Foxglove
// decodes it, with @foxglove/rosmsg (the advertised schema text) and
// @foxglove/rosmsg2-serialization, and every transform equals `dualpose integrate` over the same
// samples, bit for bit; the schema is the one the .msg files of idl/ros2/msg give.
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { join } from "node:path";
import { test } from "node:test";

import { parse } from "@foxglove/rosmsg";
import { MessageReader } from "@foxglove/rosmsg2-serialization";

import { SOURCE_DIR, cli, cliBackground, connect, jsonLines, makeTwists, scratch, skipOutsideNetns, startService, waitFor } from "./lib.mjs";

const DOMAIN = "205";
const PER_BODY = 200;

/// The rosbag2-style concatenated definition of a type, from the .msg files (as tests/ros2/node/cdr.js
/// builds it for the DDS wire tests), to compare with what the server advertises.
function definitionFromMsgFiles(type) {
  const msgDir = join(SOURCE_DIR, "idl/ros2/msg");
  const primitives = new Set(["bool", "byte", "char", "int8", "uint8", "int16", "uint16", "int32", "uint32", "int64", "uint64", "float32", "float64", "string", "wstring"]);
  const seen = new Set();
  const sections = [];
  const visit = (pkg, name, root) => {
    const key = `${pkg}/${name}`;
    if (seen.has(key)) return;
    seen.add(key);
    const text = readFileSync(join(msgDir, pkg, "msg", `${name}.msg`), "utf8");
    sections.push(root ? text : `${"=".repeat(80)}\nMSG: ${key}\n${text}`);
    for (const line of text.split("\n")) {
      const stripped = line.replace(/#.*/, "").trim();
      if (!stripped) continue;
      const fieldType = stripped.split(/\s+/)[0].replace(/\[.*\]$/, "").replace(/<=\d+$/, "");
      if (primitives.has(fieldType)) continue;
      const parts = fieldType.split("/");
      const [p, n] = parts.length === 1 ? [pkg, parts[0]] : [parts[0], parts.at(-1)];
      if (p === "builtin_interfaces") continue;
      visit(p, n, false);
    }
  };
  const [pkg, , name] = type.split("/");
  visit(pkg, name, true);
  return sections.join("\n");
}

test("/tf as ROS 2 CDR decodes as Foxglove decodes it and equals dualpose integrate", { skip: skipOutsideNetns, timeout: 180000 }, async () => {
  const dir = scratch("ros2-cdr");
  const service = await startService(dir, ["--domain", DOMAIN, "--ros2", "--log-level", "info"]);
  try {
    const fox = connect(service.url, { subscribe: (ch) => ch.topic === "/tf" });
    await waitFor("serverInfo and advertise", () => fox.serverInfo && fox.channels.size > 0);
    const tf = fox.channels.get("/tf");
    assert.ok(tf, `no /tf among ${[...fox.channels.keys()]}`);
    assert.equal(tf.encoding, "cdr");
    assert.equal(tf.schemaEncoding, "ros2msg");
    assert.equal(tf.schemaName, "tf2_msgs/msg/TFMessage");
    assert.equal(tf.schema, definitionFromMsgFiles("tf2_msgs/msg/TFMessage"));
    assert.ok(fox.channels.has("dualpose/tf") && fox.channels.has("dualpose/pose/dual_quaternion"), "the JSON channels stay");
    const reader = new MessageReader(parse(tf.schema, { ros2: true }));

    const twists = makeTwists(PER_BODY);
    const sender = cliBackground(["send", "--domain", DOMAIN, "--wait-readers", "1", "--rate", "3000", "--quiet"], twists);
    assert.equal(await sender.exited, 0, sender.err());
    const total = 3 * PER_BODY;
    const decoded = () => fox.messages.get("/tf").map((m) => ({ logTime: m.logTime, msg: reader.readMessage(m.bytes) }));
    const count = () => decoded().reduce((n, m) => n + m.msg.transforms.length, 0);
    await waitFor(`${total} transforms on /tf`, () => count() >= total, 60000).catch((e) => {
      throw new Error(`${e.message}: ${count()} in ${fox.count("/tf")} messages; log:\n${service.log()}`);
    });
    assert.deepEqual(fox.errors, []);

    const expected = new Map();
    for (const line of jsonLines(cli(["integrate", "--order", "2", "--to", "position_quaternion"], twists))) expected.set(`${line.body}#${line.seq}`, line);
    const seqOf = new Map();
    for (const l of twists.trim().split("\n")) {
      const [, body, stamp, seq] = /"body":"(\w+)","stamp_ns":(\d+),"seq":(\d+)/.exec(l);
      seqOf.set(`${body}@${stamp}`, Number(seq));
    }
    const last = new Map();
    let n = 0;
    for (const { logTime, msg } of decoded()) {
      let newest = 0n;
      for (const t of msg.transforms) {
        assert.equal(t.header.frame_id, "world");
        const stamp = BigInt(t.header.stamp.sec) * 1000000000n + BigInt(t.header.stamp.nanosec);
        newest = stamp > newest ? stamp : newest;
        const seq = seqOf.get(`${t.child_frame_id}@${stamp}`);
        assert.ok(seq, `transform of ${t.child_frame_id} at ${stamp}: no such sample`);
        assert.equal(seq, (last.get(t.child_frame_id) ?? 0) + 1, `${t.child_frame_id}: in order, none missing`);
        last.set(t.child_frame_id, seq);
        const { position, orientation } = expected.get(`${t.child_frame_id}#${seq}`).position_quaternion;
        assert.deepEqual([t.transform.translation.x, t.transform.translation.y, t.transform.translation.z], position);
        assert.deepEqual([t.transform.rotation.w, t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z], orientation);
        ++n;
      }
      assert.equal(logTime, newest, "the Message Data log time is the newest stamp of the message");
    }
    assert.equal(n, total);
    assert.deepEqual([...last.values()], [PER_BODY, PER_BODY, PER_BODY]);
    fox.close();
  } finally {
    assert.equal(await service.stop(), 0, service.log());
  }
});

test("without --ros2 there is no CDR channel", { skip: skipOutsideNetns, timeout: 60000 }, async () => {
  const dir = scratch("ros2-cdr-off");
  const service = await startService(dir, ["--domain", DOMAIN, "--log-level", "info"]);
  try {
    const fox = connect(service.url, { subscribe: () => false });
    await waitFor("serverInfo and advertise", () => fox.serverInfo && fox.channels.size > 0);
    for (const ch of fox.channels.values()) assert.equal(ch.encoding, "json", ch.topic);
    fox.close();
  } finally {
    assert.equal(await service.stop(), 0, service.log());
  }
});
