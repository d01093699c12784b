// A user's Foxglove against dualposed: the real @foxglove/ws-protocol client connects, subscribes
// to every advertised channel and decodes every message; each message is validated against the
// JSON Schema its channel advertised (ajv) and compared with `dualpose integrate` over the same
// samples: bit for bit (the same doubles after JSON.parse) for every form but the order-1
// Rodrigues channel, which `integrate` cannot print at the service's integrator order 2 and is
// compared with `dualpose convert --order 1` of the integrated pose to 1e-12.
import assert from "node:assert/strict";
import { writeFileSync } from "node:fs";
import { join } from "node:path";
import { test } from "node:test";

import Ajv2020 from "ajv/dist/2020.js";

import { cli, cliBackground, connect, jsonLines, makeTwists, scratch, skipOutsideNetns, startService, waitFor } from "./lib.mjs";

const DOMAIN = "110";
const PER_BODY = 300;
const FORMS = ["dual_quaternion", "dual_tensor", "matrix", "position_quaternion", "rodrigues", "screw", "exponential"];

test("every channel decodes and equals dualpose integrate", { skip: skipOutsideNetns, timeout: 180000 }, async () => {
  const dir = scratch("channels");
  const config = join(dir, "dualposed.toml");
  writeFileSync(config, "[foxglove]\nclient_queue = 1000000\n"); // this test checks values, not drops
  const service = await startService(dir, ["--domain", DOMAIN, "--config", config, "--log-level", "info"]);
  try {
    const fox = connect(service.url);
    await waitFor("serverInfo and advertise", () => fox.serverInfo && fox.channels.size > 0);
    assert.match(fox.serverInfo.name, /^dualposed /);

    // The channels: every form (rodrigues once per configured order), the transforms, the status.
    const poseTopics = FORMS.flatMap((f) => (f === "rodrigues" ? ["rodrigues/1", "rodrigues/2"] : [f])).map((f) => `dualpose/pose/${f}`);
    assert.deepEqual([...fox.channels.keys()].sort(), [...poseTopics, "dualpose/tf", "dualpose/status"].sort());
    const ajv = new Ajv2020({ strict: false, allErrors: true });
    const validators = new Map();
    for (const [topic, ch] of fox.channels) {
      assert.equal(ch.encoding, "json", topic);
      assert.equal(ch.schemaEncoding, "jsonschema", topic);
      validators.set(topic, ajv.compile(JSON.parse(ch.schema)));
    }
    assert.equal(fox.channels.get("dualpose/tf").schemaName, "foxglove.FrameTransforms");

    const twists = makeTwists(PER_BODY);
    const sender = cliBackground(["send", "--domain", DOMAIN, "--wait-readers", "1", "--rate", "3000", "--quiet"], twists);
    assert.equal(await sender.exited, 0, sender.err());
    const total = 3 * PER_BODY;
    await waitFor(`${total} messages on every pose channel`, () => poseTopics.every((t) => fox.count(t) >= total), 60000);
    const transforms = () => fox.messages.get("dualpose/tf").reduce((n, m) => n + m.json.transforms.length, 0);
    await waitFor(`${total} transforms`, () => transforms() >= total);
    const statusCount = fox.count("dualpose/status");
    await waitFor("a status after the stream", () => fox.count("dualpose/status") > statusCount + 1, 10000);

    // Nothing but what was asked for, every message valid against its channel's schema.
    for (const t of poseTopics) assert.equal(fox.count(t), total, t);
    assert.equal(transforms(), total);
    for (const [topic, list] of fox.messages)
      for (const m of list) assert.ok(validators.get(topic)(m.json), `${topic}: ${JSON.stringify(validators.get(topic).errors)} in ${m.text}`);
    assert.deepEqual(fox.errors, []);

    // The offline computation of the same samples.
    const expected = new Map();
    for (const line of jsonLines(cli(["integrate", "--order", "2", "--to", FORMS.join(",")], twists)))
      expected.set(`${line.body}#${line.seq}`, line);
    const expectedText = new Map(); // the stamp as printed (exact), by body and seq
    for (const l of twists.trim().split("\n")) {
      const [, body, stamp, seq] = /"body":"(\w+)","stamp_ns":(\d+),"seq":(\d+)/.exec(l);
      expectedText.set(`${body}#${seq}`, stamp);
    }
    const order1 = new Map();
    const dq = [...expected.values()].map((l) => JSON.stringify({ dual_quaternion: l.dual_quaternion })).join("\n") + "\n";
    const converted = jsonLines(cli(["convert", "--to", "rodrigues", "--order", "1"], dq));
    [...expected.keys()].forEach((k, i) => order1.set(k, converted[i].rodrigues));

    const checkEnvelope = (topic, m) => {
      const key = `${m.json.body}#${m.json.seq}`;
      const stamp = expectedText.get(key);
      assert.ok(stamp, `${topic}: unexpected ${key}`);
      assert.match(m.text, new RegExp(`"stamp_ns":${stamp},`), `${topic} ${key}: stamp_ns as sent`);
      assert.equal(BigInt(m.json.timestamp.sec) * 1000000000n + BigInt(m.json.timestamp.nsec), BigInt(stamp));
      assert.equal(m.logTime, BigInt(stamp), `${topic} ${key}: Message Data log time`);
      return key;
    };
    for (const form of FORMS) {
      for (const topic of form === "rodrigues" ? ["dualpose/pose/rodrigues/1", "dualpose/pose/rodrigues/2"] : [`dualpose/pose/${form}`]) {
        const lastSeq = new Map();
        for (const m of fox.messages.get(topic)) {
          const key = checkEnvelope(topic, m);
          // In order, none missing, per body.
          assert.equal(m.json.seq, (lastSeq.get(m.json.body) ?? 0) + 1, `${topic} ${key}: in order`);
          lastSeq.set(m.json.body, m.json.seq);
          if (topic.endsWith("rodrigues/1")) {
            const want = order1.get(key), got = m.json.rodrigues;
            assert.deepEqual([got.order, got.branch, got.singular], [want.order, want.branch, want.singular]);
            for (const part of ["primal", "dual"])
              got.vector[part].forEach((x, i) => assert.ok(Math.abs(x - want.vector[part][i]) <= 1e-12, `${key} rodrigues/1 ${part}[${i}]`));
          } else {
            assert.deepEqual(m.json[form], expected.get(key)[form], `${topic} ${key}: bit for bit`);
          }
        }
        assert.deepEqual([...lastSeq.values()], [PER_BODY, PER_BODY, PER_BODY], topic);
      }
    }
    // foxglove.FrameTransforms: world -> body, the position and orientation of position_quaternion.
    for (const m of fox.messages.get("dualpose/tf")) {
      for (const tf of m.json.transforms) {
        assert.equal(tf.parent_frame_id, "world");
        const want = expected.get(`${tf.child_frame_id}#${findSeq(tf)}`);
        assert.ok(want, `transform of ${tf.child_frame_id} at ${JSON.stringify(tf.timestamp)}`);
        const { position, orientation } = want.position_quaternion;
        assert.deepEqual([tf.translation.x, tf.translation.y, tf.translation.z], position);
        assert.deepEqual([tf.rotation.w, tf.rotation.x, tf.rotation.y, tf.rotation.z], orientation);
      }
    }
    // The status: the service's numbers and the server's own counters.
    const status = fox.messages.get("dualpose/status").at(-1).json;
    assert.equal(status.bodies, 3);
    assert.equal(status.twists_received, total);
    assert.equal(status.twists_rejected, 0);
    assert.equal(status.foxglove.clients, 1);
    assert.equal(status.foxglove.messages_dropped, 0);
    assert.equal(status.foxglove.updates_dropped, 0);

    // A client that subscribes later gets the latest pose of every body at once (catch-up).
    const late = connect(service.url, { subscribe: (ch) => ch.topic === "dualpose/pose/position_quaternion" });
    await waitFor("the late client's catch-up", () => late.count("dualpose/pose/position_quaternion") >= 3, 10000);
    const latest = new Map(late.messages.get("dualpose/pose/position_quaternion").map((m) => [m.json.body, m.json]));
    for (const body of ["arm", "tool", "probe"]) {
      assert.equal(latest.get(body)?.seq, PER_BODY, body);
      assert.deepEqual(latest.get(body).position_quaternion, expected.get(`${body}#${PER_BODY}`).position_quaternion);
    }
    late.close();
    fox.close();
  } finally {
    assert.equal(await service.stop(), 0, service.log());
  }
  // Seq of a transform: by its exact timestamp among the samples of its body.
  function findSeq(tf) {
    const stamp = BigInt(tf.timestamp.sec) * 1000000000n + BigInt(tf.timestamp.nsec);
    return stampToSeq.get(`${tf.child_frame_id}@${stamp}`);
  }
});

const stampToSeq = new Map();
for (const l of makeTwists(PER_BODY).trim().split("\n")) {
  const [, body, stamp, seq] = /"body":"(\w+)","stamp_ns":(\d+),"seq":(\d+)/.exec(l);
  stampToSeq.set(`${body}@${stamp}`, seq);
}
