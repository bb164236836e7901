/** Click selection in the viewport: a click (no drag) picks the node under the pointer;
 * shift or ctrl adds to the selection; a click on nothing clears it. */
import type { Workspace } from "../workspace";

const CLICK_SLOP_PX = 4;

export function installPicking(ws: Workspace): void {
  const { studio, view } = ws;
  const canvas = view.renderer.domElement;
  let down: { x: number; y: number } | null = null;
  canvas.addEventListener("pointerdown", (e) => { if (e.button === 0) down = { x: e.clientX, y: e.clientY }; });
  canvas.addEventListener("pointerup", (e) => {
    if (!down || e.button !== 0 || view.gizmoActive()) { down = null; return; }
    const moved = Math.hypot(e.clientX - down.x, e.clientY - down.y);
    down = null;
    if (moved > CLICK_SLOP_PX) return;
    const id = view.pick(e.clientX, e.clientY);
    const additive = e.shiftKey || e.ctrlKey || e.metaKey;
    const current = studio.selection.get();
    if (id === null) { if (!additive) studio.selection.set([]); return; }
    if (!additive) studio.selection.set([id]);
    else studio.selection.set(current.includes(id) ? current.filter((x) => x !== id) : [...current, id]);
  });
}
