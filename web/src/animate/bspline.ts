/**
 * Clamped B-spline paths as kinegraph's `BSpline` + `FollowPath` evaluate them, for
 * drawing a path in the viewport and its per-frame ticks. The parameter u ∈ [0, 1]
 * is normalized time over the path's interval; "parametric" speed maps it linearly
 * onto the curve's own parameter (crowded control points ⇒ slow motion), and
 * "arc_length" onto equal distances (constant speed). Lengths in scene units.
 */

export type Vec3 = [number, number, number];
export type Speed = "parametric" | "arc_length";

/** Clamped knot vector for `count` control points: ends repeated degree + 1 times,
 * uniform interior knots, domain [0, 1]. */
export function clampedKnots(count: number, degree: number): number[] {
  const interior: number[] = [];
  const pieces = count - degree;
  for (let i = 1; i < pieces; i++) interior.push(i / pieces);
  return [...new Array<number>(degree + 1).fill(0), ...interior, ...new Array<number>(degree + 1).fill(1)];
}

/** Gauss–Legendre nodes and weights on [0, 1] (8 points), as kinegraph integrates speed. */
const GL_X = [-0.9602898564975362, -0.7966664774136267, -0.525532409916329, -0.18343464249564978, 0.18343464249564978, 0.525532409916329, 0.7966664774136267, 0.9602898564975362];
const GL_W = [0.10122853629037706, 0.22238103445337443, 0.3137066458778869, 0.36268378337836166, 0.36268378337836166, 0.3137066458778869, 0.22238103445337443, 0.10122853629037706];
const NODES = GL_X.map((x) => (x + 1) / 2);
const WEIGHTS = GL_W.map((w) => w / 2);

export class BSplinePath {
  readonly points: number[][];
  readonly degree: number;
  readonly knots: number[];
  private readonly spans: number[];
  private derived: BSplinePath | null | undefined;

  constructor(points: number[][], degree = 3, knots?: number[]) {
    if (points.length < degree + 1) {
      throw new Error(`a degree-${degree} path needs at least ${degree + 1} control points`);
    }
    this.points = points.map((p) => p.slice());
    this.degree = degree;
    this.knots = knots ?? clampedKnots(points.length, degree);
    const spans: number[] = [];
    for (let i = degree; i < points.length; i++) if (this.knots[i]! < this.knots[i + 1]!) spans.push(i);
    this.spans = spans;
  }

  get domain(): [number, number] { return [this.knots[this.degree]!, this.knots[this.points.length]!]; }

  private span(u: number): number {
    let lo = 0, hi = this.spans.length;
    while (lo < hi) { const m = (lo + hi) >> 1; if (this.knots[this.spans[m]!]! <= u) lo = m + 1; else hi = m; }
    return this.spans[Math.min(Math.max(lo - 1, 0), this.spans.length - 1)]!;
  }

  /** The point at curve parameter u (clamped to the domain). */
  at(u: number): number[] {
    const [d0, d1] = this.domain;
    u = Math.min(d1, Math.max(d0, u));
    const p = this.degree, t = this.knots, span = this.span(u);
    // Cox–de Boor in triangular form; 0/0 terms (repeated knots) are 0
    const values = new Array<number>(p + 1).fill(0);
    const left = new Array<number>(p + 1).fill(0), right = new Array<number>(p + 1).fill(0);
    values[0] = 1;
    for (let j = 1; j <= p; j++) {
      left[j] = u - t[span + 1 - j]!;
      right[j] = t[span + j]! - u;
      let saved = 0;
      for (let r = 0; r < j; r++) {
        const denom = right[r + 1]! + left[j - r]!;
        const temp = denom !== 0 ? values[r]! / denom : 0;
        values[r] = saved + right[r + 1]! * temp;
        saved = left[j - r]! * temp;
      }
      values[j] = saved;
    }
    const dim = this.points[0]!.length;
    const out = new Array<number>(dim).fill(0);
    for (let j = 0; j <= p; j++) {
      const row = this.points[span - p + j]!;
      for (let d = 0; d < dim; d++) out[d]! += values[j]! * row[d]!;
    }
    return out;
  }

  /** The derivative curve (one degree less), or null for degree 0. */
  derivative(): BSplinePath | null {
    if (this.derived !== undefined) return this.derived;
    const p = this.degree;
    if (p === 0) { this.derived = null; return null; }
    const t = this.knots, n = this.points.length, q: number[][] = [];
    for (let i = 0; i + 1 < n; i++) {
      const gap = t[i + p + 1]! - t[i + 1]!;
      const f = gap > 0 ? p / gap : 0;
      q.push(this.points[i + 1]!.map((x, d) => f * (x - this.points[i]![d]!)));
    }
    this.derived = new BSplinePath(q, p - 1, t.slice(1, -1));
    return this.derived;
  }

  speed(u: number): number {
    const d = this.derivative();
    return d ? Math.hypot(...d.at(u)) : 0;
  }

  /** Distinct knots inside the domain: where the speed may jump. */
  breakpoints(): number[] {
    const [d0, d1] = this.domain;
    return [...new Set(this.knots.filter((k) => k >= d0 && k <= d1))].sort((a, b) => a - b);
  }

  /** ∫ₐᵇ |c′(u)| du on an interval inside one piece (8-point Gauss–Legendre). */
  speedIntegral(a: number, b: number): number {
    let s = 0;
    for (let i = 0; i < 8; i++) s += WEIGHTS[i]! * this.speed(a + (b - a) * NODES[i]!);
    return (b - a) * s;
  }
}

/** Constant-speed reparametrization, as kinegraph's ArcLength (normalized): a length
 * table over 64 sub-intervals per piece, a cubic Hermite inverse with slopes
 * 1/speed, polished by one Newton step. */
export class ArcLengthMap {
  readonly length: number;
  private readonly u: number[];
  private readonly s: number[];
  private readonly slope: number[];

  constructor(readonly curve: BSplinePath, samples = 64) {
    const breaks = curve.breakpoints(), m = Math.max(samples, 4);
    const u: number[] = [];
    for (let i = 0; i + 1 < breaks.length; i++) {
      for (let k = 0; k < m; k++) u.push(breaks[i]! + (breaks[i + 1]! - breaks[i]!) * (k / m));
    }
    u.push(breaks[breaks.length - 1]!);
    const pieces = u.slice(1).map((b, i) => curve.speedIntegral(u[i]!, b));
    const s = [0];
    for (const p of pieces) s.push(s[s.length - 1]! + p);
    this.u = u; this.s = s;
    this.length = s[s.length - 1]!;
    if (!(this.length > 0)) throw new Error("a constant-speed path needs control points that do not all coincide");
    const secant = pieces.map((p, i) => (u[i + 1]! - u[i]!) / Math.max(p, 1e-300));
    const fallback = [...secant, secant[secant.length - 1]!];
    this.slope = u.map((x, i) => {
      const v = curve.speed(x);
      const raw = v > 1e-9 * this.length ? 1 / v : fallback[i]!;
      return Math.min(raw, 4 * fallback[i]!);
    });
  }

  /** Curve parameter at arc length `dist` (clamped to [0, length]). */
  parameterAt(dist: number): number {
    const S = this.s, U = this.u;
    const x0 = Math.min(this.length, Math.max(0, dist));
    let lo = 0, hi = S.length;
    while (lo < hi) { const m = (lo + hi) >> 1; if (S[m]! <= x0) lo = m + 1; else hi = m; }
    const j = Math.min(Math.max(lo - 1, 0), S.length - 2);
    const ds = S[j + 1]! - S[j]!;
    const x = ds > 0 ? (x0 - S[j]!) / ds : 0;
    const x2 = x * x, x3 = x2 * x;
    let u = (2 * x3 - 3 * x2 + 1) * U[j]! + (x3 - 2 * x2 + x) * this.slope[j]! * ds
      + (-2 * x3 + 3 * x2) * U[j + 1]! + (x3 - x2) * this.slope[j + 1]! * ds;
    const a = U[j]!, b = U[j + 1]!;
    u = Math.min(b, Math.max(a, u));
    const error = S[j]! + this.curve.speedIntegral(a, u) - x0;
    const v = this.curve.speed(u);
    const step = v > 0 ? error / v : 0;
    return Math.min(b, Math.max(a, u - step));
  }
}

/** A document path (`paths[id]`) ready to evaluate at normalized time u ∈ [0, 1]. */
export class PathMotion {
  readonly curve: BSplinePath;
  private arc: ArcLengthMap | null = null;

  constructor(controlPoints: number[][], degree = 3, readonly speed: Speed = "parametric") {
    this.curve = new BSplinePath(controlPoints, degree);
  }

  /** Position at normalized time u (held outside [0, 1]). */
  at(u: number): number[] {
    u = Math.min(1, Math.max(0, u));
    const [d0, d1] = this.curve.domain;
    if (this.speed === "arc_length") {
      this.arc ??= new ArcLengthMap(this.curve);
      return this.curve.at(this.arc.parameterAt(u * this.arc.length));
    }
    return this.curve.at(d0 + (d1 - d0) * u);
  }

  /** The curve drawn as a polyline of `count` points at equal curve parameters. */
  polyline(count = 128): number[][] {
    const [d0, d1] = this.curve.domain, out: number[][] = [];
    for (let i = 0; i < count; i++) out.push(this.curve.at(d0 + ((d1 - d0) * i) / (count - 1)));
    return out;
  }

  /** Positions at every frame of the interval [start, end] seconds at `fps`: the
   * ticks that show the speed (frames f with start ≤ f / fps ≤ end). */
  ticks(start: number, end: number, fps: number): number[][] {
    const out: number[][] = [];
    const span = end - start;
    const first = Math.ceil(start * fps - 1e-9), last = Math.floor(end * fps + 1e-9);
    for (let f = first; f <= last; f++) out.push(this.at(span > 0 ? (f / fps - start) / span : 1));
    return out;
  }
}

/** Insert a control point on segment i → i+1 (its midpoint); returns new points. */
export function insertControlPoint(points: number[][], after: number): number[][] {
  const i = Math.min(Math.max(after, 0), points.length - 2);
  const mid = points[i]!.map((x, d) => (x + points[i + 1]![d]!) / 2);
  return [...points.slice(0, i + 1), mid, ...points.slice(i + 1)];
}

/** Delete control point i, refusing to go below degree + 1 points. */
export function deleteControlPoint(points: number[][], index: number, degree: number): number[][] {
  if (points.length <= degree + 1) {
    throw new Error(`a degree-${degree} path keeps at least ${degree + 1} control points`);
  }
  return points.filter((_, i) => i !== index);
}

/** Distances between consecutive ticks (scene units): short where the node is slow. */
export function tickSpacing(ticks: number[][]): number[] {
  return ticks.slice(1).map((p, i) => Math.hypot(...p.map((x, d) => x - ticks[i]![d]!)));
}
