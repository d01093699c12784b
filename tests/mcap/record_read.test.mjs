// A live run of three bodies recorded by `dualpose record` with each compression (zstd, lz4, none),
// every file read with the reference TypeScript libraries as Foxglove and the mcap tools read it:
// @mcap/core's indexed reader opens it (summary, chunk indexes, statistics, summary offsets) and its
// streaming reader checks every CRC; @mcap/support decompresses the chunks; every message decodes
// with @foxglove/omgidl-serialization from the IDL the file carries; every pose equals `dualpose
// integrate`'s for its body and seq (to 1e-12); the frames channel places every body; the
// statistics count exactly what is there.
import assert from "node:assert/strict";
import { join } from "node:path";
import { test } from "node:test";

import { cli, decoderOf, jsonLines, makeTwists, near, openIndexed, scratch, skipOutsideNetns, start, startRecord, startService, streamRecords, toJsonl, waitFor, DUALPOSE } from "./lib.mjs";

const DOMAIN = "100";
const PER_BODY = 300;
const TOL = 1e-12;

/// Expected poses by "body/seq": integrate's line (every form, rodrigues of order 2) and the
/// rodrigues of order 1 of its pose (`dualpose convert`), the service's second configured order.
function expectedPoses(twists) {
  const lines = jsonLines(cli(["integrate", "--to", "dual_quaternion,dual_tensor,position_quaternion,rodrigues,screw"], twists));
  const order1 = jsonLines(cli(["convert", "--to", "rodrigues", "--order", "1"], lines.map((l) => JSON.stringify({ dual_quaternion: l.dual_quaternion })).join("\n") + "\n"));
  const out = new Map();
  lines.forEach((l, i) => out.set(`${l.body}/${l.seq}`, { ...l, rodrigues1: order1[i].rodrigues }));
  return out;
}

const vec = (v) => [v.x, v.y, v.z];
const quat = (q) => [q.w, q.x, q.y, q.z];

function checkPose(topic, m, e) {
  const what = `${topic} ${m.body}/${m.seq}`;
  const nearAll = (got, want, name) => {
    assert.equal(got.length, want.length, `${what} ${name}`);
    got.forEach((g, i) => near(g, want[i], TOL, `${what} ${name}[${i}]`));
  };
  assert.equal(BigInt(m.stamp_ns), BigInt(e.stamp_ns), what);
  switch (topic) {
    case "dualpose/pose/dual_quaternion":
      nearAll(quat(m.pose.real), e.dual_quaternion.real, "real");
      nearAll(quat(m.pose.dual), e.dual_quaternion.dual, "dual");
      break;
    case "dualpose/pose/dual_tensor":
      nearAll([...m.primal], e.dual_tensor.primal, "primal");
      nearAll([...m.dual], e.dual_tensor.dual, "dual");
      break;
    case "dualpose/pose/position_quaternion":
      nearAll(vec(m.position), e.position_quaternion.position, "position");
      nearAll(quat(m.orientation), e.position_quaternion.orientation, "orientation");
      break;
    case "dualpose/pose/rodrigues": {
      const r = m.order === 2 ? e.rodrigues : e.rodrigues1;
      assert.equal(m.order, r.order, what);
      assert.equal(m.branch, r.branch, what);
      assert.equal(m.singular, r.singular, what);
      nearAll(vec(m.vector.primal), r.vector?.primal ?? [null, null, null], "vector.primal");
      nearAll(vec(m.vector.dual), r.vector?.dual ?? [null, null, null], "vector.dual");
      break;
    }
    case "dualpose/pose/screw": {
      const s = e.screw;
      near(m.angle, s.angle, TOL, `${what} angle`);
      near(m.displacement, s.displacement, TOL, `${what} displacement`);
      nearAll(vec(m.axis.primal), s.axis?.primal ?? [null, null, null], "axis.primal");
      nearAll(vec(m.axis.dual), s.axis?.dual ?? [null, null, null], "axis.dual");
      nearAll(vec(m.point), s.point ?? [null, null, null], "point");
      near(m.pitch, s.pitch, TOL, `${what} pitch`);
      break;
    }
    default:
      assert.fail(`no expectation for ${topic}`);
  }
}

test("every recording dualpose writes reads with the reference libraries", { skip: skipOutsideNetns, timeout: 180000 }, async () => {
  const dir = scratch("record-read");
  const twists = makeTwists(PER_BODY);
  const input = toJsonl(twists);
  const expected = expectedPoses(input);
  const files = { zstd: join(dir, "zstd.mcap"), lz4: join(dir, "lz4.mcap"), none: join(dir, "none.mcap") };

  const service = await startService(DOMAIN);
  const recorders = [];
  try {
    for (const [compression, file] of Object.entries(files))
      recorders.push(await startRecord(file, DOMAIN, ["--compression", compression, "--chunk-size", "16KiB"]));
    const echo = start(DUALPOSE, ["echo", "--topic", "position_quaternion", "--count", String(twists.length), "--timeout", "60", "--domain", DOMAIN]);
    await waitFor("echo matched", () => echo.err().includes("matched"));
    const send = start(DUALPOSE, ["send", "--domain", DOMAIN, "--wait-readers", "4", "--rate", "3000", "--quiet"], input);
    assert.equal(await send.exited, 0, send.err());
    assert.equal(await echo.exited, 0, echo.err());
    await new Promise((r) => setTimeout(r, 500));
  } finally {
    for (const r of recorders) assert.equal(await r.stop(), 0, r.err());
    assert.equal(await service.stop(), 0);
  }

  for (const [compression, file] of Object.entries(files)) {
    const reader = await openIndexed(file);
    assert.equal(reader.header.profile, "", file);
    assert.match(reader.header.library, /^dualpose /);
    assert.ok(reader.chunkIndexes.length > 1, `${file}: ${reader.chunkIndexes.length} chunks`);
    for (const c of reader.chunkIndexes) assert.ok([compression === "none" ? "" : compression, ""].includes(c.compression), `${file}: ${c.compression}`);
    if (compression !== "none") assert.ok(reader.chunkIndexes.some((c) => c.compression === compression), `${file}: nothing compressed`);
    for (const op of [0x03, 0x04, 0x0b, 0x08]) assert.ok(reader.summaryOffsetsByOpcode.has(op), `${file}: no summary offset of opcode ${op}`);

    const decoders = new Map();
    for (const [id, channel] of reader.channelsById) decoders.set(id, decoderOf(channel, reader.schemasById.get(channel.schemaId)));
    const topics = new Map([...reader.channelsById].map(([id, c]) => [id, c.topic]));
    assert.deepEqual([...topics.values()].sort(), [
      "/dualpose/frames", "dualpose/pose/dual_quaternion", "dualpose/pose/dual_tensor", "dualpose/pose/position_quaternion",
      "dualpose/pose/rodrigues", "dualpose/pose/screw", "dualpose/set_pose", "dualpose/status", "dualpose/status2", "dualpose/twist",
    ]);

    const counts = new Map();
    let first, last, previous = 0n, total = 0, poses = 0, frames = 0;
    let twistIndex = new Map();
    const byBody = new Map(twists.map((t) => [t.body, twists.filter((u) => u.body === t.body)]));
    for await (const m of reader.readMessages({ validateCrcs: true })) {
      const topic = topics.get(m.channelId);
      counts.set(m.channelId, (counts.get(m.channelId) ?? 0n) + 1n);
      total++;
      assert.ok(m.logTime >= previous, `${file}: log time goes back at ${topic}`);
      previous = m.logTime;
      first ??= m.logTime;
      last = m.logTime;
      const msg = decoders.get(m.channelId)(m.data);
      if (topic === "dualpose/twist") {
        const i = twistIndex.get(msg.body) ?? 0;
        twistIndex.set(msg.body, i + 1);
        const s = byBody.get(msg.body)[i];
        assert.equal(BigInt(msg.seq), BigInt(s.seq));
        assert.equal(Number(msg.stamp_ns), s.stamp_ns);
        assert.equal(msg.frame, s.frame === "space" ? 0 : 1);
        assert.deepEqual([...vec(msg.velocity.primal), ...vec(msg.velocity.dual)], [...s.twist.primal, ...s.twist.dual]);
        assert.equal(m.sequence, s.seq);
      } else if (topic.startsWith("dualpose/pose/")) {
        const e = expected.get(`${msg.body}/${msg.seq}`);
        assert.ok(e, `${topic}: no expected pose for ${msg.body}/${msg.seq}`);
        checkPose(topic, msg, e);
        poses++;
        assert.equal(m.sequence, Number(BigInt(msg.seq) & 0xffffffffn));
      } else if (topic === "/dualpose/frames") {
        assert.equal(msg.transforms.length, 1);
        const t = msg.transforms[0];
        assert.equal(t.parent_frame_id, "world");
        const stamp = t.timestamp.sec * 1e9 + t.timestamp.nsec;
        const e = [...expected.values()].find((x) => x.body === t.child_frame_id && x.stamp_ns === stamp);
        assert.ok(e, `frames: no pose of ${t.child_frame_id} at ${stamp}`);
        vec(t.translation).forEach((x, k) => near(x, e.position_quaternion.position[k], TOL, "frames translation"));
        quat(t.rotation).forEach((x, k) => near(x, e.position_quaternion.orientation[k], TOL, "frames rotation"));
        frames++;
      } else if (topic.startsWith("dualpose/status")) {
        assert.equal(typeof msg.instance, "string");
      }
    }
    assert.equal([...twistIndex.values()].reduce((a, b) => a + b, 0), twists.length, `${file}: twists`);
    // Every pose of every body: dual_quaternion, dual_tensor, position_quaternion, rodrigues of
    // orders 1 and 2, screw; and a frame for each position_quaternion pose.
    assert.equal(poses, 6 * twists.length, `${file}: poses`);
    assert.equal(frames, twists.length, `${file}: frames`);
    const stats = reader.statistics;
    assert.equal(stats.messageCount, BigInt(total), `${file}: statistics message count`);
    assert.equal(stats.messageStartTime, first);
    assert.equal(stats.messageEndTime, last);
    assert.equal(stats.channelCount, reader.channelsById.size);
    assert.equal(stats.chunkCount, reader.chunkIndexes.length);
    for (const [id, n] of stats.channelMessageCounts) assert.equal(n, counts.get(id) ?? 0n, `${file}: channel ${topics.get(id)}`);

    // The streaming reader (every record, the data section's CRC) agrees.
    const records = await streamRecords(file);
    assert.equal(records.filter((r) => r.type === "Message").length, total);
    assert.ok(records.some((r) => r.type === "DataEnd" && r.dataSectionCrc !== 0));
  }
});
