/**
 * The history panel: the server's snapshots of the project (newest first), a button
 * that takes one now, and for each a preview (its scene in the viewport until "Back to
 * live") and a restore (the live document is edited to equal the snapshot: a new edit
 * that every user sees; nothing is lost, the state it replaced is a snapshot too).
 */
import { apiJson } from "../api";
import type { Workspace } from "../workspace";
import { h } from "./dom";

interface Snapshot { id: string | number; time: number; author: string | null; updates: number }

const REFRESH_AFTER_EDITS_MS = 4000;

export function installHistory(ws: Workspace): void {
  const { studio } = ws;
  const base = `/api/projects/${studio.projectId}/history`;
  const list = h("ul", { class: "history", "aria-label": "Snapshots" });
  const state = h("p", { class: "history-state", role: "status" });
  const me = () => (studio.awareness.getLocalState()?.user as { name?: string } | undefined)?.name ?? null;
  let previewing: string | null = null;
  let open = false;

  async function refresh() {
    let snaps: Snapshot[];
    try {
      snaps = await apiJson<Snapshot[]>(base);
    } catch (err) {
      state.textContent = `History unavailable: ${(err as Error).message}`;
      return;
    }
    state.textContent = previewing !== null ? `Previewing snapshot ${previewing}` : snaps.length ? "" : "No snapshots yet.";
    list.replaceChildren(...snaps.map(row));
  }

  function row(s: Snapshot): HTMLElement {
    const sid = String(s.id);
    const when = new Date(s.time * 1000).toLocaleString();
    const label = `${when}${s.author ? ` · ${s.author}` : ""} · ${s.updates} edit(s)`;
    const preview = h("button", { type: "button", "aria-label": `Preview snapshot ${sid}`, text: "Preview" });
    preview.addEventListener("click", () => {
      previewing = sid;
      void ws.preview(`${base}/${encodeURIComponent(sid)}/scene.glb`).then(refresh);
    });
    const restore = h("button", { type: "button", "aria-label": `Restore snapshot ${sid}`, text: "Restore" });
    restore.addEventListener("click", async () => {
      if (!confirm(`Restore the project to the snapshot of ${when}? The current state is kept as a snapshot.`)) return;
      try {
        await apiJson(`${base}/${encodeURIComponent(sid)}/restore`, "POST", { author: me() });
        studio.notify(`Restored the snapshot of ${when}`);
        await back();
      } catch (err) {
        studio.notify((err as Error).message, "error");
      }
    });
    return h("li", { class: "snapshot", "data-snapshot": sid }, h("span", { text: label }), " ", preview, " ", restore);
  }

  async function back() {
    previewing = null;
    await ws.preview(null);
    await refresh();
  }

  const take = h("button", { type: "button", text: "Take snapshot" });
  take.addEventListener("click", async () => {
    try {
      await apiJson(base, "POST", { author: me() });
      await refresh();
    } catch (err) {
      studio.notify((err as Error).message, "error");
    }
  });
  const live = h("button", { type: "button", text: "Back to live" });
  live.addEventListener("click", () => { void back(); });

  // snapshots are also taken every so many edits: look again a while after edits
  let timer: ReturnType<typeof setTimeout> | null = null;
  studio.doc.on("update", () => {
    if (timer !== null || !open) return;
    timer = setTimeout(() => { timer = null; void refresh(); }, REFRESH_AFTER_EDITS_MS);
  });

  // closed at first: the list is fetched when someone opens the panel
  ws.layout.register("history", "History", (el) => {
    el.append(h("div", { class: "history-actions" }, take, " ", live), state, list);
  }, "right", { collapsed: true, onToggle: (isOpen) => { open = isOpen; if (isOpen) void refresh(); } });
}
