// `dualpose record --ros2`: the ROS 2 profile's topics recorded as rosbag2 records them (profile
// "ros2", channels named by their ROS 2 topic, ros2msg schemas in rosbag2's form, the publishers'
// offered_qos_profiles), each body's odometry topic found while recording. Every message decodes
// with @foxglove/rosmsg2-serialization from the schema the file carries, as Foxglove decodes it,
// and every transform and odometry pose equals `dualpose integrate`'s (to 1e-12).
import assert from "node:assert/strict";
import { join } from "node:path";
import { test } from "node:test";

import { DUALPOSE, cli, decoderOf, jsonLines, makeTwists, near, openIndexed, ros2msg, scratch, skipOutsideNetns, start, startRecord, startService, toJsonl, waitFor } from "./lib.mjs";

const DOMAIN = "103";
const TOL = 1e-12;

test("a --ros2 recording is a rosbag2-style MCAP whose poses are integrate's", { skip: skipOutsideNetns, timeout: 180000 }, async () => {
  const dir = scratch("ros2-record");
  const twists = makeTwists(100);
  const input = toJsonl(twists);
  const expected = new Map(jsonLines(cli(["integrate", "--to", "position_quaternion"], input)).map((l) => [`${l.body}@${l.stamp_ns}`, l]));
  const file = join(dir, "ros2.mcap");
  const service = await startService(DOMAIN, ["--ros2"]);
  let recorder;
  try {
    recorder = await startRecord(file, DOMAIN, ["--ros2"]);
    const echo = start(DUALPOSE, ["echo", "--topic", "position_quaternion", "--count", String(twists.length), "--timeout", "60", "--domain", DOMAIN]);
    await waitFor("echo matched", () => echo.err().includes("matched"));
    // A body's odometry topic appears with the body, and a recorder records it from the moment it
    // has found it (volatile, as rosbag2 records it): one sender, that sends each body's first
    // sample, then, once the recorder has had time to find the three topics, the rest.
    const send = start(DUALPOSE, ["send", "--domain", DOMAIN, "--wait-readers", "1", "--rate", "2000", "--quiet"], null);
    send.child.stdin.write(toJsonl(twists.slice(0, 3)));
    await new Promise((r) => setTimeout(r, 1500));
    send.child.stdin.end(toJsonl(twists.slice(3)));
    assert.equal(await send.exited, 0, send.err());
    assert.equal(await echo.exited, 0, echo.err());
    await new Promise((r) => setTimeout(r, 1000));
  } finally {
    if (recorder) assert.equal(await recorder.stop(), 0, recorder.err());
    assert.equal(await service.stop(), 0);
  }

  const reader = await openIndexed(file);
  assert.equal(reader.header.profile, "ros2");
  const channels = new Map([...reader.channelsById.values()].map((c) => [c.topic, c]));
  const types = { "/tf": "tf2_msgs/msg/TFMessage", "/dualpose/twist": "geometry_msgs/msg/TwistStamped" };
  for (const body of ["arm", "tool", "probe"]) types[`/dualpose/${body}/odom`] = "nav_msgs/msg/Odometry";
  assert.deepEqual([...channels.keys()].sort(), Object.keys(types).sort());
  for (const [topic, type] of Object.entries(types)) {
    const c = channels.get(topic);
    const schema = reader.schemasById.get(c.schemaId);
    assert.equal(schema.name, type, topic);
    assert.equal(schema.encoding, "ros2msg", topic);
    assert.equal(new TextDecoder().decode(schema.data), ros2msg(type), `${topic}: not rosbag2's definition`);
    assert.match(c.metadata.get("offered_qos_profiles") ?? "", /reliability: 1\n\s+durability: 2/, topic);
  }

  const topics = new Map([...reader.channelsById].map(([id, c]) => [id, c.topic]));
  const decoders = new Map([...reader.channelsById].map(([id, c]) => [id, decoderOf(c, reader.schemasById.get(c.schemaId))]));
  const seen = { tf: 0, odom: new Map() };
  const check = (body, stamp, position, orientation, what) => {
    const e = expected.get(`${body}@${BigInt(stamp.sec) * 1000000000n + BigInt(stamp.nanosec)}`);
    assert.ok(e, `${what}: no pose of ${body} at ${stamp.sec}.${stamp.nanosec}`);
    [position.x, position.y, position.z].forEach((x, k) => near(x, e.position_quaternion.position[k], TOL, `${what} position`));
    [orientation.w, orientation.x, orientation.y, orientation.z].forEach((x, k) => near(x, e.position_quaternion.orientation[k], TOL, `${what} orientation`));
  };
  for await (const m of reader.readMessages({ validateCrcs: true })) {
    const topic = topics.get(m.channelId);
    const msg = decoders.get(m.channelId)(m.data);
    if (topic === "/tf") {
      for (const t of msg.transforms) {
        assert.equal(t.header.frame_id, "world");
        check(t.child_frame_id, t.header.stamp, t.transform.translation, t.transform.rotation, "/tf"), seen.tf++;
      }
    } else if (topic.endsWith("/odom")) {
      assert.equal(`/dualpose/${msg.child_frame_id}/odom`, topic);
      check(msg.child_frame_id, msg.header.stamp, msg.pose.pose.position, msg.pose.pose.orientation, topic);
      seen.odom.set(msg.child_frame_id, [...(seen.odom.get(msg.child_frame_id) ?? []), msg.header.stamp.nanosec]);
    }
  }
  // Every pose on /tf; every pose with a twist (all but each body's first) on its odometry topic.
  assert.equal(seen.tf, twists.length);
  for (const body of ["arm", "tool", "probe"]) {
    const stamps = twists.filter((t) => t.body === body).slice(1).map((t) => t.stamp_ns % 1e9);
    assert.deepEqual(seen.odom.get(body) ?? [], stamps, `${body}: not every odometry message`);
  }
});
