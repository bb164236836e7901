/**
 * Typed helpers over the document's other item maps (docs/studio.md): `tracks`,
 * `paths`, `increments` (id → Y.Map of fields, like `nodes`), the storyboard's `mode`
 * and `segments` (id → Y.Map), and `meta`. Times are seconds (or frames when
 * `meta.timing` is "frames"); every writer runs in one transaction with `origin`.
 */
import * as Y from "yjs";
import { boardMode, setBoardMode } from "./boards";
import { newId } from "./ids";

export type ItemMapKey = "tracks" | "paths" | "increments";

export interface Key {
  time: number;
  value: number[] | number | boolean;
  interpolation?: "step" | "linear" | "bezier" | "tcb";
  in_handle?: [number, number | number[]] | null;
  out_handle?: [number, number | number[]] | null;
  tension?: number; continuity?: number; bias?: number;
}
export interface Track { target: string; property: string; start?: number; keys: Key[] }
export interface Path {
  target: string; control_points: number[][]; degree?: number; orient?: boolean;
  speed?: "parametric" | "arc_length"; up?: number[]; forward?: number[]; start?: number; end?: number | null;
}
export interface Sequence { frames?: number; rotation?: number[]; scale?: number[]; translation?: number[] }
export interface Increments { target: string; start?: number; sequences: Sequence[] }
export interface Segment {
  from: string | number; to: string | number; duration: number; actor?: string | null;
  subtiming?: number[] | null; tracks?: string[];
}
export type StoryboardMode = "earliest" | "latest" | "fluid" | "average";

type Fields = Record<string, unknown>;

function plain(value: unknown): unknown {
  return value instanceof Y.AbstractType ? value.toJSON() : value;
}

function toItem(fields: Fields): Y.Map<unknown> {
  return new Y.Map<unknown>(Object.entries(fields).filter(([, v]) => v !== undefined));
}

export function itemsMap(doc: Y.Doc, key: ItemMapKey): Y.Map<Y.Map<unknown>> {
  return doc.getMap(key) as Y.Map<Y.Map<unknown>>;
}

/** One item's fields as JSON, or undefined. */
export function readItem<T = Fields>(map: Y.Map<Y.Map<unknown>>, id: string): T | undefined {
  const item = map.get(id);
  if (!(item instanceof Y.Map)) return undefined;
  const out: Fields = {};
  item.forEach((v, k) => { out[k] = plain(v); });
  return out as T;
}

/** Every item as [id, fields], sorted by id. */
export function listItems<T = Fields>(map: Y.Map<Y.Map<unknown>>): [string, T][] {
  return [...map.keys()].sort().map((id) => [id, readItem<T>(map, id)] as [string, T | undefined])
    .filter((e): e is [string, T] => e[1] !== undefined);
}

export function addItem(doc: Y.Doc, map: Y.Map<Y.Map<unknown>>, fields: Fields, origin: object | null, id = newId("i")): string {
  doc.transact(() => map.set(id, toItem(fields)), origin);
  return id;
}

/** Sets fields of one item (null or undefined deletes the field: its default). */
export function setItemFields(doc: Y.Doc, map: Y.Map<Y.Map<unknown>>, id: string, fields: Fields, origin: object | null): void {
  const item = map.get(id);
  if (!(item instanceof Y.Map)) return;
  doc.transact(() => {
    for (const [k, v] of Object.entries(fields)) {
      if (v === undefined || v === null) item.delete(k);
      else item.set(k, v);
    }
  }, origin);
}

/** Sets fields of one item, creating the item when missing (null or undefined deletes
 * the field: its default). */
export function writeItem(doc: Y.Doc, map: Y.Map<Y.Map<unknown>>, id: string, fields: Fields, origin: object | null): void {
  doc.transact(() => {
    let item = map.get(id);
    if (!(item instanceof Y.Map)) { item = new Y.Map<unknown>(); map.set(id, item); }
    for (const [k, v] of Object.entries(fields)) {
      if (v === undefined || v === null) item.delete(k);
      else item.set(k, v);
    }
  }, origin);
}

export function deleteItems(doc: Y.Doc, map: Y.Map<Y.Map<unknown>>, ids: string[], origin: object | null): void {
  doc.transact(() => ids.forEach((id) => map.delete(id)), origin);
}

/** The tracks, paths and increments that target `nodeId`, by map. */
export function motionsOf(doc: Y.Doc, nodeId: string): Record<ItemMapKey, string[]> {
  const out = { tracks: [], paths: [], increments: [] } as Record<ItemMapKey, string[]>;
  for (const key of ["tracks", "paths", "increments"] as ItemMapKey[]) {
    itemsMap(doc, key).forEach((item, id) => { if (item instanceof Y.Map && item.get("target") === nodeId) out[key].push(id); });
  }
  return out;
}

// ------------------------------------------------------------------ storyboard
export function storyboardMap(doc: Y.Doc): Y.Map<unknown> {
  return doc.getMap("storyboard") as Y.Map<unknown>;
}

/** The segments map. A document without one gets it here: call only after the
 * provider has synced (two clients creating it at once would each keep only their own). */
export function segmentsMap(doc: Y.Doc, origin: object | null = null): Y.Map<Y.Map<unknown>> {
  const board = storyboardMap(doc);
  let segments = board.get("segments");
  if (!(segments instanceof Y.Map)) {
    segments = new Y.Map<Y.Map<unknown>>();
    doc.transact(() => board.set("segments", segments), origin);
  }
  return segments as Y.Map<Y.Map<unknown>>;
}

/** The top board's timing mode (nested boards: doc/boards.ts, which reads and writes
 * every board, the top one included). */
export function storyboardMode(doc: Y.Doc): StoryboardMode {
  const mode = boardMode(doc, []);
  return (["earliest", "latest", "fluid", "average"].includes(mode) ? mode : "average") as StoryboardMode;
}

export function setStoryboardMode(doc: Y.Doc, mode: StoryboardMode, origin: object | null): void {
  setBoardMode(doc, [], mode, origin);
}

// ------------------------------------------------------------------ meta
export interface Meta {
  name: string; fps: number; duration: number | null; width: number; height: number;
  background: number[] | number[][]; timing: "seconds" | "frames";
}

/** The project settings with defaults filled in. */
export function readMeta(doc: Y.Doc): Meta {
  const m = doc.getMap("meta");
  const num = (k: string, d: number) => (typeof m.get(k) === "number" ? (m.get(k) as number) : d);
  const duration = m.get("duration");
  return {
    name: typeof m.get("name") === "string" ? (m.get("name") as string) : "studio",
    fps: num("fps", 24),
    duration: typeof duration === "number" ? duration : null,
    width: num("width", 640),
    height: num("height", 360),
    background: Array.isArray(m.get("background")) ? (m.get("background") as number[]) : [1, 1, 1],
    timing: m.get("timing") === "frames" ? "frames" : "seconds",
  };
}

export function setMeta(doc: Y.Doc, fields: Partial<Meta>, origin: object | null): void {
  const m = doc.getMap("meta");
  doc.transact(() => {
    for (const [k, v] of Object.entries(fields)) {
      if (v === undefined || v === null) m.delete(k);
      else m.set(k, v);
    }
  }, origin);
}

/** A time field in seconds, whatever `meta.timing` says. */
export function toSeconds(doc: Y.Doc, value: number): number {
  const meta = readMeta(doc);
  return meta.timing === "frames" ? value / meta.fps : value;
}
