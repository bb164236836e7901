/**
 * Move / rotate / scale gizmos (TransformControls) on the single selected node. The
 * local copy moves at once; the document gets the node's transform while dragging
 * (throttled to about 20 writes a second) and once more on release, and the whole drag
 * is one undo step. Scene reloads wait until the drag ends.
 */
import { TransformControls } from "three/examples/jsm/controls/TransformControls.js";
import { gesture } from "../collab/undo";
import { readNode, setFields, type Vec3 } from "../doc/nodes";
import { fromThreeQuat, round } from "../doc/transform";
import type { Workspace } from "../workspace";

export type GizmoMode = "translate" | "rotate" | "scale";
export const WRITE_EVERY_MS = 50;

export interface Gizmo { setMode(mode: GizmoMode): void }

export function installGizmo(ws: Workspace): Gizmo {
  const { studio, view } = ws;
  const controls = new TransformControls(view.camera, view.renderer.domElement);
  const helper = controls.getHelper();
  view.scene.add(helper);
  const undoGesture = gesture(studio.undo);
  let target: string | null = null;
  let lastWrite = 0;
  let timer: ReturnType<typeof setTimeout> | null = null;

  function attach() {
    const ids = studio.selection.get();
    const id = ids.length === 1 ? ids[0] : null;
    const object = id ? view.nodeObject(id) : undefined;
    if (controls.dragging) return;
    if (object && id) {
      target = id;
      controls.attach(object);
    } else {
      target = null;
      controls.detach();
    }
    view.requestRender();
  }

  function write() {
    timer = null;
    const object = controls.object;
    if (!object || !target || !readNode(studio.doc, target)) return;
    lastWrite = performance.now();
    setFields(studio.doc, target, {
      translation: object.position.toArray().map(round) as Vec3,
      rotation: fromThreeQuat(object.quaternion),
      scale: object.scale.toArray().map(round) as Vec3,
    }, studio.origin);
  }

  controls.addEventListener("change", () => view.requestRender());
  controls.addEventListener("objectChange", () => {
    if (timer !== null) return;
    timer = setTimeout(write, Math.max(0, WRITE_EVERY_MS - (performance.now() - lastWrite)));
  });
  controls.addEventListener("dragging-changed", (e) => {
    const dragging = Boolean((e as unknown as { value: boolean }).value);
    view.controls.enabled = !dragging;
    if (dragging) {
      view.setHold(true);
      undoGesture.begin();
    } else {
      if (timer !== null) clearTimeout(timer);
      write(); // the final pose, inside the gesture
      undoGesture.end();
      view.setHold(false);
    }
  });
  view.gizmoActive = () => controls.dragging || controls.axis !== null;

  studio.selection.subscribe(attach);
  studio.sceneVersion.subscribe(attach);
  return { setMode: (mode) => { controls.setMode(mode); attach(); } };
}
