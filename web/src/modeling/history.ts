/**
 * The history panel (View → History): the server's snapshots of the project
 * (`GET /api/projects/{id}/history`, newest first), "Snapshot now"
 * (`POST …/history`), a preview of a snapshot (its `scene.glb`, shown in the
 * viewport's overlay in place of the live scene) and restore
 * (`POST …/history/{sid}/restore`: the live document is edited to equal the
 * snapshot, as a new edit, so nothing is lost).
 */
import * as THREE from "three";
import { GLTFLoader } from "three/examples/jsm/loaders/GLTFLoader.js";
import type { Studio } from "../studio";
import { button, element } from "./dom";
import { isKinegraphMaterial } from "./shading";

export interface Snapshot {
  id: string; // the server's snapshot number, as text
  time: number; // seconds since the epoch
  author: string | null;
  updates: number;
}

/** A snapshot's line in the list: local date and time, author, update count. */
export function describeSnapshot(s: Snapshot, locale?: string): string {
  const when = new Date(s.time * 1000).toLocaleString(locale, { dateStyle: "short", timeStyle: "medium" });
  const who = s.author ? ` by ${s.author}` : "";
  return `${when}${who} (${s.updates} update${s.updates === 1 ? "" : "s"})`;
}

/** The snapshots of an answer, newest first; malformed entries dropped. */
export function parseSnapshots(data: unknown): Snapshot[] {
  if (!Array.isArray(data)) return [];
  return data
    .filter((s): s is Record<string, unknown> => !!s && typeof s === "object"
      && (typeof (s as { id?: unknown }).id === "string" || typeof (s as { id?: unknown }).id === "number"))
    .map((s) => ({
      id: String(s.id),
      time: typeof s.time === "number" ? s.time : 0,
      author: typeof s.author === "string" ? s.author : null,
      updates: typeof s.updates === "number" ? s.updates : 0,
    }))
    .sort((a, b) => b.time - a.time);
}

export function installHistory(studio: Studio, materials: (source: THREE.Material, mesh: THREE.Mesh) => THREE.Material) {
  let list: HTMLElement;
  let info: HTMLElement;
  let previewing: string | null = null;
  const preview = new THREE.Group();
  preview.name = "history preview";
  studio.viewport.overlay.add(preview);
  const hiddenLive: THREE.Object3D[] = [];

  const base = () => `/api/projects/${encodeURIComponent(studio.projectId)}/history`;

  function mount(el: HTMLElement) {
    el.classList.add("kg-history");
    info = element("p", "", "kg-history-info");
    info.setAttribute("role", "status");
    list = element("ul");
    list.setAttribute("aria-label", "Snapshots");
    const snap = button("Snapshot now", () => void snapshot());
    const refresh = button("Refresh", () => void load());
    el.append(snap, refresh, info, list);
  }

  async function load() {
    let data: unknown;
    try {
      const r = await studio.api(base());
      if (!r.ok) {
        info.textContent = r.status === 404 ? "This server keeps no history." : `The history could not be read (${r.status}).`;
        return;
      }
      data = await r.json();
    } catch {
      info.textContent = "The history could not be read (no connection).";
      return;
    }
    const snaps = parseSnapshots(data);
    info.textContent = snaps.length ? `${snaps.length} snapshot${snaps.length === 1 ? "" : "s"}` : "No snapshots yet.";
    list.replaceChildren(...snaps.map(item));
  }

  function item(s: Snapshot): HTMLLIElement {
    const li = element("li");
    li.dataset.snapshot = s.id;
    const label = element("span", describeSnapshot(s));
    const show = button(previewing === s.id ? "End preview" : "Preview", () => void togglePreview(s.id));
    show.setAttribute("aria-label", `${previewing === s.id ? "End preview of" : "Preview"} snapshot ${describeSnapshot(s)}`);
    const restore = button("Restore", () => void restoreSnapshot(s));
    restore.setAttribute("aria-label", `Restore snapshot ${describeSnapshot(s)}`);
    li.append(label, show, restore);
    return li;
  }

  async function snapshot() {
    const author = (studio.awareness.getLocalState() as { user?: { name?: string } } | null)?.user?.name;
    const r = await studio.api(base(), {
      method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(author ? { author } : {}),
    }).catch(() => null);
    if (!r || r.status !== 201) {
      studio.notify(`No snapshot was taken${r ? ` (the server answered ${r.status})` : ""}`, "error");
      return;
    }
    studio.notify("Snapshot taken");
    await load();
  }

  function endPreview() {
    for (const child of [...preview.children]) preview.remove(child);
    for (const o of hiddenLive.splice(0)) o.visible = true;
    previewing = null;
    studio.viewport.requestRender();
  }

  async function togglePreview(id: string) {
    const was = previewing;
    endPreview();
    if (was === id) {
      await load();
      return;
    }
    try {
      const gltf = await new GLTFLoader().loadAsync(`${base()}/${encodeURIComponent(id)}/scene.glb`);
      gltf.scene.traverse((o) => {
        const mesh = o as THREE.Mesh;
        if (mesh.isMesh && !Array.isArray(mesh.material)) mesh.material = materials(mesh.material, mesh);
      });
      const zUp = gltf.scene.children[0];
      if (zUp && (zUp.userData as { kinegraph?: { role?: string } }).kinegraph?.role === "z_up") zUp.quaternion.identity();
      // the live scene's meshes step aside while the snapshot shows
      studio.viewport.scene.traverse((o) => {
        const mesh = o as THREE.Mesh;
        if (mesh.isMesh && mesh.visible && isKinegraphMaterial(mesh.material) && !isInside(o, studio.viewport.overlay)) {
          mesh.visible = false;
          hiddenLive.push(mesh);
        }
      });
      preview.add(gltf.scene);
      previewing = id;
      studio.notify("Previewing a snapshot; Restore makes it the live document");
    } catch {
      studio.notify("The snapshot's scene could not be loaded", "error");
    }
    studio.viewport.requestRender();
    await load();
  }

  async function restoreSnapshot(s: Snapshot) {
    endPreview();
    const r = await studio.api(`${base()}/${encodeURIComponent(s.id)}/restore`, { method: "POST" }).catch(() => null);
    if (!r || !r.ok) {
      studio.notify(`The snapshot was not restored${r ? ` (the server answered ${r.status})` : ""}`, "error");
      return;
    }
    studio.notify(`Restored the snapshot of ${describeSnapshot(s)}`);
    await load();
  }

  studio.panels.register("history", "History", mount, "right");
  return {
    open() {
      studio.panels.show("history");
      void load();
    },
  };
}

function isInside(o: THREE.Object3D, group: THREE.Object3D): boolean {
  for (let p: THREE.Object3D | null = o; p; p = p.parent) if (p === group) return true;
  return false;
}
