/**
 * The increments panel (Puppet Theater's incremental motion): per-frame rotation
 * (degrees about x, y, z), scale factors and translation (scene units), and the
 * number of frames (24 by default); "Add sequence" appends one to the selected
 * node's increments (creating them). The sequences are listed, and shown as blocks
 * on the timeline.
 */

import type { Studio } from "../studio";
import * as D from "./docmodel";
import { el } from "./dom";
import { appendSequence, DEFAULT_FRAMES, resolveSequences, type Triple } from "./increments";

export function createIncrementsPanel(studio: Studio): { root: HTMLElement; refresh(): void } {
  const doc = studio.doc;
  const root = el("div", { class: "kg-increments" });
  const values = { rotation: [0, 0, 0] as Triple, scale: [1, 1, 1] as Triple, translation: [0, 0, 0] as Triple, frames: DEFAULT_FRAMES };

  function triple(name: "rotation" | "scale" | "translation", label: string, step: number): HTMLElement {
    const row = el("div", { class: "kg-panel-row", role: "group", "aria-label": label }, el("span", { text: label }));
    ["x", "y", "z"].forEach((axis, k) => {
      const input = el("input", { type: "number", step: String(step), value: String(values[name][k]), "aria-label": `${label} ${axis}` });
      input.addEventListener("change", () => {
        const v = Number(input.value);
        if (Number.isFinite(v)) values[name][k] = v;
      });
      row.append(input);
    });
    return row;
  }

  function render(): void {
    root.replaceChildren();
    const node = studio.selection.get()[0];
    if (!node) { root.append(el("p", { text: "Select a node to give it increments." })); return; }
    const item = D.incrementsItems(doc).find((i) => i.target === node);
    const frames = el("input", { type: "number", step: "1", min: "1", value: String(values.frames), "aria-label": "Frames" });
    frames.addEventListener("change", () => { values.frames = Math.round(Number(frames.value)) || DEFAULT_FRAMES; });
    const add = el("button", { type: "button", text: "Add sequence" });
    add.addEventListener("click", () => {
      try {
        const seqs = appendSequence(item?.sequences ?? [], { frames: values.frames, rotation: [...values.rotation],
          scale: [...values.scale], translation: [...values.translation] });
        D.writeItem(doc, "increments", item?.id ?? D.newId("inc"), item ? { sequences: seqs } : { target: node, start: 0, sequences: seqs }, studio.origin);
      } catch (err) { studio.notify((err as Error).message, "error"); }
    });
    root.append(triple("rotation", "Rotation per frame (degrees)", 1), triple("scale", "Scale per frame", 0.01),
      triple("translation", "Translation per frame", 0.01),
      el("div", { class: "kg-panel-row" }, el("label", { class: "kg-field" }, el("span", { text: "Frames" }), frames), add));
    if (item) {
      const list = el("ol", { "aria-label": "Sequences" });
      for (const s of resolveSequences(item.sequences)) {
        list.append(el("li", { text: `${s.frames} frames · rot ${s.rotation.join(", ")}° · scale ${s.scale.join(", ")} · move ${s.translation.join(", ")}` }));
      }
      const clear = el("button", { type: "button", text: "Remove increments" });
      clear.addEventListener("click", () => D.deleteItem(doc, "increments", item.id, studio.origin));
      root.append(list, clear);
    }
  }

  doc.getMap("increments").observeDeep(() => render());
  studio.selection.subscribe(() => render());
  render();
  return { root, refresh: render };
}
