/**
 * Key editing on one track's key list, as pure functions (the timeline and curve
 * editor call them and write the result back to the document in one transaction).
 * Times are in the document's unit (seconds, or frames when `meta.timing` is
 * "frames"); key lists are kept strictly increasing in time.
 */

import type { DocKey, Interpolation } from "./channel";

/** Two times closer than this (document units) are the same key time. */
export const TIME_EPSILON = 1e-6;

function sorted(keys: DocKey[]): DocKey[] {
  return keys.slice().sort((a, b) => a.time - b.time);
}

export function keyIndexAt(keys: DocKey[], time: number): number {
  return keys.findIndex((k) => Math.abs(k.time - time) <= TIME_EPSILON);
}

/** Insert a key at `time`, or update the value of the key already there (its
 * interpolation and handles are kept). */
export function setKey(keys: DocKey[], time: number, value: DocKey["value"],
  interpolation?: Interpolation): DocKey[] {
  if (!(time >= 0)) throw new Error(`key time ${time}: key times are ≥ 0`);
  const i = keyIndexAt(keys, time);
  if (i >= 0) {
    const out = keys.slice();
    out[i] = { ...keys[i]!, value: cloneValue(value), ...(interpolation ? { interpolation } : {}) };
    return out;
  }
  // a new key takes the interpolation of the key before it (a Bézier curve stays smooth)
  const before = keys.filter((k) => k.time < time).pop();
  const key: DocKey = { time, value: cloneValue(value),
    interpolation: interpolation ?? before?.interpolation ?? "linear" };
  return sorted([...keys, key]);
}

function cloneValue(v: DocKey["value"]): DocKey["value"] {
  return Array.isArray(v) ? v.slice() : v;
}

export function deleteKeys(keys: DocKey[], indices: Iterable<number>): DocKey[] {
  const drop = new Set(indices);
  return keys.filter((_, i) => !drop.has(i));
}

/** Move the selected keys by dt. Keys may not reach below 0 nor land on an unmoved
 * key (that would make two keys share a time): the move is then refused (null). */
export function moveKeys(keys: DocKey[], indices: Iterable<number>, dt: number): DocKey[] | null {
  const moving = new Set(indices);
  const out = keys.map((k, i) => (moving.has(i) ? { ...k, time: k.time + dt } : k));
  if (out.some((k) => k.time < -TIME_EPSILON)) return null;
  const s = sorted(out.map((k) => ({ ...k, time: Math.max(0, k.time) })));
  for (let i = 1; i < s.length; i++) if (s[i]!.time - s[i - 1]!.time <= TIME_EPSILON) return null;
  return s;
}

/** Copied keys with times relative to the first of them. */
export interface KeyClip { keys: DocKey[] }

export function copyKeys(keys: DocKey[], indices: Iterable<number>): KeyClip {
  const picked = [...new Set(indices)].sort((a, b) => a - b).map((i) => keys[i]!).filter(Boolean);
  const t0 = picked.length ? picked[0]!.time : 0;
  return { keys: picked.map((k) => ({ ...structuredClone(k), time: k.time - t0 })) };
}

/** Paste a clip with its first key at `time`; pasted keys replace keys at the same times. */
export function pasteKeys(keys: DocKey[], clip: KeyClip, time: number): DocKey[] {
  let out = keys.slice();
  for (const k of clip.keys) {
    const t = time + k.time;
    out = out.filter((o) => Math.abs(o.time - t) > TIME_EPSILON);
    out.push({ ...structuredClone(k), time: t });
  }
  return sorted(out);
}

/** Set the interpolation of the selected keys (the segment after each key). Switching
 * to automatic interpolation clears nothing: handles stay for when Bézier comes back. */
export function setInterpolation(keys: DocKey[], indices: Iterable<number>,
  interpolation: Interpolation): DocKey[] {
  const set = new Set(indices);
  return keys.map((k, i) => (set.has(i) ? { ...k, interpolation } : k));
}

/** Set a Bézier handle of key i; "aligned" turns the opposite handle to stay collinear
 * (keeping its length in the (time, value) plane), "free" leaves it. */
export function setHandle(keys: DocKey[], i: number, side: "in" | "out", handle: [number, number],
  mode: "free" | "aligned" = "free"): DocKey[] {
  const dv = handle[1];
  const dt = side === "out" ? Math.max(0, handle[0]) : Math.min(0, handle[0]);
  const key: DocKey = { ...keys[i]!, [`${side}_handle`]: [dt, dv] };
  if (mode === "aligned") {
    const other = side === "out" ? "in_handle" : "out_handle";
    const prev = keys[i]![other];
    const otherLen = prev ? Math.hypot(prev[0], typeof prev[1] === "number" ? prev[1] : prev[1][0] ?? 0) : Math.hypot(dt, dv);
    const len = Math.hypot(dt, dv);
    if (len > 0) key[other] = [(-dt / len) * otherLen, (-dv / len) * otherLen];
  }
  const out = keys.slice();
  out[i] = key;
  return out;
}

/** Set TCB parameters of key i, each clamped to [−1, 1]. */
export function setTcb(keys: DocKey[], i: number, params: { tension?: number; continuity?: number; bias?: number }): DocKey[] {
  const clamp = (x: number) => Math.min(1, Math.max(-1, x));
  const key: DocKey = { ...keys[i]! };
  for (const name of ["tension", "continuity", "bias"] as const) {
    const v = params[name];
    if (v !== undefined) key[name] = clamp(v);
  }
  const out = keys.slice();
  out[i] = key;
  return out;
}

/**
 * A new frame rate keeps keys at their times in seconds. With times in seconds
 * nothing changes; with `timing: "frames"` every time (and handle dt, and a
 * track's `start`) is multiplied by newFps / oldFps.
 */
export function rescaleForFps(keys: DocKey[], oldFps: number, newFps: number,
  timing: "seconds" | "frames"): DocKey[] {
  if (timing === "seconds" || oldFps === newFps) return keys;
  const f = newFps / oldFps;
  const handle = (h: DocKey["in_handle"]) => (h ? [h[0] * f, h[1]] as DocKey["in_handle"] : h);
  return keys.map((k) => ({ ...k, time: k.time * f,
    ...(k.in_handle ? { in_handle: handle(k.in_handle) } : {}),
    ...(k.out_handle ? { out_handle: handle(k.out_handle) } : {}) }));
}

/** Keys whose time lies in [t0, t1] (a box selection along time). */
export function keysInRange(keys: DocKey[], t0: number, t1: number): number[] {
  const lo = Math.min(t0, t1), hi = Math.max(t0, t1);
  return keys.flatMap((k, i) => (k.time >= lo - TIME_EPSILON && k.time <= hi + TIME_EPSILON ? [i] : []));
}

/** Snap a time to the nearest frame at fps (document units follow `timing`). */
export function snapToFrame(time: number, fps: number, timing: "seconds" | "frames"): number {
  return timing === "frames" ? Math.round(time) : Math.round(time * fps) / fps;
}
