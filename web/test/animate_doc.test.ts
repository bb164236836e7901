import { describe, expect, it } from "vitest";
import * as Y from "yjs";
import { deleteSegment, insertKeys, meta, segments, setFrameRate, trackFor, tracks, updateKeyAtTime, writeItem, writeSegment } from "../src/animate/docmodel";

function vaseDoc(timing: "seconds" | "frames" = "seconds"): Y.Doc {
  const doc = new Y.Doc();
  doc.transact(() => {
    doc.getMap("meta").set("fps", 24);
    doc.getMap("meta").set("timing", timing);
    const node = new Y.Map<unknown>();
    node.set("kind", "mesh");
    node.set("translation", [0, 0, 0]);
    doc.getMap("nodes").set("vase", node);
  });
  return doc;
}

describe("document model", () => {
  const origin = {};
  it("inserts transform keys at the playhead, then updates them", () => {
    const doc = vaseDoc();
    const ids = insertKeys(doc, "vase", 0, origin);
    expect(ids.length).toBe(3);
    (doc.getMap("nodes").get("vase") as Y.Map<unknown>).set("translation", [1, 0, 0]);
    insertKeys(doc, "vase", 1.0, origin);
    const tr = trackFor(doc, "vase", "translation")!;
    expect(tr.keys.map((k) => [k.time, k.value])).toEqual([[0, [0, 0, 0]], [1, [1, 0, 0]]]);
    expect(trackFor(doc, "vase", "rotation")!.keys[0]!.value).toEqual([1, 0, 0, 0]);
    (doc.getMap("nodes").get("vase") as Y.Map<unknown>).set("translation", [2, 0, 0]);
    expect(updateKeyAtTime(doc, "vase", "translation", 1.0, origin)).toBe(tr.id);
    expect(trackFor(doc, "vase", "translation")!.keys[1]!.value).toEqual([2, 0, 0]);
    expect(updateKeyAtTime(doc, "vase", "translation", 0.5, origin)).toBeNull();
  });
  it("keys snap to frames, in frames when the document counts frames", () => {
    const doc = vaseDoc("frames");
    insertKeys(doc, "vase", 1.01, origin, ["translation"]);
    expect(tracks(doc)[0]!.keys[0]!.time).toBe(24);
    expect(meta(doc)).toEqual({ fps: 24, timing: "frames", duration: null });
  });
  it("an undo manager with the origin undoes a key insert", () => {
    const doc = vaseDoc();
    const undo = new Y.UndoManager([doc.getMap("tracks")], { trackedOrigins: new Set([origin]) });
    insertKeys(doc, "vase", 0, origin);
    expect(tracks(doc).length).toBe(3);
    undo.undo();
    expect(tracks(doc).length).toBe(0);
  });
  it("writes items and storyboard segments", () => {
    const doc = vaseDoc();
    writeItem(doc, "paths", "p1", { target: "vase", control_points: [[0, 0, 0], [1, 0, 0]] }, origin);
    expect((doc.getMap("paths").get("p1") as Y.Map<unknown>).get("target")).toBe("vase");
    writeSegment(doc, "s1", { from: 0, to: 1, duration: 3 }, origin);
    expect(segments(doc)).toEqual({ s1: { from: 0, to: 1, duration: 3 } });
    deleteSegment(doc, "s1", origin);
    expect(segments(doc)).toEqual({});
  });
});

describe("frame rate", () => {
  it("keeps motion at its times in seconds", () => {
    const doc = vaseDoc("frames");
    const origin = {};
    insertKeys(doc, "vase", 1, origin, ["translation"]);
    writeSegment(doc, "s", { from: 0, to: 1, duration: 48 }, origin);
    setFrameRate(doc, 30, origin);
    expect(meta(doc).fps).toBe(30);
    expect(tracks(doc)[0]!.keys[0]!.time).toBe(30);
    expect(segments(doc).s!.duration).toBe(60);
    const secs = vaseDoc("seconds");
    insertKeys(secs, "vase", 1, origin, ["translation"]);
    setFrameRate(secs, 30, origin);
    expect(tracks(secs)[0]!.keys[0]!.time).toBe(1);
    expect(() => setFrameRate(secs, 0, origin)).toThrow(/1 to 1000/);
  });
});
