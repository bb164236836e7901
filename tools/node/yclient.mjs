// A browser-stack Yjs client of the kinegraph studio, run under Node: yjs + y-websocket's
// WebsocketProvider (with the `ws` package as Node's WebSocket). It joins one project,
// publishes an awareness state with the studio's presence fields, writes the node
// WRITE_ID into the document, waits for the node READ_ID (written by another client),
// prints that node as one JSON line, and exits 0 once its own update has left.
// Usage: node tools/node/yclient.mjs ws://HOST:PORT/yjs PROJECT_ID WRITE_ID READ_ID [SECONDS]
import WebSocket from "ws";
import { WebsocketProvider } from "y-websocket";
import * as Y from "yjs";

const [serverUrl, project, writeId, readId, seconds = "30"] = process.argv.slice(2);
if (!readId) {
  console.error("usage: node yclient.mjs ws://HOST:PORT/yjs PROJECT_ID WRITE_ID READ_ID [SECONDS]");
  process.exit(2);
}
const doc = new Y.Doc();
const provider = new WebsocketProvider(serverUrl, project, doc, {
  WebSocketPolyfill: WebSocket,
  disableBc: true, // no BroadcastChannel in this process
});
const timer = setTimeout(() => {
  console.error(`yclient: no node ${readId} after ${seconds} s (synced: ${provider.synced})`);
  process.exit(1);
}, Number(seconds) * 1000);

provider.awareness.setLocalState({
  user: { name: "node client", color: "#e4572e" },
  selection: [writeId],
  camera: { position: [4, -6, 3], target: [0, 0, 0.5], up: [0, 0, 1], fov: 40 },
  time: 1.25,
  following: null,
});

const nodes = doc.getMap("nodes");
let written = false;

function finish() {
  const node = nodes.get(readId);
  if (!written || node === undefined) return;
  console.log(JSON.stringify(node instanceof Y.Map ? node.toJSON() : node));
  // wait for the socket to drain our update before closing
  const drain = setInterval(() => {
    if (!provider.ws || provider.ws.bufferedAmount === 0) {
      clearInterval(drain);
      clearTimeout(timer);
      setTimeout(() => {
        provider.destroy();
        process.exit(0);
      }, 200);
    }
  }, 20);
}

provider.on("sync", (synced) => {
  if (!synced || written) return;
  const node = new Y.Map();
  node.set("name", "written by y-websocket");
  node.set("kind", "group");
  node.set("parent", null);
  node.set("translation", [1, 2, 3]);
  nodes.set(writeId, node);
  written = true;
  finish();
});
nodes.observeDeep(finish);
