/**
 * Motion paths in the viewport and their panel. The selected node's path is drawn in
 * `viewport.overlay` (in the node's parent frame): the B-spline, its control polygon,
 * draggable control points, and one tick per frame at the node's position, so
 * crowded control points show as crowded ticks (slow motion). The panel adds a path,
 * edits control points by number, inserts and deletes them, and toggles constant
 * speed and "oriented". Lengths in scene units.
 */

import * as THREE from "three";
import type { Studio } from "../studio";
import { deleteControlPoint, insertControlPoint, PathMotion, tickSpacing } from "./bspline";
import * as D from "./docmodel";
import { el } from "./dom";

export interface PathTools { root: HTMLElement; refresh(): void }

export function createPathTools(studio: Studio): PathTools {
  const doc = studio.doc, vp = studio.viewport;
  const group = new THREE.Group();
  group.name = "kg-path-overlay";
  vp.overlay.add(group);
  let pickedPoint = -1;

  const root = el("div", { class: "kg-paths" });

  function current(): D.PathItem | undefined {
    const sel = studio.selection.get()[0];
    return sel ? D.paths(doc).find((p) => p.target === sel) : undefined;
  }

  function interval(p: D.PathItem): [number, number] {
    const m = D.meta(doc), u = D.secondsPerUnit(m);
    const start = p.start * u;
    let end = p.end !== null ? p.end * u : (m.duration ? m.duration * u : 0);
    if (!(end > start)) end = Math.max(start + 1, ...vp.clips().map((c) => c.duration));
    return [start, end];
  }

  function write(p: D.PathItem, fields: Partial<D.PathItem>): void {
    D.writeItem(doc, "paths", p.id, fields as Record<string, unknown>, studio.origin);
  }

  function drawOverlay(): void {
    group.clear();
    const p = current();
    if (!p) { vp.requestRender(); return; }
    let motion: PathMotion;
    try { motion = new PathMotion(p.control_points, p.degree, p.speed); } catch { vp.requestRender(); return; }
    const parent = vp.nodeObject(p.target)?.parent;
    if (parent) { parent.updateWorldMatrix(true, false); group.matrix.copy(parent.matrixWorld); }
    else group.matrix.identity();
    group.matrixAutoUpdate = false;
    const v3 = (q: number[]) => new THREE.Vector3(q[0], q[1], q[2]);
    const line = new THREE.Line(new THREE.BufferGeometry().setFromPoints(motion.polyline(160).map(v3)),
      new THREE.LineBasicMaterial({ color: 0xff7f0e, depthTest: false }));
    const polygon = new THREE.Line(new THREE.BufferGeometry().setFromPoints(p.control_points.map(v3)),
      new THREE.LineDashedMaterial({ color: 0x888888, dashSize: 0.05, gapSize: 0.05, depthTest: false }));
    polygon.computeLineDistances();
    const [s, e] = interval(p);
    const ticks = new THREE.Points(new THREE.BufferGeometry().setFromPoints(motion.ticks(s, e, D.meta(doc).fps).map(v3)),
      new THREE.PointsMaterial({ color: 0x1f77b4, size: 5, sizeAttenuation: false, depthTest: false }));
    ticks.name = "kg-path-ticks";
    group.add(line, polygon, ticks);
    p.control_points.forEach((q, i) => {
      const dot = new THREE.Mesh(new THREE.SphereGeometry(0.04, 12, 8),
        new THREE.MeshBasicMaterial({ color: i === pickedPoint ? 0x1f6feb : 0xffffff, depthTest: false }));
      dot.position.copy(v3(q));
      dot.userData.controlPoint = i;
      dot.renderOrder = 10;
      group.add(dot);
    });
    vp.requestRender();
  }

  // -- dragging control points in the viewport --------------------------------------
  const canvas = vp.renderer.domElement;
  const ray = new THREE.Raycaster();
  let drag: { index: number; plane: THREE.Plane; path: D.PathItem } | null = null;
  const ndc = (ev: PointerEvent) => {
    const r = canvas.getBoundingClientRect();
    return new THREE.Vector2(((ev.clientX - r.left) / r.width) * 2 - 1, -((ev.clientY - r.top) / r.height) * 2 + 1);
  };
  canvas.addEventListener("pointerdown", (ev) => {
    const p = current();
    if (!p || ev.button !== 0) return;
    ray.setFromCamera(ndc(ev), vp.camera);
    const dots = group.children.filter((c) => c.userData.controlPoint !== undefined);
    const hit = ray.intersectObjects(dots, false)[0];
    if (!hit) return;
    // take the press before the camera controls and the picker see it
    ev.stopImmediatePropagation();
    ev.preventDefault();
    const index = hit.object.userData.controlPoint as number;
    pickedPoint = index;
    const normal = new THREE.Vector3();
    vp.camera.getWorldDirection(normal);
    drag = { index, plane: new THREE.Plane().setFromNormalAndCoplanarPoint(normal, hit.point), path: p };
    canvas.setPointerCapture?.(ev.pointerId);
    renderPanel();
  }, { capture: true });
  const pointAt = (ev: PointerEvent) => {
    if (!drag) return null;
    ray.setFromCamera(ndc(ev), vp.camera);
    const world = new THREE.Vector3();
    if (!ray.ray.intersectPlane(drag.plane, world)) return null;
    return world.applyMatrix4(group.matrix.clone().invert());
  };
  canvas.addEventListener("pointermove", (ev) => {
    if (!drag) return;
    ev.stopImmediatePropagation();
    const q = pointAt(ev);
    const dot = group.children.find((c) => c.userData.controlPoint === drag!.index);
    if (q && dot) { dot.position.copy(q); vp.requestRender(); }
  }, { capture: true });
  canvas.addEventListener("pointerup", (ev) => {
    if (!drag) return;
    ev.stopImmediatePropagation();
    const q = pointAt(ev), d = drag;
    drag = null;
    if (!q) return;
    const pts = d.path.control_points.map((c) => c.slice());
    pts[d.index] = [q.x, q.y, q.z];
    write(d.path, { control_points: pts });
  }, { capture: true });

  // -- the panel ----------------------------------------------------------------------
  function renderPanel(): void {
    root.replaceChildren();
    const sel = studio.selection.get()[0];
    if (!sel) { root.append(el("p", { text: "Select a node to give it a path." })); return; }
    const p = current();
    if (!p) {
      const add = el("button", { type: "button", text: "Add path" });
      add.addEventListener("click", () => {
        const t = D.nodeProperty(doc, sel, "translation") as number[] | null ?? [0, 0, 0];
        const pts = [0, 1, 2, 3].map((i) => [t[0]! + i, t[1]! + (i % 2 ? 1 : 0), t[2]!]);
        D.writeItem(doc, "paths", D.newId("path"), { target: sel, control_points: pts, degree: 3,
          speed: "parametric", orient: false }, studio.origin);
      });
      root.append(add);
      return;
    }
    const speed = el("input", { type: "checkbox", "aria-label": "Constant speed", checked: p.speed === "arc_length" });
    speed.addEventListener("change", () => write(p, { speed: speed.checked ? "arc_length" : "parametric" }));
    const orient = el("input", { type: "checkbox", "aria-label": "Oriented", checked: p.orient });
    orient.addEventListener("change", () => write(p, { orient: orient.checked }));
    const insert = el("button", { type: "button", text: "Insert point" });
    insert.addEventListener("click", () => write(p, { control_points: insertControlPoint(p.control_points, Math.max(0, pickedPoint)) }));
    const remove = el("button", { type: "button", text: "Delete point", disabled: pickedPoint < 0 });
    remove.addEventListener("click", () => {
      try {
        write(p, { control_points: deleteControlPoint(p.control_points, pickedPoint, p.degree) });
        pickedPoint = -1;
      } catch (err) { studio.notify((err as Error).message, "error"); }
    });
    const del = el("button", { type: "button", text: "Remove path" });
    del.addEventListener("click", () => D.deleteItem(doc, "paths", p.id, studio.origin));
    root.append(el("div", { class: "kg-panel-row" },
      el("label", { class: "kg-field" }, speed, el("span", { text: "Constant speed" })),
      el("label", { class: "kg-field" }, orient, el("span", { text: "Oriented" })), insert, remove, del));
    const list = el("div", { role: "group", "aria-label": "Control points" });
    p.control_points.forEach((q, i) => {
      const row = el("div", { class: "kg-panel-row" }, el("button", { type: "button", "aria-pressed": String(i === pickedPoint),
        text: `P${i}`, "aria-label": `Pick control point ${i}` }));
      (row.firstChild as HTMLElement).addEventListener("click", () => { pickedPoint = i; renderPanel(); drawOverlay(); });
      ["x", "y", "z"].forEach((axis, k) => {
        const input = el("input", { type: "number", step: "0.1", value: String(q[k]), "aria-label": `Control point ${i} ${axis}` });
        input.addEventListener("change", () => {
          const v = Number(input.value);
          if (!Number.isFinite(v)) return;
          const pts = p.control_points.map((c) => c.slice());
          pts[i]![k] = v;
          write(p, { control_points: pts });
        });
        row.append(input);
      });
      list.append(row);
    });
    root.append(list, tickSummary(p));
  }

  /** The speed in words: how far apart the per-frame ticks are (scene units). */
  function tickSummary(p: D.PathItem): HTMLElement {
    const out = el("p", { role: "status", "aria-label": "Path ticks" });
    try {
      const [s, e] = interval(p);
      const gaps = tickSpacing(new PathMotion(p.control_points, p.degree, p.speed).ticks(s, e, D.meta(doc).fps));
      if (gaps.length) {
        const lo = Math.min(...gaps), hi = Math.max(...gaps);
        out.textContent = `${gaps.length + 1} ticks, ${lo.toFixed(3)} to ${hi.toFixed(3)} apart`;
        Object.assign(out.dataset, { count: String(gaps.length + 1), min: String(lo), max: String(hi) });
      }
    } catch (err) { out.textContent = (err as Error).message; }
    return out;
  }

  function refresh(): void { renderPanel(); drawOverlay(); }
  let pending = false;
  const schedule = () => {
    if (pending) return;
    pending = true;
    requestAnimationFrame(() => { pending = false; refresh(); });
  };
  doc.getMap("paths").observeDeep(schedule);
  doc.getMap("meta").observeDeep(schedule);
  studio.selection.subscribe(() => { pickedPoint = -1; schedule(); });
  studio.sceneVersion.subscribe(schedule);
  refresh();
  return { root, refresh };
}
