/**
 * The status line: connection state, who is here (with a Follow button for each other
 * user), and the scene version; plus the offline banner while the connection is lost
 * (editing goes on, and Yjs merges the edits on reconnect).
 */
import type { Presence } from "../collab/follow";
import { peers } from "../collab/presence";
import type { Workspace } from "../workspace";
import { h } from "./dom";

/** The status line's feature items (`studio.status`): one span per id, in the order
 * first set, after the line's own parts. */
export function statusItems(line: HTMLElement): { set(id: string, text: string | null): void } {
  const items = new Map<string, HTMLElement>();
  return {
    set(id, text) {
      let span = items.get(id);
      if (!text) { span?.remove(); items.delete(id); return; }
      if (!span) {
        span = h("span", { class: "status-item", "data-status": id });
        items.set(id, span);
        line.append(span);
      }
      if (span.textContent !== text) span.textContent = text;
    },
  };
}

export function installStatusLine(ws: Workspace, presence: Presence): void {
  const { studio, layout } = ws;
  const connection = h("span", { class: "connection", "aria-label": "Connection", text: "Connecting…" });
  const people = h("span", { class: "people", role: "group", "aria-label": "Who is here" });
  const version = h("span", { class: "version", "aria-label": "Scene version", text: "scene —" });
  layout.status.append(connection, people, version);
  let everConnected = false;

  studio.provider.on("status", ({ status }: { status: string }) => {
    connection.textContent = status === "connected" ? "Connected" : status === "connecting" ? "Connecting…" : "Offline";
    connection.dataset.state = status;
    if (status === "connected") everConnected = true;
    const lost = status !== "connected" && everConnected;
    layout.banner.hidden = !lost;
    layout.banner.textContent = lost ? "Connection lost: you can keep editing; your edits merge when the server is back." : "";
  });

  let shown = "";
  // a refused connection: the project may be gone (deleted elsewhere): ask, at most
  // every few seconds, and stop retrying when it is
  let asked = 0;
  studio.provider.on("connection-close", () => {
    if (performance.now() - asked < 5000) return;
    asked = performance.now();
    studio.api(`/api/projects/${studio.projectId}`).then((r) => {
      if (r.status !== 404) return;
      studio.provider.disconnect();
      everConnected = false;
      layout.banner.hidden = false;
      layout.banner.textContent = "This project no longer exists on the server (deleted?): go back to the project list.";
      connection.textContent = "Closed";
    }, () => { /* the server is down: the offline banner says so */ });
  });

  function renderPeople() {
    const key = JSON.stringify([studio.awareness.getLocalState()?.user, presence.following.get(),
      peers(studio.awareness).map((p) => [p.clientId, p.user])]);
    if (key === shown) return; // camera and time updates change nothing here
    shown = key;
    const me = studio.awareness.getLocalState()?.user as { name: string; color: string } | undefined;
    const items: HTMLElement[] = [];
    if (me) items.push(h("span", { class: "peer me" }, h("span", { class: "peer-dot", style: `background:${me.color}` }), `${me.name} (you)`));
    for (const peer of peers(studio.awareness)) {
      const pressed = presence.following.get() === peer.clientId;
      const button = h("button", { type: "button", "aria-pressed": String(pressed), "aria-label": `Follow ${peer.user.name}`, text: pressed ? "Following" : "Follow" });
      button.addEventListener("click", () => presence.follow(pressed ? null : peer.clientId));
      items.push(h("span", { class: "peer", "data-client": peer.clientId },
        h("span", { class: "peer-dot", style: `background:${peer.user.color}` }), peer.user.name, " ", button));
    }
    people.replaceChildren(...items);
  }
  studio.awareness.on("change", renderPeople);
  presence.following.subscribe(renderPeople);
  renderPeople();
  studio.sceneVersion.subscribe((v) => { version.textContent = `scene ${v || "—"}`; });
}
