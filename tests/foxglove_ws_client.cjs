// The official npm client of the Foxglove WebSocket protocol, @foxglove/ws-protocol, on the `ws`
// package, as a Node program would use it: a tool of tests/test_viewer.py (NODE_PATH finds the
// packages the test installed).
//
//   node foxglove_ws_client.cjs URL SUBPROTOCOL TOPIC[,TOPIC...] COUNT TIMEOUT_MS
//
// SUBPROTOCOL `default` offers what the client names (FoxgloveClient.SUPPORTED_SUBPROTOCOL),
// anything else offers that. It subscribes to each TOPIC once advertised and prints one JSON
// line per event (open, serverInfo, advertise, message with its payload in base64); it exits 0
// once every topic has COUNT messages, 1 with one line on stderr on an error, a close or the
// deadline.
"use strict";

const { FoxgloveClient } = require("@foxglove/ws-protocol");
const { WebSocket } = require("ws");

const [url, offer, topicList, countText, timeoutText] = process.argv.slice(2);
if (!url || !offer || !topicList || !(Number(countText) > 0) || !(Number(timeoutText) > 0)) {
  process.stderr.write("usage: foxglove_ws_client.cjs URL SUBPROTOCOL TOPIC[,TOPIC...] COUNT TIMEOUT_MS\n");
  process.exit(2);
}
const topics = topicList.split(",");
const count = Number(countText);
const subprotocol = offer === "default" ? FoxgloveClient.SUPPORTED_SUBPROTOCOL : offer;
const print = (event) => process.stdout.write(`${JSON.stringify(event)}\n`);
const fail = (reason) => {
  process.stderr.write(`foxglove_ws_client: ${reason}\n`);
  process.exit(1);
};

const ws = new WebSocket(url, [subprotocol]);
const client = new FoxgloveClient({ ws });
const topicOf = new Map(); // subscription id -> topic
const channelTopic = new Map(); // channel id -> topic
const received = new Map(topics.map((t) => [t, 0]));
const timer = setTimeout(() => fail(`deadline: received ${JSON.stringify(Object.fromEntries(received))}`),
  Number(timeoutText));

client.on("open", () => print({ event: "open", offered: subprotocol, protocol: ws.protocol }));
client.on("error", (err) => fail(`error: ${err.message}`));
client.on("close", (event) => fail(`closed: code ${event.code} ${event.reason}`));
client.on("serverInfo", (info) => print({ event: "serverInfo", name: info.name }));
client.on("advertise", (channels) => {
  print({ event: "advertise", channels: channels.map((c) => ({ topic: c.topic, encoding: c.encoding,
    schemaName: c.schemaName, schemaEncoding: c.schemaEncoding })) });
  for (const channel of channels) {
    channelTopic.set(channel.id, channel.topic);
    if (received.has(channel.topic) && ![...topicOf.values()].includes(channel.topic)) {
      topicOf.set(client.subscribe(channel.id), channel.topic);
    }
  }
});
// foxglove-sdk 0.30 can advertise a channel a moment before it takes subscriptions to it, and
// then answers with a status naming it: subscribe to that channel once more.
client.on("status", ({ message }) => {
  const unknown = /Unknown channel ID: (\d+)/.exec(message);
  if (!unknown) return;
  const channelId = Number(unknown[1]);
  setTimeout(() => {
    const topic = channelTopic.get(channelId);
    for (const [id, t] of topicOf) if (t === topic) topicOf.delete(id);
    topicOf.set(client.subscribe(channelId), topic);
  }, 100);
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const topic = topicOf.get(subscriptionId);
  if (topic === undefined) fail(`message for unknown subscription ${subscriptionId}`);
  const payload = Buffer.from(data.buffer, data.byteOffset, data.byteLength);
  print({ event: "message", topic, logTime: timestamp.toString(), wallTimeMs: Date.now(),
    data: payload.toString("base64") });
  received.set(topic, received.get(topic) + 1);
  if ([...received.values()].every((n) => n >= count)) {
    clearTimeout(timer);
    process.exit(0);
  }
});
