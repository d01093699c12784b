// A minimal foxglove.websocket.v1 client for the page (the subset dualposed speaks): serverInfo,
// advertise, unadvertise and status in; subscribe out; Message Data (binary opcode 0x01) decoded.
// No build step: an ES module served by dualposed itself.

export const SUBPROTOCOL = "foxglove.websocket.v1";

export class FoxgloveConnection {
  /// handlers: { open(), close(), serverInfo(msg), advertise(channels), status(msg),
  ///             message(channel, logTimeNs: bigint, bytes: Uint8Array) }
  constructor(url, handlers) {
    this.handlers = handlers;
    this.channels = new Map(); // channel id -> channel
    this.subscriptions = new Map(); // subscription id -> channel
    this.nextSubscription = 1;
    this.ws = new WebSocket(url, [SUBPROTOCOL]);
    this.ws.binaryType = "arraybuffer";
    this.ws.onopen = () => handlers.open?.();
    this.ws.onclose = () => handlers.close?.();
    this.ws.onmessage = (event) => this.#receive(event.data);
  }

  /// Subscribes to a channel by topic; returns false if no such channel was advertised.
  subscribe(topic) {
    for (const channel of this.channels.values()) {
      if (channel.topic !== topic) continue;
      const id = this.nextSubscription++;
      this.subscriptions.set(id, channel);
      this.ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id, channelId: channel.id }] }));
      return true;
    }
    return false;
  }

  #receive(data) {
    if (typeof data === "string") {
      const msg = JSON.parse(data);
      switch (msg.op) {
        case "serverInfo":
          this.handlers.serverInfo?.(msg);
          break;
        case "advertise":
          for (const c of msg.channels) this.channels.set(c.id, c);
          this.handlers.advertise?.(msg.channels);
          break;
        case "unadvertise":
          for (const id of msg.channelIds) this.channels.delete(id);
          break;
        case "status":
          this.handlers.status?.(msg);
          break;
      }
      return;
    }
    const view = new DataView(data);
    if (view.byteLength < 13 || view.getUint8(0) !== 0x01) return; // only Message Data is expected
    const channel = this.subscriptions.get(view.getUint32(1, true));
    if (!channel) return; // unsubscribed meanwhile
    this.handlers.message?.(channel, view.getBigUint64(5, true), new Uint8Array(data, 13));
  }
}
