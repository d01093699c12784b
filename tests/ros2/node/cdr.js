// The independent ROS 2 serializer of the tests: @foxglove/rosmsg2-serialization (what Foxglove
// uses to read ROS 2 CDR), with the message layouts taken from the ROS 2 Humble .msg files in
// idl/ros2/msg/ (not from dualpose's IDL).
//
//   node cdr.js MSG_DIR decode < lines > lines   {"type":"nav_msgs/msg/Odometry","cdr":"<hex>"}
//                                                 -> {"type":..,"message":{..},"consumed":N}  (bytes read, header included)
//   node cdr.js MSG_DIR encode < lines > lines   {"type":..,"message":{..}} -> {"type":..,"cdr":"<hex>"}
//
// Numbers that JSON cannot carry (-0, NaN, +-Infinity) travel as the strings "-0", "NaN", ...
"use strict";
const fs = require("fs");
const path = require("path");
const { parse } = require("@foxglove/rosmsg");
const { MessageReader, MessageWriter } = require("@foxglove/rosmsg2-serialization");

const [msgDir, mode] = process.argv.slice(2);
if (!msgDir || (mode !== "decode" && mode !== "encode")) {
  process.stderr.write("usage: node cdr.js MSG_DIR decode|encode < in > out\n");
  process.exit(2);
}

const PRIMITIVES = new Set(["bool", "byte", "char", "int8", "uint8", "int16", "uint16", "int32", "uint32",
  "int64", "uint64", "float32", "float64", "string", "wstring"]);
// The serializer knows builtin_interfaces/Time and Duration itself (as "time" and "duration").
const BUILTIN = new Set(["builtin_interfaces/Time", "builtin_interfaces/Duration"]);

/// "pkg/msg/Name" -> the .msg text.
function msgText(pkg, name) {
  return fs.readFileSync(path.join(msgDir, pkg, "msg", name + ".msg"), "utf8");
}

/// The concatenated definition of a type and everything it uses, in the rosbag2 / ros2msg form.
function fullDefinition(type) {
  const [pkg, , name] = type.split("/");
  const seen = new Set();
  const sections = [];
  const visit = (p, n, root) => {
    const key = p + "/" + n;
    if (seen.has(key)) return;
    seen.add(key);
    const text = msgText(p, n);
    sections.push(root ? text : "=".repeat(80) + "\nMSG: " + key + "\n" + text);
    for (const line of text.split("\n")) {
      const stripped = line.replace(/#.*/, "").trim();
      if (!stripped) continue;
      const fieldType = stripped.split(/\s+/)[0].replace(/\[.*\]$/, "").replace(/<=\d+$/, "");
      if (PRIMITIVES.has(fieldType)) continue;  // primitive fields, constants and defaults among them
      const parts = fieldType.split("/");
      const dep = parts.length === 1 ? [p, parts[0]] : [parts[0], parts[parts.length - 1]];
      if (BUILTIN.has(dep[0] + "/" + dep[1])) continue;
      visit(dep[0], dep[1], false);
    }
  };
  visit(pkg, name, true);
  return sections.join("\n");
}

const codecs = new Map();
function codec(type) {
  if (!codecs.has(type)) {
    const definitions = parse(fullDefinition(type), { ros2: true });
    codecs.set(type, { reader: new MessageReader(definitions), writer: new MessageWriter(definitions) });
  }
  return codecs.get(type);
}

function toJson(value) {
  return JSON.stringify(value, (_key, v) => {
    if (ArrayBuffer.isView(v)) return Array.from(v);
    if (typeof v === "number") {
      if (Object.is(v, -0)) return "-0";
      if (!Number.isFinite(v)) return String(v);
    }
    if (typeof v === "bigint") return v.toString();
    return v;
  });
}

function fromJson(text) {
  return JSON.parse(text, (_key, v) => (v === "-0" ? -0 : v === "NaN" ? NaN : v === "Infinity" ? Infinity
    : v === "-Infinity" ? -Infinity : v));
}

const out = [];
for (const line of fs.readFileSync(0, "utf8").split("\n")) {
  if (!line.trim()) continue;
  const input = fromJson(line);
  const { reader, writer } = codec(input.type);
  if (mode === "decode") {
    const message = reader.readMessage(Buffer.from(input.cdr, "hex"));
    out.push(toJson({ type: input.type, message, consumed: reader.lastReadByteLength() }));
  } else {
    out.push(toJson({ type: input.type, cdr: Buffer.from(writer.writeMessage(input.message)).toString("hex") }));
  }
}
process.stdout.write(out.join("\n") + (out.length ? "\n" : ""));
