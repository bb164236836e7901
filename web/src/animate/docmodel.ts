/**
 * The animation part of the studio document, read and written on the Y.Doc as
 * docs/studio.md lays it out: `meta` (fps, timing, duration), `tracks`, `paths`,
 * `increments` and `storyboard` (mode, segments); every item a Y.Map of its fields,
 * each field a plain JSON value replaced whole. Writes go through one transaction
 * with the caller's origin, so they are undoable and merge with other users' edits.
 * Times stored in the document are in its unit (seconds, or frames when
 * `meta.timing` is "frames"); the helpers here convert at the edges.
 */

import * as Y from "yjs";
import type { DocKey } from "./channel";
import type { DocSequence } from "./increments";
import type { DocSegment } from "./storyboard";
import { rescaleForFps, setKey } from "./keys";

export interface Meta { fps: number; timing: "seconds" | "frames"; duration: number | null }

export const TRANSFORM_PROPERTIES = ["translation", "rotation", "scale"] as const;

export interface Track { id: string; target: string; property: string; start: number; keys: DocKey[] }
export interface PathItem {
  id: string; target: string; control_points: number[][]; degree: number; orient: boolean;
  speed: "parametric" | "arc_length"; start: number; end: number | null;
}
export interface IncrementsItem { id: string; target: string; start: number; sequences: DocSequence[] }

export function meta(doc: Y.Doc): Meta {
  const m = doc.getMap("meta");
  const fps = Number(m.get("fps") ?? 24);
  return { fps: fps > 0 ? fps : 24, timing: m.get("timing") === "frames" ? "frames" : "seconds",
    duration: typeof m.get("duration") === "number" ? (m.get("duration") as number) : null };
}

/** Seconds per document time unit. */
export function secondsPerUnit(m: Meta): number {
  return m.timing === "frames" ? 1 / m.fps : 1;
}

/** A random id from the allowed alphabet, so two clients never collide. */
export function newId(prefix: string): string {
  const bytes = new Uint8Array(8);
  crypto.getRandomValues(bytes);
  return `${prefix}-${[...bytes].map((b) => b.toString(16).padStart(2, "0")).join("")}`;
}

function field<T>(item: unknown, name: string, fallback: T): T {
  if (item instanceof Y.Map) {
    const v = item.get(name);
    return (v === undefined || v === null ? fallback : v) as T;
  }
  return fallback;
}

function items(doc: Y.Doc, name: string): [string, Y.Map<unknown>][] {
  const out: [string, Y.Map<unknown>][] = [];
  doc.getMap(name).forEach((v, k) => { if (v instanceof Y.Map) out.push([k, v as Y.Map<unknown>]); });
  return out.sort((a, b) => (a[0] < b[0] ? -1 : a[0] > b[0] ? 1 : 0));
}

export function tracks(doc: Y.Doc): Track[] {
  return items(doc, "tracks").flatMap(([id, m]) => {
    const keys = field<DocKey[]>(m, "keys", []);
    const target = field<string>(m, "target", ""), property = field<string>(m, "property", "");
    return Array.isArray(keys) && target && property
      ? [{ id, target, property, start: field<number>(m, "start", 0), keys }] : [];
  });
}

export function paths(doc: Y.Doc): PathItem[] {
  return items(doc, "paths").flatMap(([id, m]) => {
    const cp = field<number[][]>(m, "control_points", []);
    const target = field<string>(m, "target", "");
    if (!target || !Array.isArray(cp)) return [];
    return [{ id, target, control_points: cp, degree: field<number>(m, "degree", 3),
      orient: field<boolean>(m, "orient", false),
      speed: field<string>(m, "speed", "parametric") === "arc_length" ? "arc_length" : "parametric",
      start: field<number>(m, "start", 0), end: field<number | null>(m, "end", null) }];
  });
}

export function incrementsItems(doc: Y.Doc): IncrementsItem[] {
  return items(doc, "increments").flatMap(([id, m]) => {
    const seqs = field<DocSequence[]>(m, "sequences", []);
    const target = field<string>(m, "target", "");
    return target && Array.isArray(seqs) ? [{ id, target, start: field<number>(m, "start", 0), sequences: seqs }] : [];
  });
}

export function segments(doc: Y.Doc): Record<string, DocSegment> {
  const sb = doc.getMap("storyboard");
  const segs = sb.get("segments");
  const out: Record<string, DocSegment> = {};
  if (segs instanceof Y.Map) {
    segs.forEach((v, k) => {
      if (v instanceof Y.Map) out[k] = v.toJSON() as DocSegment;
    });
  }
  return out;
}

/** Write fields of an item (creating the item's Y.Map when missing). */
export function writeItem(doc: Y.Doc, collection: string, id: string, fields: Record<string, unknown>,
  origin: unknown): void {
  doc.transact(() => {
    const top = doc.getMap(collection);
    let item = top.get(id);
    if (!(item instanceof Y.Map)) { item = new Y.Map(); top.set(id, item); }
    for (const [k, v] of Object.entries(fields)) (item as Y.Map<unknown>).set(k, v);
  }, origin);
}

export function deleteItem(doc: Y.Doc, collection: string, id: string, origin: unknown): void {
  doc.transact(() => doc.getMap(collection).delete(id), origin);
}

/** The storyboard's segments map, created on first use. */
function segmentMap(doc: Y.Doc): Y.Map<unknown> {
  const sb = doc.getMap("storyboard");
  let segs = sb.get("segments");
  if (!(segs instanceof Y.Map)) { segs = new Y.Map(); sb.set("segments", segs); }
  return segs as Y.Map<unknown>;
}

export function writeSegment(doc: Y.Doc, id: string, fields: Partial<DocSegment>, origin: unknown): void {
  doc.transact(() => {
    const segs = segmentMap(doc);
    let item = segs.get(id);
    if (!(item instanceof Y.Map)) { item = new Y.Map(); segs.set(id, item); }
    for (const [k, v] of Object.entries(fields)) (item as Y.Map<unknown>).set(k, v);
  }, origin);
}

export function deleteSegment(doc: Y.Doc, id: string, origin: unknown): void {
  doc.transact(() => segmentMap(doc).delete(id), origin);
}

/** The node's current value of a transform property (the document's, or the default). */
export function nodeProperty(doc: Y.Doc, nodeId: string, property: string): number[] | boolean | null {
  const node = doc.getMap("nodes").get(nodeId);
  if (!(node instanceof Y.Map)) return null;
  const v = node.get(property);
  if (Array.isArray(v)) return v.map(Number);
  if (typeof v === "boolean") return v;
  if (property === "translation") return [0, 0, 0];
  if (property === "rotation") return [1, 0, 0, 0];
  if (property === "scale") return [1, 1, 1];
  if (property === "visible") return true;
  return null;
}

/** The track animating (node, property), if any. */
export function trackFor(doc: Y.Doc, nodeId: string, property: string): Track | undefined {
  return tracks(doc).find((t) => t.target === nodeId && t.property === property);
}

/** Key time (document units) of a playhead time in seconds for a track: relative to
 * the track's start, snapped to the frame. */
export function keyTime(m: Meta, track: { start: number } | undefined, seconds: number): number {
  const frame = Math.round(seconds * m.fps + 1e-9);
  const t = m.timing === "frames" ? frame : frame / m.fps;
  return Math.max(0, t - (track?.start ?? 0));
}

/**
 * Insert (or update) keys of the given properties of a node at the playhead, from
 * the node's current values. Creates tracks as needed; one transaction.
 * Returns the ids of the tracks written.
 */
export function insertKeys(doc: Y.Doc, nodeId: string, seconds: number, origin: unknown,
  properties: readonly string[] = TRANSFORM_PROPERTIES): string[] {
  const m = meta(doc), written: string[] = [];
  doc.transact(() => {
    for (const property of properties) {
      const value = nodeProperty(doc, nodeId, property);
      if (value === null) continue;
      const track = trackFor(doc, nodeId, property);
      const t = keyTime(m, track, seconds);
      if (track) {
        writeItem(doc, "tracks", track.id, { keys: setKey(track.keys, t, value) }, origin);
        written.push(track.id);
      } else {
        const id = newId("track");
        writeItem(doc, "tracks", id, { target: nodeId, property,
          keys: [{ time: t, value, interpolation: property === "visible" ? "step" : "linear" }] }, origin);
        written.push(id);
      }
    }
  }, origin);
  return written;
}

/** When a keyed property of a node changes at a keyed time, that key takes the value.
 * Returns the id of the track updated, or null. */
export function updateKeyAtTime(doc: Y.Doc, nodeId: string, property: string, seconds: number,
  origin: unknown): string | null {
  const track = trackFor(doc, nodeId, property);
  if (!track) return null;
  const m = meta(doc), t = keyTime(m, track, seconds);
  const i = track.keys.findIndex((k) => Math.abs(k.time - t) <= 1e-6);
  if (i < 0) return null;
  const value = nodeProperty(doc, nodeId, property);
  if (value === null || JSON.stringify(value) === JSON.stringify(track.keys[i]!.value)) return null;
  writeItem(doc, "tracks", track.id, { keys: setKey(track.keys, t, value) }, origin);
  return track.id;
}

/**
 * Change the document's frame rate keeping every motion at its times in seconds: with
 * times in frames (`meta.timing` "frames") each key time, handle dt, start, end,
 * duration and segment duration is rescaled in the same transaction (not the keys of a
 * track a segment drives: those are fractions of the segment); with times in
 * seconds only `meta.fps` changes (increments, counted in frames, then play faster or
 * slower, as frames do).
 */
export function setFrameRate(doc: Y.Doc, fps: number, origin: unknown): void {
  if (!(fps >= 1 && fps <= 1000)) throw new Error(`frame rate ${fps}: give 1 to 1000 frames per second`);
  const m = meta(doc);
  const f = fps / m.fps;
  doc.transact(() => {
    doc.getMap("meta").set("fps", fps);
    if (m.timing !== "frames" || f === 1) return;
    // keys of a track a segment drives are fractions of the segment: they stay
    const driven = new Set(Object.values(segments(doc)).flatMap((s) => s.tracks ?? []));
    for (const t of tracks(doc)) {
      if (!driven.has(t.id)) writeItem(doc, "tracks", t.id, { start: t.start * f, keys: rescaleForFps(t.keys, m.fps, fps, "frames") }, origin);
    }
    for (const p of paths(doc)) writeItem(doc, "paths", p.id, { start: p.start * f, end: p.end === null ? null : p.end * f }, origin);
    for (const i of incrementsItems(doc)) writeItem(doc, "increments", i.id, { start: i.start * f }, origin);
    for (const [id, s] of Object.entries(segments(doc))) writeSegment(doc, id, { duration: (s.duration ?? 0) * f }, origin);
    if (m.duration !== null) doc.getMap("meta").set("duration", m.duration * f);
  }, origin);
}
