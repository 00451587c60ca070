// The reference client of tests/foxglove/test_foxglove_client.cpp: Foxglove's
// own FoxgloveClient (npm @foxglove/ws-protocol, installed by the test's
// setup into the build tree) over the `ws` package, against our server.
//
//   node foxglove_client.mjs --url ws://127.0.0.1:PORT --npm DIR --channels N
//
// It subscribes to every advertised channel; once N are advertised it asks
// for a channel that does not exist, and the server's warning about it (sent
// after it took every subscription before it) prints "ready N". Each message
// is decoded as JSON. When the server closes the connection it prints one
// line, "summary {...}": serverInfo, the channels, per topic the messages and
// their timestamps, and the status messages.
import { createRequire } from "node:module";
import path from "node:path";

const arg = (name) => {
  const i = process.argv.indexOf(name);
  if (i < 0 || i + 1 >= process.argv.length) throw new Error(`missing ${name}`);
  return process.argv[i + 1];
};
const url = arg("--url");
const expected = Number(arg("--channels"));
const require = createRequire(path.join(path.resolve(arg("--npm")), "package.json"));
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const WebSocket = require("ws");

const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
const channels = new Map();
const subscriptions = new Map();
const messages = {};
const timestamps = {};
const statuses = [];
const errors = [];
let info = null;
let probed = false;
let ready = false;
const decoder = new TextDecoder();

client.on("serverInfo", (i) => {
  info = i;
});
client.on("advertise", (list) => {
  for (const ch of list) {
    channels.set(ch.id, ch);
    subscriptions.set(client.subscribe(ch.id), ch);
  }
  if (!probed && channels.size >= expected) {
    probed = true;
    client.subscribe(4000000000);
  }
});
client.on("unadvertise", (ids) => {
  for (const id of ids) channels.delete(id);
});
client.on("status", (s) => {
  statuses.push(s);
  if (probed && !ready && s.message.includes("4000000000 is not advertised")) {
    ready = true;
    process.stdout.write(`ready ${subscriptions.size}\n`);
  }
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const ch = subscriptions.get(subscriptionId);
  if (!ch) {
    errors.push(`a message for subscription ${subscriptionId}, which is not ours`);
    return;
  }
  try {
    const m = JSON.parse(decoder.decode(data));
    (messages[ch.topic] ??= []).push(m);
    (timestamps[ch.topic] ??= []).push(timestamp.toString());
  } catch (e) {
    errors.push(`${ch.topic}: ${e.message}`);
  }
});
client.on("error", (e) => errors.push(String(e && e.message ? e.message : e)));
client.on("close", () => {
  const summary = {
    serverInfo: info,
    channels: [...channels.values()],
    messages,
    timestamps,
    statuses,
    errors,
  };
  process.stdout.write(`summary ${JSON.stringify(summary)}\n`, () => process.exit(0));
});
setTimeout(() => {
  process.stdout.write("timeout: the server did not close the connection\n", () => process.exit(3));
}, 30000).unref();
