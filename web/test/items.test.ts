import { describe, expect, it } from "vitest";
import * as Y from "yjs";
import {
  addItem, deleteItems, itemsMap, listItems, motionsOf, readItem, readMeta, segmentsMap, setItemFields, setMeta,
  setStoryboardMode, storyboardMode, toSeconds, type Track,
} from "../src/doc/items";
import { addNode, deleteNodes } from "../src/doc/nodes";

const me = {};

describe("items", () => {
  it("tracks are Y.Maps of plain fields, edited field by field", () => {
    const doc = new Y.Doc();
    const tracks = itemsMap(doc, "tracks");
    const id = addItem(doc, tracks, { target: "n1", property: "translation", keys: [{ time: 0, value: [0, 0, 0] }] }, me);
    expect(tracks.get(id)).toBeInstanceOf(Y.Map);
    setItemFields(doc, tracks, id, { start: 2, keys: [{ time: 0, value: [1, 0, 0] }] }, me);
    const t = readItem<Track>(tracks, id) as Track;
    expect(t.start).toBe(2);
    expect(t.keys[0].value).toEqual([1, 0, 0]);
    setItemFields(doc, tracks, id, { start: null }, me);
    expect(readItem<Track>(tracks, id)?.start).toBeUndefined();
    expect(listItems(tracks).map(([k]) => k)).toEqual([id]);
    expect(motionsOf(doc, "n1").tracks).toEqual([id]);
    deleteItems(doc, tracks, [id], me);
    expect(tracks.size).toBe(0);
  });

  it("deleting a node deletes the motions that target it", () => {
    const doc = new Y.Doc();
    const n = addNode(doc, { name: "n", kind: "group" }, me);
    addItem(doc, itemsMap(doc, "paths"), { target: n, control_points: [[0, 0, 0], [1, 0, 0]], degree: 1 }, me);
    deleteNodes(doc, [n], me);
    expect(itemsMap(doc, "paths").size).toBe(0);
  });

  it("storyboard segments and mode, meta with defaults and frame timing", () => {
    const doc = new Y.Doc();
    const segments = segmentsMap(doc, me);
    expect(segmentsMap(doc, me)).toBe(segments);
    addItem(doc, segments, { from: 0, to: 1, duration: 2 }, me, "s1");
    expect(doc.getMap("storyboard").toJSON()).toEqual({ segments: { s1: { from: 0, to: 1, duration: 2 } } });
    expect(storyboardMode(doc)).toBe("average");
    setStoryboardMode(doc, "earliest", me);
    expect(storyboardMode(doc)).toBe("earliest");
    expect(readMeta(doc)).toMatchObject({ fps: 24, width: 640, timing: "seconds" });
    setMeta(doc, { fps: 25, timing: "frames" }, me);
    expect(toSeconds(doc, 50)).toBe(2);
  });
});
