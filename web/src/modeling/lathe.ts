/**
 * The lathe panel (Add → Lathe): Puppet Theater's volume sweeping. The user clicks
 * profile points on a 2D canvas beside the axis (r across, z up, scene units),
 * drags them, clicks on a segment to insert one, and deletes one with a double
 * click, a right click or Delete. Number fields set the point count (the profile is
 * resampled by arc length), the rotation steps and the sweep angle (degrees). While
 * the user draws, a LatheGeometry preview shows in the viewport's overlay; "Create"
 * adds a mesh node with a `revolve` recipe and the server builds the real mesh.
 * "Edit profile" on a revolve node reopens the panel on that node. Other users'
 * pointers over the canvas come from awareness (`lathe: {x, y}` in profile units).
 */
import * as THREE from "three";
import type { Studio } from "../studio";
import { addNode, readNode, setFields } from "../doc/nodes";
import {
  ProfileError, appendPoint, deletePoint, insertPoint, movePoint, nearestPoint, nearestSegment,
  profileBounds, profileIssues, profileOfRecipe, resample, revolveRecipe, type ProfilePoint,
} from "./profile";
import { DEFAULT_MATERIAL, kinegraphMaterial, type SharedUniforms } from "./shading";
import { button, field, labelled } from "./dom";

const CANVAS = 320; // px, square
const MARGIN = 24; // px around the drawing area
const PICK = 7; // px: how near a click must be to grab a point or a segment

export interface LathePanel {
  /** opens the panel: empty for a new solid, or on a revolve node */
  open(nodeId?: string): void;
}

export function installLathe(studio: Studio, shared: SharedUniforms): LathePanel {
  let points: ProfilePoint[] = [];
  let steps = 24;
  let angle = 360;
  let editing: string | null = null; // node id when editing an existing solid
  let extent = 4; // scene units shown across and up the canvas
  let zLow = 0;
  let root: HTMLElement | null = null;
  let canvas: HTMLCanvasElement;
  let countField: HTMLInputElement;
  let stepsField: HTMLInputElement;
  let angleField: HTMLInputElement;
  let message: HTMLElement;
  let createButton: HTMLButtonElement;
  let title: HTMLElement;
  let others: HTMLElement;
  let pendingVersion: string | null = null;

  const preview = new THREE.Group();
  preview.name = "lathe preview";
  studio.viewport.overlay.add(preview);

  const scale = () => (CANVAS - 2 * MARGIN) / extent;
  const toCanvas = (p: ProfilePoint): [number, number] => [MARGIN + p[0] * scale(), CANVAS - MARGIN - (p[1] - zLow) * scale()];
  const toProfile = (x: number, y: number): ProfilePoint => [
    Math.max(0, (x - MARGIN) / scale()), zLow + (CANVAS - MARGIN - y) / scale(),
  ];
  const round = (v: number) => Math.round(v * 1000) / 1000;

  function mount(el: HTMLElement) {
    root = el;
    el.classList.add("kg-lathe");
    title = document.createElement("p");
    title.className = "kg-lathe-title";
    canvas = document.createElement("canvas");
    canvas.width = CANVAS;
    canvas.height = CANVAS;
    canvas.tabIndex = 0;
    canvas.setAttribute("role", "application");
    canvas.setAttribute("aria-label", "Lathe profile");
    canvas.setAttribute("aria-roledescription", "profile editor: click to add points, drag to move, double-click to delete");
    canvas.style.cursor = "crosshair";
    canvas.style.background = "#fbfbfb";
    canvas.style.outline = "1px solid #ccc"; // an outline, unlike a border, keeps the box = the drawing
    countField = field("number", { min: "2", max: "4096", step: "1", value: "0" });
    stepsField = field("number", { min: "3", max: "512", step: "1", value: String(steps) });
    angleField = field("number", { min: "1", max: "360", step: "1", value: String(angle) });
    others = document.createElement("p");
    others.className = "kg-lathe-others";
    others.setAttribute("aria-label", "Others in the lathe");
    message = document.createElement("p");
    message.setAttribute("role", "status");
    message.className = "kg-lathe-message";
    createButton = button("Create", () => create());
    const clear = button("Clear", () => { points = []; changed(); });
    const close = button("Close", () => {
      clearPreview();
      if (root) root.hidden = true;
      root?.parentElement?.querySelector("[aria-controls]")?.setAttribute("aria-expanded", "false");
    });
    const row = document.createElement("div");
    row.className = "kg-lathe-fields";
    row.append(labelled("Points", countField), labelled("Rotation steps", stepsField), labelled("Sweep angle (°)", angleField));
    const actions = document.createElement("div");
    actions.append(createButton, clear, close);
    el.append(title, canvas, others, row, message, actions);

    countField.addEventListener("change", () => {
      const n = Number(countField.value);
      try {
        points = resample(points, n);
        changed();
      } catch (e) {
        say(e instanceof ProfileError ? e.message : String(e), true);
        countField.value = String(points.length);
      }
    });
    stepsField.addEventListener("input", () => { steps = Number(stepsField.value); changed(false); });
    angleField.addEventListener("input", () => { angle = Number(angleField.value); changed(false); });
    wirePointer();
    changed(true);
  }

  function wirePointer() {
    let dragging = -1;
    const at = (e: MouseEvent): [number, number] => {
      const r = canvas.getBoundingClientRect();
      return [((e.clientX - r.left) * canvas.width) / r.width, ((e.clientY - r.top) * canvas.height) / r.height];
    };
    const pickRadius = () => PICK / scale();
    canvas.addEventListener("pointerdown", (e) => {
      if (e.button !== 0) return;
      canvas.focus();
      const q = toProfile(...at(e));
      const hit = nearestPoint(points, q, pickRadius());
      if (hit >= 0) {
        dragging = hit;
      } else {
        const seg = nearestSegment(points, q);
        if (seg && seg.distance <= pickRadius()) {
          points = insertPoint(points, seg.segment, seg.at);
          dragging = seg.segment + 1;
        } else {
          points = appendPoint(points, [round(q[0]), round(q[1])]);
          dragging = points.length - 1;
        }
        changed();
      }
      canvas.setPointerCapture?.(e.pointerId);
    });
    let told = 0;
    canvas.addEventListener("pointermove", (e) => {
      const q = toProfile(...at(e));
      const now = performance.now();
      if (now - told > 50) { // others see the pointer at most 20 times a second
        told = now;
        studio.awareness.setLocalStateField("lathe", { x: round(q[0]), y: round(q[1]) });
      }
      if (dragging >= 0) {
        points = movePoint(points, dragging, [round(q[0]), round(q[1])]);
        changed();
      }
    });
    const stop = () => { dragging = -1; };
    canvas.addEventListener("pointerup", stop);
    canvas.addEventListener("pointercancel", stop);
    canvas.addEventListener("pointerleave", () => studio.awareness.setLocalStateField("lathe", null));
    const remove = (e: MouseEvent) => {
      const hit = nearestPoint(points, toProfile(...at(e)), pickRadius());
      if (hit < 0) return;
      e.preventDefault();
      tryDelete(hit);
    };
    canvas.addEventListener("dblclick", remove);
    canvas.addEventListener("contextmenu", remove);
    canvas.addEventListener("keydown", (e) => {
      if ((e.key === "Delete" || e.key === "Backspace") && points.length) {
        e.preventDefault();
        e.stopPropagation(); // the workspace's X/Delete would delete the selected node
        tryDelete(points.length - 1);
      }
    });
    studio.awareness.on("change", draw);
  }

  function tryDelete(index: number) {
    try {
      points = deletePoint(points, index);
      changed();
    } catch (e) {
      say(e instanceof ProfileError ? e.message : String(e), true);
    }
  }

  function say(text: string, error = false) {
    message.textContent = text;
    message.classList.toggle("kg-error", error);
  }

  /** After any edit: redraw, refresh the fields, the message and the preview. */
  function changed(fit = false) {
    if (fit && points.length) fitView();
    countField.value = String(points.length);
    const issues = points.length ? profileIssues(points) : [];
    let problem = issues.length ? issues[0].message : "";
    if (!problem && points.length) {
      try {
        revolveRecipe(points, steps, angle);
      } catch (e) {
        problem = e instanceof Error ? e.message : String(e);
      }
    }
    if (!points.length) say("Click beside the axis to place profile points (r across, height up).");
    else say(problem || `${points.length} points, ${steps} steps, ${angle}°`, !!problem);
    createButton.disabled = !!problem || points.length < 2;
    createButton.textContent = editing ? "Update" : "Create";
    title.textContent = editing ? `Editing ${readNode(studio.doc, editing)?.name ?? editing}` : "New lathe solid";
    draw();
    updatePreview(problem === "" && points.length >= 2);
  }

  function fitView() {
    const [, r1, z0, z1] = profileBounds(points);
    zLow = Math.min(0, Math.floor(z0));
    extent = Math.max(4, Math.ceil(Math.max(r1, z1 - zLow) * 1.25));
  }

  function draw() {
    const g = canvas?.getContext("2d");
    if (!g) return;
    g.clearRect(0, 0, CANVAS, CANVAS);
    // unit grid, and the axis (r = 0) as a dashed line
    g.strokeStyle = "#e4e4e4";
    g.lineWidth = 1;
    for (let u = 0; u <= extent; u++) {
      const [x] = toCanvas([u, 0]);
      const [, y] = toCanvas([0, zLow + u]);
      g.beginPath(); g.moveTo(x, MARGIN); g.lineTo(x, CANVAS - MARGIN); g.stroke();
      g.beginPath(); g.moveTo(MARGIN, y); g.lineTo(CANVAS - MARGIN, y); g.stroke();
    }
    g.strokeStyle = "#777";
    g.setLineDash([6, 4]);
    g.beginPath(); g.moveTo(MARGIN, MARGIN / 2); g.lineTo(MARGIN, CANVAS - MARGIN / 2); g.stroke();
    g.setLineDash([]);
    g.fillStyle = "#555";
    g.font = "11px sans-serif";
    g.fillText("axis", 2, 12);
    g.fillText(`r → (${extent} units)`, CANVAS - 92, CANVAS - 6);
    // the profile
    g.strokeStyle = "#1f6feb";
    g.lineWidth = 2;
    g.beginPath();
    points.forEach((p, i) => {
      const [x, y] = toCanvas(p);
      if (i === 0) g.moveTo(x, y); else g.lineTo(x, y);
    });
    g.stroke();
    const bad = new Set(profileIssues(points).map((i) => i.index));
    points.forEach((p, i) => {
      const [x, y] = toCanvas(p);
      g.fillStyle = bad.has(i) ? "#d1242f" : "#1f6feb";
      g.beginPath(); g.arc(x, y, 4.5, 0, 2 * Math.PI); g.fill();
    });
    // the other users' pointers, drawn and named under the canvas
    const where: string[] = [];
    for (const [client, state] of studio.awareness.getStates()) {
      if (client === studio.awareness.clientID) continue;
      const c = (state as { lathe?: { x: number; y: number } | null; user?: { name?: string; color?: string } });
      if (!c.lathe || typeof c.lathe.x !== "number" || typeof c.lathe.y !== "number") continue;
      const [x, y] = toCanvas([c.lathe.x, c.lathe.y]);
      g.strokeStyle = g.fillStyle = c.user?.color ?? "#888";
      g.lineWidth = 1.5;
      g.beginPath(); g.moveTo(x - 6, y); g.lineTo(x + 6, y); g.moveTo(x, y - 6); g.lineTo(x, y + 6); g.stroke();
      g.fillText(c.user?.name ?? "someone", x + 7, y - 7);
      where.push(`${c.user?.name ?? "someone"} at r ${c.lathe.x.toFixed(2)}, z ${c.lathe.y.toFixed(2)}`);
    }
    others.textContent = where.join("; ");
  }

  function clearPreview() {
    for (const child of [...preview.children]) {
      preview.remove(child);
      const m = child as THREE.Mesh;
      m.geometry?.dispose();
      (m.material as THREE.Material | undefined)?.dispose();
    }
    studio.viewport.requestRender();
  }

  function updatePreview(valid: boolean) {
    clearPreview();
    if (!valid) return;
    // LatheGeometry turns about three's y, from +z; kinegraph's revolve turns about its
    // z, from +x: starting a quarter turn on and rotating y onto z gives kinegraph's
    // (r·cos θ, r·sin θ, z), so a partial sweep previews where it will build
    const geometry = new THREE.LatheGeometry(points.map(([r, z]) => new THREE.Vector2(r, z)), steps,
      Math.PI / 2, (angle * Math.PI) / 180);
    geometry.rotateX(Math.PI / 2);
    const mesh = new THREE.Mesh(geometry, kinegraphMaterial(DEFAULT_MATERIAL, shared));
    mesh.name = "lathe preview solid";
    // the node's frame once its mesh is loaded, else the scene's (kinegraph's world)
    const frame = (editing ? studio.viewport.nodeObject(editing) : undefined) ?? zUpNode(studio.viewport.scene);
    if (frame) {
      frame.updateWorldMatrix(true, false);
      mesh.matrixAutoUpdate = false;
      mesh.matrix.copy(frame.matrixWorld);
    }
    preview.add(mesh);
    studio.viewport.requestRender();
  }

  function create() {
    let recipe;
    try {
      recipe = revolveRecipe(points, steps, angle);
    } catch (e) {
      say(e instanceof Error ? e.message : String(e), true);
      return;
    }
    if (editing && readNode(studio.doc, editing)) {
      setFields(studio.doc, editing, { recipe }, studio.origin);
      studio.notify(`Updated the profile of ${readNode(studio.doc, editing)?.name ?? editing}`);
    } else {
      const id = addNode(studio.doc, { name: "Lathe", kind: "mesh", recipe }, studio.origin);
      editing = id;
      studio.selection.set([id]);
      studio.notify("Added a lathe solid; the server is building it");
    }
    // the preview stays until the server's mesh arrives with the next scene version
    pendingVersion = studio.sceneVersion.get();
    changed();
  }

  studio.sceneVersion.subscribe((v) => {
    if (pendingVersion !== null && v !== pendingVersion) {
      pendingVersion = null;
      clearPreview();
    }
  });

  studio.panels.register("lathe", "Lathe", mount, "right");

  return {
    open(nodeId?: string) {
      studio.panels.show("lathe");
      const parsed = nodeId ? profileOfRecipe(readNode(studio.doc, nodeId)?.recipe) : null;
      editing = parsed ? nodeId ?? null : null;
      points = parsed ? parsed.points : [];
      steps = parsed ? parsed.segments : 24;
      angle = parsed ? parsed.angle : 360;
      extent = 4;
      zLow = 0;
      if (stepsField) {
        stepsField.value = String(steps);
        angleField.value = String(angle);
        changed(true);
        canvas.focus();
      }
    },
  };
}

/** The glb's Z-up node (kinegraph marks it `extras.kinegraph.role = "z_up"`). */
export function zUpNode(scene: THREE.Object3D): THREE.Object3D | undefined {
  let found: THREE.Object3D | undefined;
  scene.traverse((o) => {
    if (!found && (o.userData as { kinegraph?: { role?: string } }).kinegraph?.role === "z_up") found = o;
  });
  return found;
}
