/**
 * The browser's evaluation of a keyframe track, for drawing curves and previewing
 * edits before the server's glb arrives. It follows kinegraph's `Channel` rule for
 * rule (automatic "auto clamped" Bézier handles, overlapping handles shortened,
 * Newton-in-a-bracket for the Bézier time parameter, Kochanek–Bartels tangents from
 * mirrored phantom keys, slerp for linear rotations, renormalized smooth rotations),
 * so what is drawn is what the server plays. Times are seconds; values are vectors
 * (one component for scalar properties; quaternions w, x, y, z for rotations).
 */

export type Interpolation = "step" | "linear" | "bezier" | "tcb";
export const INTERPOLATIONS: readonly Interpolation[] = ["step", "linear", "bezier", "tcb"];

/** A handle as the document stores it: [dt (s), dvalue (one number or per component)]. */
export type Handle = [number, number | number[]];

/** A key as the document stores it (see docs/studio.md, `tracks[id].keys`). */
export interface DocKey {
  time: number;
  value: number | number[] | boolean;
  interpolation?: Interpolation;
  in_handle?: Handle | null;
  out_handle?: Handle | null;
  tension?: number;
  continuity?: number;
  bias?: number;
}

/** A resolved handle: dt (s) and one dvalue per component. */
interface Resolved { dt: number; dv: number[] }

interface Segment {
  kind: Interpolation;
  t0: number; t1: number;
  v0: number[]; v1: number[];
  bx: number[];            // 4 Bézier control times
  bv: number[][];          // 4 Bézier control values
  m0: number[]; m1: number[]; // TCB tangents per unit of local parameter
}

export function keyVector(value: DocKey["value"]): number[] {
  if (typeof value === "boolean") return [value ? 1 : 0];
  return typeof value === "number" ? [value] : value.map(Number);
}

function norm(v: number[]): number { return Math.hypot(...v); }
function unit(v: number[]): number[] { const n = norm(v); return v.map((x) => x / n); }
function dot(a: number[], b: number[]): number { return a.reduce((s, x, i) => s + x * b[i]!, 0); }

/** Slerp from a to b (unit quaternions) at s ∈ [0, 1], the shortest arc. */
export function slerp(a: number[], b: number[], s: number): number[] {
  a = unit(a); b = unit(b);
  let d = dot(a, b);
  if (d < 0) { b = b.map((x) => -x); }
  d = Math.abs(d);
  const theta = Math.acos(Math.min(1, Math.max(-1, d)));
  const sin = Math.sin(theta);
  let wa: number, wb: number;
  if (sin < 1e-9) { wa = 1 - s; wb = s; } else {
    wa = Math.sin((1 - s) * theta) / sin; wb = Math.sin(s * theta) / sin;
  }
  return unit(a.map((x, i) => wa * x + wb * b[i]!));
}

/** Bézier parameter s with x(s) = t for control times x (4): Newton kept inside a
 * shrinking bracket, bisecting when Newton would leave it (as kinegraph does). */
export function bezierParameter(x: number[], t: number): number {
  const [x0, x1, x2, x3] = x as [number, number, number, number];
  if (t <= x0) return 0;
  if (t >= x3) return 1;
  const a = x3 - 3 * x2 + 3 * x1 - x0, b = 3 * x2 - 6 * x1 + 3 * x0, c = 3 * (x1 - x0), d = x0;
  let s = Math.min(1, Math.max(0, (t - d) / (x3 - x0)));
  let lo = 0, hi = 1;
  const tol = 1e-14 * Math.max(Math.abs(x0), Math.abs(x1), Math.abs(x2), Math.abs(x3), 1);
  for (let i = 0; i < 60; i++) {
    const f = ((a * s + b) * s + c) * s + d - t;
    if (!(Math.abs(f) > tol)) break;
    if (f < 0) lo = s;
    if (f > 0) hi = s;
    const slope = (3 * a * s + 2 * b) * s + c;
    const newton = s - f / slope;
    s = slope > 0 && newton > lo && newton < hi ? newton : 0.5 * (lo + hi);
  }
  return s;
}

function cubicBezier(c: number[][], s: number): number[] {
  const r = 1 - s;
  return c[0]!.map((_, j) => r * r * r * c[0]![j]! + 3 * r * r * s * c[1]![j]!
    + 3 * r * s * s * c[2]![j]! + s * s * s * c[3]![j]!);
}

function hermite(v0: number[], m0: number[], v1: number[], m1: number[], s: number): number[] {
  const s2 = s * s, s3 = s2 * s;
  const h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
  return v0.map((x, j) => h00 * x + h10 * m0[j]! + h01 * v1[j]! + h11 * m1[j]!);
}

/** q and −q are one rotation: flip signs so neighbours have dot ≥ 0. */
function alignHemisphere(values: number[][]): number[][] {
  const out = values.map(unit);
  for (let i = 1; i < out.length; i++) {
    if (dot(out[i]!, out[i - 1]!) < 0) out[i] = out[i]!.map((x) => -x);
  }
  return out;
}

/** A track's keys evaluated the way kinegraph's Channel evaluates them. */
export class ChannelCurve {
  readonly times: number[];
  readonly values: number[][];
  readonly dim: number;
  readonly rotation: boolean;
  readonly inHandles: Resolved[];
  readonly outHandles: Resolved[];
  private readonly segments: Segment[];

  /**
   * @param keys the document's keys, times strictly increasing
   * @param rotation values are quaternions (slerp, renormalized smooth segments)
   * @param timeScale seconds per document time unit (1 / fps when `meta.timing` is
   *   "frames", the segment's span when a storyboard segment drives the track)
   */
  constructor(keys: DocKey[], rotation = false, timeScale = 1) {
    if (keys.length === 0) throw new Error("a track needs at least one key");
    this.rotation = rotation;
    this.times = keys.map((k) => k.time * timeScale);
    let values = keys.map((k) => keyVector(k.value));
    if (rotation) values = alignHemisphere(values);
    this.values = values;
    this.dim = values[0]!.length;
    const kinds = keys.map((k) => (typeof k.value === "boolean" ? "step" : k.interpolation ?? "linear"));
    const [autoIn, autoOut] = this.autoHandles();
    this.inHandles = keys.map((k, i) => this.readHandle(k.in_handle, autoIn[i]!, timeScale));
    this.outHandles = keys.map((k, i) => this.readHandle(k.out_handle, autoOut[i]!, timeScale));
    const tcb = tcbTangents(this.values, this.times, keys.map((k) => k.tension ?? 0),
      keys.map((k) => k.continuity ?? 0), keys.map((k) => k.bias ?? 0));
    this.segments = [];
    if (keys.length === 1) {
      const v = this.values[0]!;
      this.segments.push({ kind: "step", t0: this.times[0]!, t1: this.times[0]! + 1, v0: v, v1: v,
        bx: [0, 0, 0, 0], bv: [v, v, v, v], m0: v, m1: v });
      return;
    }
    for (let i = 0; i + 1 < keys.length; i++) {
      const t0 = this.times[i]!, t1 = this.times[i + 1]!, h = t1 - t0;
      const out = { ...this.outHandles[i]! }, inn = { ...this.inHandles[i + 1]! };
      // handles reaching past each other would run time backwards: shorten both
      const reach = out.dt - inn.dt;
      const shrink = reach > h ? h / reach : 1;
      const v0 = this.values[i]!, v1 = this.values[i + 1]!;
      this.segments.push({
        kind: kinds[i] as Interpolation, t0, t1, v0, v1,
        bx: [t0, t0 + out.dt * shrink, t1 + inn.dt * shrink, t1],
        bv: [v0, v0.map((x, j) => x + out.dv[j]! * shrink), v1.map((x, j) => x + inn.dv[j]! * shrink), v1],
        m0: tcb.out[i]!, m1: tcb.in[i + 1]!,
      });
    }
  }

  get domain(): [number, number] { return [this.times[0]!, this.times[this.times.length - 1]!]; }

  private autoHandles(): [Resolved[], Resolved[]] {
    const t = this.times, v = this.values, n = t.length;
    const slope = v.map((row) => row.map(() => 0));
    for (let i = 1; i + 1 < n; i++) {
      for (let j = 0; j < this.dim; j++) {
        const back = v[i]![j]! - v[i - 1]![j]!, ahead = v[i + 1]![j]! - v[i]![j]!;
        // flat at a local extremum so the curve does not overshoot the key
        slope[i]![j] = back * ahead <= 0 ? 0 : (v[i + 1]![j]! - v[i - 1]![j]!) / (t[i + 1]! - t[i - 1]!);
      }
    }
    const autoIn: Resolved[] = [], autoOut: Resolved[] = [];
    for (let i = 0; i < n; i++) {
      let dtIn = i > 0 ? -(t[i]! - t[i - 1]!) / 3 : 0;
      let dtOut = i + 1 < n ? (t[i + 1]! - t[i]!) / 3 : 0;
      if (n > 1 && i === 0) dtIn = -(t[1]! - t[0]!) / 3;
      if (n > 1 && i === n - 1) dtOut = (t[n - 1]! - t[n - 2]!) / 3;
      autoIn.push({ dt: dtIn, dv: slope[i]!.map((s) => s * dtIn) });
      autoOut.push({ dt: dtOut, dv: slope[i]!.map((s) => s * dtOut) });
    }
    return [autoIn, autoOut];
  }

  private readHandle(given: Handle | null | undefined, auto: Resolved, timeScale: number): Resolved {
    if (given === null || given === undefined) return auto;
    const dv = typeof given[1] === "number" ? new Array<number>(this.dim).fill(given[1]) : given[1].slice();
    return { dt: given[0] * timeScale, dv };
  }

  /** The value at time t (seconds), held at the end keys. */
  at(time: number): number[] {
    const [first, last] = this.domain;
    const t = Math.min(last, Math.max(first, time));
    const segs = this.segments;
    // the segment starting at the last key at or before t (the last from the last key on)
    let lo = 0, hi = this.times.length;
    while (lo < hi) { const mid = (lo + hi) >> 1; if (this.times[mid]! <= t) lo = mid + 1; else hi = mid; }
    const g = segs[Math.min(Math.max(lo - 1, 0), segs.length - 1)]!;
    const s = (t - g.t0) / (g.t1 - g.t0);
    if (t >= g.t1) return g.v1.slice();
    if (!(s > 0) || g.kind === "step") return g.v0.slice();
    let out: number[];
    if (g.kind === "linear") {
      out = this.rotation ? slerp(g.v0, g.v1, s) : g.v0.map((x, j) => x + s * (g.v1[j]! - x));
    } else if (g.kind === "bezier") {
      out = cubicBezier(g.bv, bezierParameter(g.bx, t));
    } else {
      out = hermite(g.v0, g.m0, g.v1, g.m1, s);
    }
    if (this.rotation && g.kind !== "linear") out = unit(out);
    return out;
  }

  /** Values at many times (seconds). */
  sample(times: number[]): number[][] { return times.map((t) => this.at(t)); }

  /** The resolved Bézier handles of key i as absolute (time, value) points per
   * component, for drawing: [in point, out point]. */
  handlePoints(i: number, component: number): [[number, number], [number, number]] {
    const t = this.times[i]!, v = this.values[i]![component]!;
    const a = this.inHandles[i]!, b = this.outHandles[i]!;
    return [[t + a.dt, v + a.dv[component]!], [t + b.dt, v + b.dv[component]!]];
  }
}

/** Kochanek–Bartels tangents (out, in) per key in local segment units, with the
 * uneven-spacing correction 2h/(h_prev + h_next) and mirrored phantom end keys. */
export function tcbTangents(p: number[][], times: number[], tension: number[],
  continuity: number[], bias: number[]): { out: number[][]; in: number[][] } {
  const n = p.length;
  const out: number[][] = [], inn: number[][] = [];
  if (n < 2) return { out: p.map((r) => r.map(() => 0)), in: p.map((r) => r.map(() => 0)) };
  const ext = [p[0]!.map((x, j) => 2 * x - p[1]![j]!), ...p,
    p[n - 1]!.map((x, j) => 2 * x - p[n - 2]![j]!)];
  const h = times.slice(1).map((t, i) => t - times[i]!);
  for (let i = 0; i < n; i++) {
    const tt = tension[i]!, c = continuity[i]!, b = bias[i]!;
    const back = ext[i + 1]!.map((x, j) => x - ext[i]![j]!);
    const ahead = ext[i + 2]!.map((x, j) => x - ext[i + 1]![j]!);
    const hPrev = i === 0 ? h[0]! : h[i - 1]!;
    const hNext = i === n - 1 ? h[n - 2]! : h[i]!;
    const fo = (2 * hNext) / (hPrev + hNext), fi = (2 * hPrev) / (hPrev + hNext);
    out.push(back.map((x, j) => ((1 - tt) * (1 + c) * (1 + b) / 2 * x
      + (1 - tt) * (1 - c) * (1 - b) / 2 * ahead[j]!) * fo));
    inn.push(back.map((x, j) => ((1 - tt) * (1 - c) * (1 + b) / 2 * x
      + (1 - tt) * (1 + c) * (1 - b) / 2 * ahead[j]!) * fi));
  }
  return { out, in: inn };
}
