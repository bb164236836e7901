/**
 * Onion skin and superimposed key-frames, drawn in `viewport.overlay` from the
 * server's glb (the mixer is posed at each time, the node copied, then the mixer put
 * back at the playhead). Onion skin: translucent poses of the selected nodes at their
 * keys, or every N frames, before and after the playhead. Superimpose key-frames
 * (PLaSM++'s preview): every animated node at every storyboard segment's end (or, with
 * no storyboard timing, at every key) at once.
 */

import * as THREE from "three";
import type { Studio } from "../studio";
import * as D from "./docmodel";
import { el } from "./dom";

export interface OnionOptions { onion: boolean; mode: "keys" | "every"; every: number; count: number; superimpose: boolean }

/** Times (s) for the onion skin of a node around `now`: its key times, or every
 * `every` frames, `count` before and `count` after (the playhead's own excluded). */
export function onionTimes(keyTimes: number[], now: number, fps: number, o: OnionOptions, end: number): number[] {
  if (o.mode === "keys") {
    const before = keyTimes.filter((t) => t < now - 1e-9).slice(-o.count);
    const after = keyTimes.filter((t) => t > now + 1e-9).slice(0, o.count);
    return [...before, ...after];
  }
  const out: number[] = [];
  const step = Math.max(1, Math.round(o.every)) / fps;
  for (let k = 1; k <= o.count; k++) {
    if (now - k * step >= -1e-9) out.push(now - k * step);
    if (now + k * step <= end + 1e-9) out.push(now + k * step);
  }
  return out.sort((a, b) => a - b);
}

export function createOnion(studio: Studio, segmentEnds: () => number[]): { root: HTMLElement; refresh(): void } {
  const vp = studio.viewport, doc = studio.doc;
  const group = new THREE.Group();
  group.name = "kg-onion";
  vp.overlay.add(group);
  const o: OnionOptions = { onion: false, mode: "keys", every: 6, count: 2, superimpose: false };

  const onion = el("input", { type: "checkbox", "aria-label": "Onion skin" });
  const mode = el("select", { "aria-label": "Onion skin poses" }, el("option", { value: "keys", text: "at keys" }),
    el("option", { value: "every", text: "every N frames" }));
  const every = el("input", { type: "number", min: "1", step: "1", value: "6", "aria-label": "Every N frames" });
  const count = el("input", { type: "number", min: "1", max: "10", step: "1", value: "2", "aria-label": "Poses before and after" });
  const superimpose = el("input", { type: "checkbox", "aria-label": "Superimpose key-frames" });
  const root = el("div", { class: "kg-onion" },
    el("div", { class: "kg-panel-row" }, el("label", { class: "kg-field" }, onion, el("span", { text: "Onion skin" })), mode, every, count),
    el("div", { class: "kg-panel-row" }, el("label", { class: "kg-field" }, superimpose, el("span", { text: "Superimpose key-frames" }))));

  function keyTimesOf(node: string): number[] {
    const u = D.secondsPerUnit(D.meta(doc)), times = new Set<number>();
    for (const t of D.tracks(doc)) if (t.target === node) for (const k of t.keys) times.add((t.start + k.time) * u);
    return [...times].sort((a, b) => a - b);
  }

  function ghost(obj: THREE.Object3D, opacity: number, tint: number): THREE.Object3D {
    obj.updateWorldMatrix(true, true);
    const copy = obj.clone(true);
    copy.matrixAutoUpdate = false;
    copy.matrix.copy(obj.matrixWorld);
    copy.traverse((c) => {
      const mesh = c as THREE.Mesh;
      if (!mesh.isMesh) return;
      mesh.material = new THREE.MeshBasicMaterial({ color: tint, transparent: true, opacity, depthWrite: false });
    });
    return copy;
  }

  function rebuild(): void {
    for (const c of group.children) c.traverse((m) => { if ((m as THREE.Mesh).isMesh) ((m as THREE.Mesh).material as THREE.Material).dispose(); });
    group.clear();
    const mixer = vp.mixer();
    if (!mixer || (!o.onion && !o.superimpose)) { vp.requestRender(); return; }
    const now = studio.time.get(), fps = D.meta(doc).fps;
    const end = Math.max(0, ...vp.clips().map((c) => c.duration));
    const poses: [string, number, number][] = [];   // node, time, tint
    if (o.onion) {
      for (const id of studio.selection.get()) {
        for (const t of onionTimes(keyTimesOf(id), now, fps, o, end)) poses.push([id, t, t < now ? 0x3366ff : 0xff6633]);
      }
    }
    if (o.superimpose) {
      const animated = [...new Set(D.tracks(doc).map((t) => t.target).concat(D.paths(doc).map((p) => p.target),
        D.incrementsItems(doc).map((i) => i.target)))];
      const ends = segmentEnds();
      for (const id of animated) for (const t of (ends.length ? ends : keyTimesOf(id))) poses.push([id, t, 0x888888]);
    }
    for (const [id, t, tint] of poses) {
      const obj = vp.nodeObject(id);
      if (!obj) continue;
      mixer.setTime(t);
      group.add(ghost(obj, 0.25, tint));
    }
    // back to the playhead (the film holds its last pose past the end)
    mixer.setTime(now);
    vp.requestRender();
  }

  const read = () => {
    o.onion = onion.checked; o.superimpose = superimpose.checked;
    o.mode = mode.value === "every" ? "every" : "keys";
    o.every = Math.max(1, Math.round(Number(every.value) || 6));
    o.count = Math.min(10, Math.max(1, Math.round(Number(count.value) || 2)));
    rebuild();
  };
  for (const c of [onion, mode, every, count, superimpose]) c.addEventListener("change", read);
  let pending = false;
  const schedule = () => {
    if (pending || (!o.onion && !o.superimpose)) return;
    pending = true;
    requestAnimationFrame(() => { pending = false; rebuild(); });
  };
  studio.time.subscribe(() => { if (o.onion) schedule(); });
  studio.selection.subscribe(schedule);
  studio.sceneVersion.subscribe(() => setTimeout(schedule, 50));
  return { root, refresh: rebuild };
}
