/**
 * The animation part of the studio document, read and written on the Y.Doc as
 * docs/studio.md lays it out: `meta` (fps, timing, duration), `tracks`, `paths`,
 * `increments` and `storyboard` (mode, segments); every item a Y.Map of its fields,
 * each field a plain JSON value replaced whole. Writes go through one transaction
 * with the caller's origin, so they are undoable and merge with other users' edits.
 * Times stored in the document are in its unit (seconds, or frames when
 * `meta.timing` is "frames"); the helpers here convert at the edges. Items are read and
 * written through `doc/items.ts` and the storyboard through `doc/boards.ts` (the one
 * way to do either); this module adds the animation's views of them.
 */

import * as Y from "yjs";
import { boardSegments, deleteBoardSegment, writeBoardSegment } from "../doc/boards";
import { newId as makeId } from "../doc/ids";
import { deleteItems, itemsMap, listItems, readMeta, type ItemMapKey, writeItem as writeItemFields } from "../doc/items";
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

/** The timing part of the project settings (`doc/items.ts` reads them all). */
export function meta(doc: Y.Doc): Meta {
  const m = readMeta(doc);
  return { fps: m.fps > 0 ? m.fps : 24, timing: m.timing, duration: m.duration };
}

/** Seconds per document time unit. */
export function secondsPerUnit(m: Meta): number {
  return m.timing === "frames" ? 1 / m.fps : 1;
}

/** A random id from the allowed alphabet (`prefix-` and random characters), so two
 * clients never collide. */
export function newId(prefix: string): string {
  return makeId(`${prefix}-`);
}

type Fields = Record<string, unknown>;

function field<T>(item: Fields, name: string, fallback: T): T {
  const v = item[name];
  return (v === undefined || v === null ? fallback : v) as T;
}

export function tracks(doc: Y.Doc): Track[] {
  return listItems<Fields>(itemsMap(doc, "tracks")).flatMap(([id, m]) => {
    const keys = field<DocKey[]>(m, "keys", []);
    const target = field<string>(m, "target", ""), property = field<string>(m, "property", "");
    return Array.isArray(keys) && target && property
      ? [{ id, target, property, start: field<number>(m, "start", 0), keys }] : [];
  });
}

export function paths(doc: Y.Doc): PathItem[] {
  return listItems<Fields>(itemsMap(doc, "paths")).flatMap(([id, m]) => {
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
  return listItems<Fields>(itemsMap(doc, "increments")).flatMap(([id, m]) => {
    const seqs = field<DocSequence[]>(m, "sequences", []);
    const target = field<string>(m, "target", "");
    return target && Array.isArray(seqs) ? [{ id, target, start: field<number>(m, "start", 0), sequences: seqs }] : [];
  });
}

/** The top board's segments (nested boards: doc/boards.ts). */
export function segments(doc: Y.Doc): Record<string, DocSegment> {
  return boardSegments(doc, []);
}

/** Write fields of an item (creating the item when missing; null: the default). */
export function writeItem(doc: Y.Doc, collection: ItemMapKey, id: string, fields: Fields, origin: unknown): void {
  writeItemFields(doc, itemsMap(doc, collection), id, fields, origin as object | null);
}

export function deleteItem(doc: Y.Doc, collection: ItemMapKey, id: string, origin: unknown): void {
  deleteItems(doc, itemsMap(doc, collection), [id], origin as object | null);
}

export function writeSegment(doc: Y.Doc, id: string, fields: Partial<DocSegment>, origin: unknown): void {
  writeBoardSegment(doc, [], id, fields, origin);
}

export function deleteSegment(doc: Y.Doc, id: string, origin: unknown): void {
  deleteBoardSegment(doc, [], id, origin);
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
