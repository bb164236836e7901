import { describe, expect, it } from "vitest";
import * as Y from "yjs";
import { createUndo, gesture } from "../src/collab/undo";
import { addNode, readNode, setFields } from "../src/doc/nodes";

/** Two replicas joined both ways, as the server joins two browsers. */
function pair() {
  const a = new Y.Doc();
  const b = new Y.Doc();
  a.on("update", (u: Uint8Array, origin: unknown) => { if (origin !== "remote") Y.applyUpdate(b, u, "remote"); });
  b.on("update", (u: Uint8Array, origin: unknown) => { if (origin !== "remote") Y.applyUpdate(a, u, "remote"); });
  return { a, b };
}

describe("undo", () => {
  it("undoes only this user's edits", () => {
    const { a, b } = pair();
    const ua = { user: "a" };
    const ub = { user: "b" };
    const undoA = createUndo(a, ua);
    const undoB = createUndo(b, ub);
    const n1 = addNode(a, { name: "one" }, ua);
    undoA.stopCapturing();
    const n2 = addNode(b, { name: "two" }, ub);
    undoB.stopCapturing();
    setFields(a, n1, { translation: [1, 0, 0] }, ua);
    setFields(b, n2, { translation: [0, 2, 0] }, ub);
    undoA.stopCapturing();
    undoB.stopCapturing();
    undoB.undo();
    expect(readNode(a, n2)?.translation).toEqual([0, 0, 0]);
    expect(readNode(a, n1)?.translation).toEqual([1, 0, 0]);
    undoA.undo();
    expect(readNode(b, n1)?.translation).toEqual([0, 0, 0]);
    expect(readNode(b, n2)).toBeDefined();
    undoB.redo();
    expect(readNode(a, n2)?.translation).toEqual([0, 2, 0]);
  });

  it("makes one gesture one step, however long and however many writes", () => {
    const doc = new Y.Doc();
    const me = {};
    const undo = createUndo(doc, me);
    const id = addNode(doc, { name: "n" }, me);
    const drag = gesture(undo);
    let now = 1000;
    const realNow = Date.now;
    Date.now = () => now; // the UndoManager merges by wall-clock gaps
    try {
      drag.begin();
      for (let i = 1; i <= 30; i++) {
        now += 2000; // far apart: longer than the capture timeout
        setFields(doc, id, { translation: [i, 0, 0] }, me);
      }
      drag.end();
      now += 10;
      setFields(doc, id, { name: "renamed" }, me);
    } finally {
      Date.now = realNow;
    }
    expect(undo.undoStack.length).toBe(3); // add, the drag, the rename
    undo.undo();
    expect(readNode(doc, id)?.translation).toEqual([30, 0, 0]);
    undo.undo();
    expect(readNode(doc, id)?.translation).toEqual([0, 0, 0]);
  });
});
