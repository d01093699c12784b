// A Foxglove client for the benchmark (tools/bench_service.sh, FOXGLOVE section): the real
// @foxglove/ws-protocol client subscribes to every channel dualposed advertises and decodes every
// message (JSON.parse), as Foxglove would; --stall stops reading after subscribing (the kernel
// buffers fill, then the server's queue for it drops). Runs until SIGINT/SIGTERM, then prints
// {"messages":N,"bytes":B} on stdout.
// Usage: node tests/foxglove/subscribe_all.mjs ws://127.0.0.1:PORT [--stall]
import foxglove from "@foxglove/ws-protocol"; // CommonJS
import WebSocket from "ws";

const { FoxgloveClient } = foxglove;
const [url, mode] = process.argv.slice(2);
const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
const client = new FoxgloveClient({ ws });
const decoder = new TextDecoder();
let messages = 0, bytes = 0;
client.on("advertise", (channels) => {
  for (const c of channels) client.subscribe(c.id);
  if (mode === "--stall") setTimeout(() => ws._socket.pause(), 100);
});
client.on("message", ({ data }) => {
  JSON.parse(decoder.decode(data));
  messages++;
  bytes += data.byteLength;
});
client.on("error", (e) => console.error(`subscribe_all: ${e}`));
const done = () => {
  console.log(JSON.stringify({ messages, bytes }));
  process.exit(0);
};
setInterval(() => {}, 1 << 30); // a paused socket alone does not keep node running
process.on("SIGINT", done);
process.on("SIGTERM", done);
