import { describe, expect, it } from "vitest";
import * as Y from "yjs";
import { boardJson, boardMode, boardSegments, breadcrumb, deleteBoardSegment, existingPath, isNested, makeNested,
  MAX_NESTING, setBoardMode, timingAt, twoEventBoard, writeBoardSegment } from "../src/doc/boards";
import { writeSegment } from "../src/animate/docmodel";
import { normalizeTiming } from "../src/animate/storyboard";

const origin = {};

function luxoLike(): Y.Doc {
  const doc = new Y.Doc();
  writeSegment(doc, "jump", { from: 0, to: 1, duration: 3, subtiming: [0, 0.2, 1] }, origin);
  writeSegment(doc, "look", { from: 1, to: 2, duration: 5 }, origin);
  return doc;
}

describe("nested storyboards", () => {
  it("makes a segment nested with a two-event board and clears its sub-timing", () => {
    const doc = luxoLike();
    makeNested(doc, [], "jump", "inner", origin);
    const jump = boardSegments(doc, [])["jump"]!;
    expect(isNested(jump)).toBe(true);
    expect(jump.subtiming).toBeNull();
    expect(boardSegments(doc, ["jump"])).toEqual({ inner: { from: 0, to: 1, duration: 3, actor: null, subtiming: null, tracks: [] } });
    // the nested board is Y.Maps, laid out like the top-level storyboard
    const seg = (doc.getMap("storyboard").get("segments") as Y.Map<Y.Map<unknown>>).get("jump")!;
    expect(seg.get("storyboard")).toBeInstanceOf(Y.Map);
    expect(isNested(boardSegments(doc, [])["look"])).toBe(false);
  });

  it("edits go to the nested map, not the top board", () => {
    const doc = luxoLike();
    makeNested(doc, [], "jump", "a", origin);
    writeBoardSegment(doc, ["jump"], "b", { from: 1, to: 2, duration: 2 }, origin);
    setBoardMode(doc, ["jump"], "earliest", origin);
    expect(Object.keys(boardSegments(doc, [])).sort()).toEqual(["jump", "look"]);
    expect(Object.keys(boardSegments(doc, ["jump"])).sort()).toEqual(["a", "b"]);
    expect(boardMode(doc, ["jump"])).toBe("earliest");
    expect(boardMode(doc, [])).toBe("average");
    const json = doc.getMap("storyboard").toJSON();
    expect(json.segments.jump.storyboard.segments.b.duration).toBe(2);
    deleteBoardSegment(doc, ["jump"], "a", origin);
    expect(Object.keys(boardSegments(doc, ["jump"]))).toEqual(["b"]);
  });

  it("reads and then converts a nested board held as plain JSON (a restore leaves it so)", () => {
    const doc = new Y.Doc();
    writeSegment(doc, "s", { from: 0, to: 1 }, origin);
    const seg = (doc.getMap("storyboard").get("segments") as Y.Map<Y.Map<unknown>>).get("s")!;
    seg.set("storyboard", { mode: "latest", segments: { x: { from: 0, to: 1, duration: 4 } } });
    expect(boardSegments(doc, ["s"])).toEqual({ x: { from: 0, to: 1, duration: 4 } });
    expect(boardMode(doc, ["s"])).toBe("latest");
    writeBoardSegment(doc, ["s"], "y", { from: 1, to: 2, duration: 1 }, origin);
    expect(seg.get("storyboard")).toBeInstanceOf(Y.Map);
    expect(Object.keys(boardSegments(doc, ["s"])).sort()).toEqual(["x", "y"]);
    expect(boardMode(doc, ["s"])).toBe("latest");
  });

  it("finds the server's nested timing by path and keeps the nearest board that exists", () => {
    const raw = { mode: "average", total: 8, critical_path: [0, 1, 2], events: [], segments: [
      { id: "jump", from: 0, to: 1, start: 0, end: 3, storyboard: { mode: "average", total: 1, critical_path: [0, 1],
        events: [{ id: 0, earliest: 0, latest: 0, average: 0, slack: 0 }, { id: 1, earliest: 3, latest: 3, average: 3, slack: 0 }],
        segments: [{ id: "a", from: 0, to: 1, duration: 3, start: 0, end: 3, slack: 0, critical: true }] } },
      { id: "look", from: 1, to: 2, start: 3, end: 8 }] };
    expect(timingAt(raw, [])).toBe(raw);
    expect(timingAt(raw, ["look"])).toBeNull();
    expect(timingAt(raw, ["nope"])).toBeNull();
    const inner = normalizeTiming(timingAt(raw, ["jump"])!);
    expect(inner.events["1"]!.earliest).toBe(3);
    expect(inner.critical_path).toEqual(["0", "1"]);
    const doc = luxoLike();
    makeNested(doc, [], "jump", "a", origin);
    expect(existingPath(doc, ["jump", "a"])).toEqual(["jump"]);
    expect(existingPath(doc, ["look"])).toEqual([]);
  });

  it("labels the breadcrumb, limits the depth and builds two-event boards", () => {
    expect(breadcrumb([])).toEqual(["Storyboard"]);
    expect(breadcrumb(["jump", "a"])).toEqual(["Storyboard", "jump", "a"]);
    expect(twoEventBoard(0, "x").segments!["x"]!.duration).toBe(1);
    expect(boardJson({ segments: { s: { from: 0, to: 1, storyboard: twoEventBoard(2, "k") } } }, ["s", "k"])).toBeNull();
    const doc = new Y.Doc();
    writeSegment(doc, "s0", { from: 0, to: 1, duration: 1 }, origin);
    const path: string[] = [];
    for (let i = 0; i < MAX_NESTING; i++) { makeNested(doc, path, `s${i}`, `s${i + 1}`, origin); path.push(`s${i}`); }
    expect(() => makeNested(doc, path, `s${MAX_NESTING}`, "deeper", origin)).toThrow(/at most 8/);
  });
});
