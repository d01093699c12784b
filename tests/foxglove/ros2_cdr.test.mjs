// With the ROS 2 profile on, the Foxglove server also offers the profile's messages as ROS 2 CDR,
// as a ROS 2 Foxglove bridge would: "/tf" (tf2_msgs/msg/TFMessage, encoding "cdr", schemaEncoding
// "ros2msg"). The real @foxglove/ws-protocol client subscribes; each message is decoded as Foxglove
// decodes it, with @foxglove/rosmsg (the advertised schema text) and
// @foxglove/rosmsg2-serialization, and every transform equals `dualpose integrate` over the same
// samples, bit for bit; the schema is the one the .msg files of idl/ros2/msg give.
import assert from "node:assert/strict";
import { readFileSync, writeFileSync } from "node:fs";
import { join } from "node:path";
import { test } from "node:test";

import { parse } from "@foxglove/rosmsg";
import { MessageReader } from "@foxglove/rosmsg2-serialization";

import { SOURCE_DIR, cli, cliBackground, connect, jsonLines, makeTwists, scratch, skipOutsideNetns, startService, waitFor } from "./lib.mjs";

const DOMAIN = "114";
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

/// The rotation matrix of a unit quaternion [w, x, y, z].
function rotation([w, x, y, z]) {
  return [
    [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
    [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
    [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
  ];
}
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const transposeTimes = (R, v) => [0, 1, 2].map((j) => R[0][j] * v[0] + R[1][j] * v[1] + R[2][j] * v[2]);

test("every body gets its own /dualpose/<body>/odom channel at run time, as ROS 2 CDR, withdrawn when it is gone", { skip: skipOutsideNetns, timeout: 180000 }, async () => {
  const dir = scratch("ros2-odom");
  const service = await startService(dir, ["--domain", DOMAIN, "--ros2", "--body-idle-s", "2", "--log-level", "info"]);
  try {
    const isOdom = (ch) => /^\/dualpose\/.+\/odom$/.test(ch.topic);
    const fox = connect(service.url, { subscribe: isOdom });
    await waitFor("serverInfo and advertise", () => fox.serverInfo && fox.channels.size > 0);
    assert.deepEqual([...fox.channels.values()].filter(isOdom), [], "no body yet: no odometry channel");

    // Three bodies, and one whose name cannot be in a ROS 2 topic name (a token starting with a
    // digit): it is on /tf but gets no odometry channel, as on DDS.
    const twists = makeTwists(PER_BODY) + `{"body":"2fast","stamp_ns":1765000000123456789,"seq":1,"frame":"body","twist":{"primal":[0,0,1],"dual":[1,0,0]}}\n`;
    const sender = cliBackground(["send", "--domain", DOMAIN, "--wait-readers", "1", "--rate", "3000", "--quiet"], twists);
    assert.equal(await sender.exited, 0, sender.err());
    const bodies = ["arm", "tool", "probe"];
    const topic = (b) => `/dualpose/${b}/odom`;
    await waitFor("an odometry channel per body, advertised at run time", () => bodies.every((b) => fox.channels.has(topic(b))));
    for (const b of bodies) {
      const ch = fox.channels.get(topic(b));
      assert.equal(ch.encoding, "cdr");
      assert.equal(ch.schemaEncoding, "ros2msg");
      assert.equal(ch.schemaName, "nav_msgs/msg/Odometry");
      assert.equal(ch.schema, definitionFromMsgFiles("nav_msgs/msg/Odometry"));
    }
    const reader = new MessageReader(parse(fox.channels.get(topic("arm")).schema, { ros2: true }));
    // The first poses may come before the subscription: every later one is there, in order.
    await waitFor(`the last odometry of every body`, () =>
      bodies.every((b) => fox.messages.get(topic(b)).some((m) => m.logTime === BigInt(1765000000123456789n + BigInt(PER_BODY - 1) * 1000000n + BigInt(bodies.indexOf(b)) * 17n))),
    ).catch((e) => {
      throw new Error(`${e.message}: ${bodies.map((b) => fox.count(topic(b)))}; log:\n${service.log()}`);
    });
    assert.ok(!fox.channels.has(topic("2fast")), "no channel for a name ROS cannot take");
    assert.deepEqual(fox.errors, []);

    // By body and seq: a stamp above 2^53 does not survive JSON.parse as a number.
    const expected = new Map();
    for (const line of jsonLines(cli(["integrate", "--order", "2", "--to", "position_quaternion"], twists))) expected.set(`${line.body}#${line.seq}`, line);
    const sample = new Map();
    for (const l of twists.trim().split("\n")) {
      const j = JSON.parse(l.replace(/"stamp_ns":(\d+)/, '"stamp_ns":"$1"'));
      sample.set(`${j.body}@${j.stamp_ns}`, j);
    }
    for (const b of bodies) {
      let previous = 0n;
      const messages = fox.messages.get(topic(b));
      // The channel is advertised once the body's odometry writer exists (made on the service's
      // main loop, after its first pose), so the subscription starts some poses in: of those sent
      // from the first one received on, most arrive.
      assert.ok(messages.length > 0, `${b}: no odometry`);
      const first = (messages[0].logTime - 1765000000123456789n - BigInt(bodies.indexOf(b)) * 17n) / 1000000n;
      assert.ok(messages.length > (PER_BODY - Number(first)) / 2, `${b}: ${messages.length} messages from sample ${first} on`);
      for (const { logTime, bytes } of messages) {
        const odom = reader.readMessage(bytes);
        const stamp = BigInt(odom.header.stamp.sec) * 1000000000n + BigInt(odom.header.stamp.nanosec);
        assert.equal(logTime, stamp, "the log time is the stamp");
        assert.ok(stamp > previous, `${b}: in order: ${stamp} after ${previous} (${messages.length} messages)`);
        previous = stamp;
        assert.equal(odom.header.frame_id, "world");
        assert.equal(odom.child_frame_id, b);
        const s = sample.get(`${b}@${stamp}`);
        assert.ok(s, `${b} at ${stamp}: no such sample`);
        const want = expected.get(`${b}#${s.seq}`);
        const p = odom.pose.pose;
        assert.deepEqual([p.position.x, p.position.y, p.position.z], want.position_quaternion.position);
        const q = [p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z];
        assert.deepEqual(q, want.position_quaternion.orientation);
        // The twist in the body's own axes (docs/ros2.md): a body-frame sample as sent; a
        // space-frame one (arm) as R^T w and R^T (v + w x p), p the body's position (the adjoint of
        // the inverse pose).
        const t = odom.twist.twist;
        const got = [t.angular.x, t.angular.y, t.angular.z, t.linear.x, t.linear.y, t.linear.z];
        let wantTwist;
        if (s.frame === "body") {
          wantTwist = [...s.twist.primal, ...s.twist.dual];
        } else {
          const R = rotation(q);
          const pos = want.position_quaternion.position;
          const w = s.twist.primal;
          const v = s.twist.dual.map((x, i) => x + cross(w, pos)[i]);
          wantTwist = [...transposeTimes(R, w), ...transposeTimes(R, v)];
        }
        for (let i = 0; i < 6; i++) assert.ok(Math.abs(got[i] - wantTwist[i]) < 1e-12, `${b} at ${stamp}: twist ${got} != ${wantTwist}`);
        assert.ok(odom.pose.covariance.every((c) => c === 0) && odom.twist.covariance.every((c) => c === 0));
      }
    }

    // A client that connects later is advertised the channels at once.
    const late = connect(service.url, { subscribe: () => false });
    await waitFor("the late client's advertise", () => late.serverInfo && bodies.every((b) => late.channels.has(topic(b))));
    assert.ok(!late.channels.has(topic("2fast")));

    // Idle for --body-idle-s: each body is gone, and its channel is withdrawn from both clients.
    const ids = bodies.map((b) => fox.channels.get(topic(b)).id).sort();
    await waitFor("unadvertise of every odometry channel", () => ids.every((id) => fox.unadvertised.includes(id) && late.unadvertised.includes(id)), 20000).catch((e) => {
      throw new Error(`${e.message}: ${fox.unadvertised} / ${late.unadvertised}; log:\n${service.log()}`);
    });
    assert.deepEqual([...new Set(fox.unadvertised)].sort(), ids, "only the odometry channels");
    assert.deepEqual(fox.errors, []);
    fox.close();
    late.close();
  } finally {
    assert.equal(await service.stop(), 0, service.log());
  }
});

test("foxglove.max_body_channels caps the bodies with channels of their own", { skip: skipOutsideNetns, timeout: 120000 }, async () => {
  const dir = scratch("ros2-odom-cap");
  const config = join(dir, "dualposed.toml");
  writeFileSync(config, "[foxglove]\nmax_body_channels = 2\n");
  const service = await startService(dir, ["--domain", DOMAIN, "--ros2", "--config", config, "--log-level", "info"]);
  try {
    const fox = connect(service.url, { subscribe: (ch) => ch.topic === "/tf" });
    await waitFor("serverInfo and advertise", () => fox.serverInfo && fox.channels.size > 0);
    const sender = cliBackground(["send", "--domain", DOMAIN, "--wait-readers", "1", "--rate", "3000", "--quiet"], makeTwists(20));
    assert.equal(await sender.exited, 0, sender.err());
    await waitFor("the cap in the log", () => service.log().includes("foxglove.max_body_channels"));
    await waitFor("transforms on /tf", () => fox.count("/tf") > 0);
    const odom = [...fox.channels.values()].filter((ch) => ch.topic.endsWith("/odom"));
    assert.equal(odom.length, 2, odom.map((c) => c.topic).join(" "));
    fox.close();
  } finally {
    assert.equal(await service.stop(), 0, service.log());
  }
});
