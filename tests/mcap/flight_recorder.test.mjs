// The service's flight recorder (`dualposed --record`) read with the reference TypeScript libraries,
// as Foxglove and the mcap tools read it: @mcap/core's indexed reader opens the file dualposed
// finished at SIGINT (summary, statistics, CRCs), every message decodes with
// @foxglove/omgidl-serialization from the IDL the file carries, the twists are those sent and the
// poses `dualpose integrate`'s for their body and seq (to 1e-12).
import assert from "node:assert/strict";
import { join } from "node:path";
import { test } from "node:test";

import { cli, decoderOf, jsonLines, makeTwists, near, openIndexed, scratch, skipOutsideNetns, start, startService, streamRecords, toJsonl, waitFor, DUALPOSE } from "./lib.mjs";

const DOMAIN = "104";
const PER_BODY = 200;

test("the service's flight recording reads with the reference libraries", { skip: skipOutsideNetns, timeout: 120000 }, async () => {
  const file = join(scratch("flight"), "flight.mcap");
  const twists = makeTwists(PER_BODY);
  const input = toJsonl(twists);
  const expected = new Map(jsonLines(cli(["integrate", "--to", "dual_quaternion"], input)).map((l) => [`${l.body}/${l.seq}`, l]));

  const service = await startService(DOMAIN, ["--record", file]);
  try {
    const echo = start(DUALPOSE, ["echo", "--topic", "dual_quaternion", "--count", String(twists.length), "--timeout", "60", "--domain", DOMAIN]);
    await waitFor("echo matched", () => echo.err().includes("matched"));
    const send = start(DUALPOSE, ["send", "--domain", DOMAIN, "--wait-readers", "1", "--rate", "3000", "--quiet"], input);
    assert.equal(await send.exited, 0, send.err());
    assert.equal(await echo.exited, 0, echo.err());
  } finally {
    assert.equal(await service.stop(), 0, service.err());
  }

  const reader = await openIndexed(file);
  assert.match(reader.header.library, /^dualpose /);
  const topics = new Map([...reader.channelsById].map(([id, c]) => [id, c.topic]));
  assert.deepEqual([...topics.values()].sort(), ["/dualpose/frames", "dualpose/pose/dual_quaternion", "dualpose/set_pose", "dualpose/twist"]);
  const decoders = new Map([...reader.channelsById].map(([id, c]) => [id, decoderOf(c, reader.schemasById.get(c.schemaId))]));

  const sentByBody = new Map(twists.map((t) => [t.body, twists.filter((u) => u.body === t.body)]));
  const next = new Map();
  const counts = new Map();
  let total = 0, poses = 0, frames = 0, previous = 0n;
  for await (const m of reader.readMessages({ validateCrcs: true })) {
    const topic = topics.get(m.channelId);
    counts.set(m.channelId, (counts.get(m.channelId) ?? 0n) + 1n);
    total++;
    // Strictly growing, the pipeline's order; a frame has its pose's log time.
    if (topic === "/dualpose/frames") assert.equal(m.logTime, previous, "a frame's log time is its pose's");
    else assert.ok(m.logTime > previous, `log time does not grow at ${topic}`);
    previous = m.logTime;
    const msg = decoders.get(m.channelId)(m.data);
    if (topic === "dualpose/twist") {
      const i = next.get(msg.body) ?? 0;
      next.set(msg.body, i + 1);
      const s = sentByBody.get(msg.body)[i];
      assert.equal(BigInt(msg.seq), BigInt(s.seq));
      assert.equal(Number(msg.stamp_ns), s.stamp_ns);
      assert.deepEqual([msg.velocity.primal.x, msg.velocity.primal.y, msg.velocity.primal.z], s.twist.primal);
    } else if (topic === "dualpose/pose/dual_quaternion") {
      const e = expected.get(`${msg.body}/${msg.seq}`);
      assert.ok(e, `no expected pose for ${msg.body}/${msg.seq}`);
      const q = (p) => [p.w, p.x, p.y, p.z];
      [...q(msg.pose.real), ...q(msg.pose.dual)].forEach((x, k) =>
        near(x, [...e.dual_quaternion.real, ...e.dual_quaternion.dual][k], 1e-12, `${msg.body}/${msg.seq}[${k}]`));
      poses++;
    } else if (topic === "/dualpose/frames") {
      assert.equal(msg.transforms[0].parent_frame_id, "world");
      frames++;
    }
  }
  assert.equal([...next.values()].reduce((a, b) => a + b, 0), twists.length);
  assert.equal(poses, twists.length);
  assert.equal(frames, twists.length);
  assert.equal(reader.statistics.messageCount, BigInt(total));
  for (const [id, n] of reader.statistics.channelMessageCounts) assert.equal(n, counts.get(id) ?? 0n, topics.get(id));
  const records = await streamRecords(file);
  assert.ok(records.some((r) => r.type === "DataEnd" && r.dataSectionCrc !== 0));
});
