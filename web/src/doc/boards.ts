/**
 * Nested storyboards: a segment may hold its own board (`storyboard.segments[id].storyboard`,
 * the same shape as the top-level storyboard: `mode` and `segments`; its total replaces the
 * segment's duration). A *board path* is the list of segment ids leading from the top board
 * to the one the editor shows (`[]`: the top board). In the Y.Doc a nested board is a
 * Y.Map laid out like the top-level `storyboard` map (a plain JSON object, as a history
 * restore may leave it, is read the same way and turned into Y.Maps on the first edit).
 * Every writer runs in one transaction with the caller's origin. Durations in the
 * document's time unit; the server's timing answers are in global seconds.
 */

import * as Y from "yjs";

/** One segment of a board, as JSON (docs/studio.md): durations in the document's unit. */
export interface DocSegment {
  from: string | number;
  to: string | number;
  duration?: number;
  actor?: string | null;
  subtiming?: number[] | null;
  timing?: string | null;
  tracks?: string[];
  /** A nested board (same shape as the top-level storyboard), or null. */
  storyboard?: DocBoard | null;
}

export type BoardPath = readonly string[];

/** The JSON form of a board (top-level or nested). */
export interface DocBoard { mode?: string; segments?: Record<string, DocSegment> }

/** How many boards may nest below the top one (the server's limit). */
export const MAX_NESTING = 8;

// ------------------------------------------------------------------ pure parts

/** Does this segment hold a nested board? */
export function isNested(seg: DocSegment | undefined): boolean {
  const b = seg?.storyboard;
  return !!b && typeof b === "object";
}

/** The board at `path` in a JSON storyboard, or null when the path no longer leads to one. */
export function boardJson(top: DocBoard, path: BoardPath): DocBoard | null {
  let board: DocBoard = top;
  for (const id of path) {
    const seg = board.segments?.[id];
    if (!seg || !isNested(seg)) return null;
    board = seg.storyboard as DocBoard;
  }
  return board;
}

type Raw = Record<string, unknown>;

/** The server's timing of the board at `path` (`GET …/storyboard` nests each board's
 * timing under its segment as `storyboard`), or null when it has none. */
export function timingAt(raw: Raw | null, path: BoardPath): Raw | null {
  let board: Raw | null = raw;
  for (const id of path) {
    const segs = board && Array.isArray(board.segments) ? (board.segments as Raw[]) : [];
    const seg = segs.find((s) => s.id === id);
    board = seg && seg.storyboard && typeof seg.storyboard === "object" ? (seg.storyboard as Raw) : null;
    if (!board) return null;
  }
  return board;
}

/** The breadcrumb's labels: "Storyboard", then each segment's id. */
export function breadcrumb(path: BoardPath): string[] {
  return ["Storyboard", ...path];
}

/** The board a segment becomes when made nested: two events and one segment lasting
 * the segment's duration (1 when it had none). */
export function twoEventBoard(duration: number | undefined, id: string, mode = "average"): DocBoard {
  const d = typeof duration === "number" && duration > 0 ? duration : 1;
  return { mode, segments: { [id]: { from: 0, to: 1, duration: d, actor: null, subtiming: null, tracks: [] } } };
}

// ------------------------------------------------------------------ the Y.Doc

function toYBoard(json: DocBoard): Y.Map<unknown> {
  const segs = new Y.Map<unknown>();
  for (const [id, seg] of Object.entries(json.segments ?? {})) segs.set(id, toYSegment(seg));
  const board = new Y.Map<unknown>();
  board.set("mode", typeof json.mode === "string" ? json.mode : "average");
  board.set("segments", segs);
  return board;
}

function toYSegment(seg: DocSegment): Y.Map<unknown> {
  const item = new Y.Map<unknown>();
  for (const [k, v] of Object.entries(seg)) {
    if (v === undefined) continue;
    item.set(k, k === "storyboard" && v && typeof v === "object" ? toYBoard(v as DocBoard) : v);
  }
  return item;
}

/** The Y.Map of the board at `path` (the top: `doc.getMap("storyboard")`), or null.
 * With `create`, a missing `segments` map is made, and a nested board held as plain
 * JSON becomes Y.Maps (call it inside a transaction then). */
export function boardMap(doc: Y.Doc, path: BoardPath, create = false): Y.Map<unknown> | null {
  let board: Y.Map<unknown> = doc.getMap("storyboard");
  for (const id of path) {
    const segs = segmentsMap(board, create);
    const seg = segs?.get(id);
    if (!(seg instanceof Y.Map)) return null;
    let inner = seg.get("storyboard");
    if (!(inner instanceof Y.Map)) {
      if (!inner || typeof inner !== "object" || !create) return null;
      inner = toYBoard(inner as DocBoard);
      seg.set("storyboard", inner);
    }
    board = inner as Y.Map<unknown>;
  }
  if (create) segmentsMap(board, true);
  return board;
}

function segmentsMap(board: Y.Map<unknown>, create: boolean): Y.Map<unknown> | null {
  const segs = board.get("segments");
  if (segs instanceof Y.Map) return segs as Y.Map<unknown>;
  if (!create) return null;
  const json = segs && typeof segs === "object" ? (segs as Record<string, DocSegment>) : {};
  const made = new Y.Map<unknown>();
  for (const [id, seg] of Object.entries(json)) made.set(id, toYSegment(seg));
  board.set("segments", made);
  return made;
}

/** The board's segments as JSON (nested boards included). */
export function boardSegments(doc: Y.Doc, path: BoardPath): Record<string, DocSegment> {
  const board = boardMap(doc, path);
  if (board) {
    const segs = board.get("segments");
    const out: Record<string, DocSegment> = {};
    if (segs instanceof Y.Map) segs.forEach((v, k) => { if (v instanceof Y.Map) out[k] = v.toJSON() as DocSegment; });
    else if (segs && typeof segs === "object") Object.assign(out, segs);
    return out;
  }
  // a nested board still held as plain JSON inside its segment
  const top = doc.getMap("storyboard").toJSON() as DocBoard;
  return boardJson(top, path)?.segments ?? {};
}

/** The board's timing mode ("average" by default). */
export function boardMode(doc: Y.Doc, path: BoardPath): string {
  const mode = boardMap(doc, path)?.get("mode") ?? boardJson(doc.getMap("storyboard").toJSON() as DocBoard, path)?.mode;
  return typeof mode === "string" ? mode : "average";
}

export function setBoardMode(doc: Y.Doc, path: BoardPath, mode: string, origin: unknown): void {
  doc.transact(() => boardMap(doc, path, true)?.set("mode", mode), origin);
}

/** Write fields of a segment of the board at `path` (creating the segment when missing). */
export function writeBoardSegment(doc: Y.Doc, path: BoardPath, id: string, fields: Partial<DocSegment>,
  origin: unknown): void {
  doc.transact(() => {
    const segs = segmentsMap(boardMap(doc, path, true)!, true)!;
    let item = segs.get(id);
    if (!(item instanceof Y.Map)) { item = new Y.Map(); segs.set(id, item); }
    for (const [k, v] of Object.entries(fields)) {
      (item as Y.Map<unknown>).set(k, k === "storyboard" && v && typeof v === "object" ? toYBoard(v as DocBoard) : v);
    }
  }, origin);
}

export function deleteBoardSegment(doc: Y.Doc, path: BoardPath, id: string, origin: unknown): void {
  doc.transact(() => segmentsMap(boardMap(doc, path, true)!, true)!.delete(id), origin);
}

/** Make segment `id` of the board at `path` hold a two-event board (its sub-timing
 * cleared: a segment has either a nested board or a sub-timing). */
export function makeNested(doc: Y.Doc, path: BoardPath, id: string, innerId: string, origin: unknown): void {
  if (path.length >= MAX_NESTING) throw new Error(`boards nest at most ${MAX_NESTING} levels deep`);
  const seg = boardSegments(doc, path)[id];
  if (!seg) throw new Error(`no segment ${id} on this board`);
  writeBoardSegment(doc, path, id, { storyboard: twoEventBoard(seg.duration, innerId), subtiming: null }, origin);
}

/** The longest path (from the top) that still leads to a board: after another user
 * removes a nested board the editor shows the nearest board still there. */
export function existingPath(doc: Y.Doc, path: BoardPath): string[] {
  const top = doc.getMap("storyboard").toJSON() as DocBoard;
  const out: string[] = [];
  for (const id of path) {
    if (!boardJson(top, [...out, id])) break;
    out.push(id);
  }
  return out;
}
