// Rebuilds the MCAP conformance inputs of tests/data/mcap/conformance from their JSON (the
// foxglove/mcap repository keeps the .mcap files in Git LFS, which its snapshots do not carry):
// each file's data-section records, laid out with the features its name lists, through the
// reference record builder of @mcap/core, exactly as the upstream generator
// (tests/conformance/scripts/generate-inputs.ts) lays them out. Every rebuilt file must have the
// SHA-256 that upstream's LFS pointer gives (SHA256SUMS here), so the bytes are upstream's.
//   node tests/mcap/conformance_inputs.mjs            # writes the .mcap files, checks SHA256SUMS
//   node tests/mcap/conformance_inputs.mjs --check    # checks the committed files only
import { createHash } from "node:crypto";
import { readFileSync, readdirSync, writeFileSync } from "node:fs";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";

import { crc32, crc32Final, crc32Init, crc32Update } from "@foxglove/crc";
import { McapChunkBuilder, McapRecordBuilder, Opcode } from "@mcap/core";

const DIR = join(dirname(fileURLToPath(import.meta.url)), "../data/mcap/conformance");

const bytes = (list) => new Uint8Array(list.map(Number));
/// The JSON form's records back as @mcap/core records (fields are [name, value] pairs, numbers as text).
function toRecord({ type, fields }) {
  const f = Object.fromEntries(fields);
  switch (type) {
    case "Schema": return { type, id: Number(f.id), name: f.name, encoding: f.encoding, data: bytes(f.data) };
    case "Channel":
      return { type, id: Number(f.id), schemaId: Number(f.schema_id), topic: f.topic, messageEncoding: f.message_encoding, metadata: new Map(Object.entries(f.metadata)) };
    case "Message":
      return { type, channelId: Number(f.channel_id), sequence: Number(f.sequence), logTime: BigInt(f.log_time), publishTime: BigInt(f.publish_time), data: bytes(f.data) };
    case "Attachment":
      return { type, name: f.name, mediaType: f.media_type, logTime: BigInt(f.log_time), createTime: BigInt(f.create_time), data: bytes(f.data) };
    case "Metadata": return { type, name: f.name, metadata: new Map(Object.entries(f.metadata)) };
    default: return undefined;
  }
}

function build(features, records) {
  const has = (x) => features.includes(x);
  const b = new McapRecordBuilder({ padRecords: has("pad") });
  b.writeMagic();
  b.writeHeader({ profile: "", library: "" });
  const chunk = has("ch") ? new McapChunkBuilder({ useMessageIndex: has("mx") }) : undefined;
  const counts = { message: 0n, channel: 0, schema: 0, attachment: 0, metadata: 0 };
  const channelMessageCounts = new Map();
  let start, end;
  const attachmentIndexes = [], metadataIndexes = [], chunkIndexes = [];
  for (const r of records) {
    if (r.type === "Schema") counts.schema++, chunk ? chunk.addSchema(r) : b.writeSchema(r);
    else if (r.type === "Channel") counts.channel++, chunk ? chunk.addChannel(r) : b.writeChannel(r);
    else if (r.type === "Message") {
      counts.message++;
      channelMessageCounts.set(r.channelId, (channelMessageCounts.get(r.channelId) ?? 0n) + 1n);
      chunk ? chunk.addMessage(r) : b.writeMessage(r);
      if (start === undefined || r.logTime < start) start = r.logTime;
      if (end === undefined || r.logTime > end) end = r.logTime;
    } else if (r.type === "Attachment") {
      counts.attachment++;
      const offset = BigInt(b.length);
      const length = b.writeAttachment(r);
      if (has("ax")) attachmentIndexes.push({ name: r.name, length, offset, dataSize: BigInt(r.data.byteLength), mediaType: r.mediaType, logTime: r.logTime, createTime: r.createTime });
    } else if (r.type === "Metadata") {
      counts.metadata++;
      const offset = BigInt(b.length);
      const length = b.writeMetadata(r);
      if (has("mdx")) metadataIndexes.push({ name: r.name, length, offset });
    }
  }
  if (chunk) {
    const chunkStartOffset = BigInt(b.length);
    const chunkLength = b.writeChunk({ compression: "", messageStartTime: chunk.messageStartTime, messageEndTime: chunk.messageEndTime, uncompressedCrc: crc32(chunk.buffer), uncompressedSize: BigInt(chunk.buffer.byteLength), records: chunk.buffer });
    const messageIndexOffsets = new Map();
    let messageIndexLength = 0n;
    for (const index of chunk.indices) {
      messageIndexOffsets.set(index.channelId, BigInt(b.length));
      messageIndexLength += b.writeMessageIndex(index);
    }
    if (has("chx"))
      chunkIndexes.push({ compression: "", messageStartTime: chunk.messageStartTime, messageEndTime: chunk.messageEndTime, uncompressedSize: BigInt(chunk.buffer.byteLength), compressedSize: BigInt(chunk.buffer.byteLength), chunkStartOffset, chunkLength, messageIndexLength, messageIndexOffsets });
  }
  b.writeDataEnd({ dataSectionCrc: crc32(b.buffer) });
  const summaryStart = BigInt(b.length);
  const group = (write) => {
    const at = BigInt(b.length);
    write();
    return [at, BigInt(b.length) - at];
  };
  const schemas = group(() => has("rsh") && records.filter((r) => r.type === "Schema").forEach((r) => b.writeSchema(r)));
  const channels = group(() => has("rch") && records.filter((r) => r.type === "Channel").forEach((r) => b.writeChannel(r)));
  const statistics = group(() => has("st") && b.writeStatistics({ messageCount: counts.message, channelCount: counts.channel, schemaCount: counts.schema, attachmentCount: counts.attachment, metadataCount: counts.metadata, chunkCount: chunk ? 1 : 0, messageStartTime: start ?? 0n, messageEndTime: end ?? 0n, channelMessageCounts }));
  const metadata = group(() => metadataIndexes.forEach((r) => b.writeMetadataIndex(r)));
  const attachments = group(() => attachmentIndexes.forEach((r) => b.writeAttachmentIndex(r)));
  const chunks = group(() => chunkIndexes.forEach((r) => b.writeChunkIndex(r)));
  const hasSummary = BigInt(b.length) !== summaryStart;
  let summaryOffsetStart = 0n;
  if (has("sum")) {
    summaryOffsetStart = BigInt(b.length);
    for (const [opcode, [groupStart, groupLength]] of [[Opcode.SCHEMA, schemas], [Opcode.CHANNEL, channels], [Opcode.STATISTICS, statistics], [Opcode.METADATA_INDEX, metadata], [Opcode.ATTACHMENT_INDEX, attachments], [Opcode.CHUNK_INDEX, chunks]])
      if (groupLength !== 0n) b.writeSummaryOffset({ groupOpcode: opcode, groupStart, groupLength });
  }
  const buffer = b.buffer;
  let crc = crc32Update(crc32Init(), new Uint8Array(buffer.buffer, buffer.byteOffset + Number(summaryStart), buffer.byteLength - Number(summaryStart)));
  const footer = new DataView(new ArrayBuffer(25));
  footer.setUint8(0, Opcode.FOOTER);
  footer.setBigUint64(1, 20n, true);
  footer.setBigUint64(9, hasSummary ? summaryStart : 0n, true);
  footer.setBigUint64(17, summaryOffsetStart, true);
  crc = crc32Final(crc32Update(crc, footer));
  b.writeFooter({ summaryStart: hasSummary ? summaryStart : 0n, summaryOffsetStart, summaryCrc: crc });
  b.writeMagic();
  return b.buffer;
}

const check = process.argv.includes("--check");
const sums = new Map(readFileSync(join(DIR, "SHA256SUMS"), "utf8").trim().split("\n").map((l) => l.split(/\s+/).reverse()));
let failed = 0;
for (const name of readdirSync(DIR).filter((n) => n.endsWith(".json")).sort()) {
  const file = name.replace(/\.json$/, ".mcap");
  const json = JSON.parse(readFileSync(join(DIR, name), "utf8"));
  const features = json.meta.variant.features;
  const dataRecords = [];
  for (const r of json.records) {
    if (r.type === "DataEnd") break;
    const record = toRecord(r);
    if (record) dataRecords.push(record);
  }
  const data = check ? readFileSync(join(DIR, file)) : build(features, dataRecords);
  const sha = createHash("sha256").update(data).digest("hex");
  if (sha !== sums.get(file)) {
    console.log(`MISMATCH ${file}: sha256 ${sha}, upstream ${sums.get(file)}`);
    failed++;
    continue;
  }
  if (!check) writeFileSync(join(DIR, file), data);
  console.log(`ok ${file} (${data.byteLength} bytes)`);
}
process.exit(failed ? 1 : 0);
