/**
 * The lathe's profile model (pure): a polyline of points [r, z] beside the axis,
 * r the distance from the axis and z the height, both in scene units. Every
 * function returns a new list; none changes its argument. The document's
 * `revolve` recipe takes these points as its `profile`.
 */

export type ProfilePoint = [number, number];

/** What a profile may hold: the limits of the `revolve` recipe. */
export const MIN_POINTS = 2;
export const MAX_POINTS = 4096;

export class ProfileError extends Error {
  constructor(message: string) {
    super(message);
    this.name = "ProfileError";
  }
}

/** One problem with a profile: the point's index (or -1 for the whole list). */
export interface ProfileIssue {
  index: number;
  message: string;
}

/** Every problem of a profile, first to last; an empty list when it is valid. */
export function profileIssues(points: readonly ProfilePoint[]): ProfileIssue[] {
  const issues: ProfileIssue[] = [];
  if (points.length < MIN_POINTS) {
    issues.push({ index: -1, message: `the profile has ${points.length} point(s); a lathe needs at least ${MIN_POINTS}` });
  }
  if (points.length > MAX_POINTS) {
    issues.push({ index: -1, message: `the profile has ${points.length} points; at most ${MAX_POINTS} are allowed` });
  }
  points.forEach((p, i) => {
    if (!Array.isArray(p) || p.length !== 2 || !p.every(Number.isFinite)) {
      issues.push({ index: i, message: `point ${i + 1} is not two finite numbers [r, z]` });
    } else if (p[0] < 0) {
      issues.push({ index: i, message: `point ${i + 1} has r = ${p[0]}; the radius must be ≥ 0 (the axis is r = 0)` });
    }
  });
  return issues;
}

/** Throws a ProfileError naming the first bad point; returns the points otherwise. */
export function validateProfile(points: readonly ProfilePoint[]): ProfilePoint[] {
  const issues = profileIssues(points);
  if (issues.length) throw new ProfileError(issues[0].message);
  return points.map((p) => [p[0], p[1]]);
}

/** A point kept on the valid side of the axis (r ≥ 0). */
export function clampPoint(p: ProfilePoint): ProfilePoint {
  return [Math.max(0, p[0]), p[1]];
}

/** The points with point `index` moved to `to` (clamped to r ≥ 0). */
export function movePoint(points: readonly ProfilePoint[], index: number, to: ProfilePoint): ProfilePoint[] {
  checkIndex(points, index);
  return points.map((p, i) => (i === index ? clampPoint(to) : [p[0], p[1]]));
}

/** The points with `p` added after the last one (a click on empty space). */
export function appendPoint(points: readonly ProfilePoint[], p: ProfilePoint): ProfilePoint[] {
  if (points.length >= MAX_POINTS) throw new ProfileError(`the profile already has ${MAX_POINTS} points, the most allowed`);
  return [...points.map((q) => [q[0], q[1]] as ProfilePoint), clampPoint(p)];
}

/** The points with `p` inserted on segment `segment` (between points segment and segment + 1). */
export function insertPoint(points: readonly ProfilePoint[], segment: number, p: ProfilePoint): ProfilePoint[] {
  if (!Number.isInteger(segment) || segment < 0 || segment >= points.length - 1) {
    throw new ProfileError(`segment ${segment} does not exist; the profile has segments 0–${points.length - 2}`);
  }
  if (points.length >= MAX_POINTS) throw new ProfileError(`the profile already has ${MAX_POINTS} points, the most allowed`);
  const out = points.map((q) => [q[0], q[1]] as ProfilePoint);
  out.splice(segment + 1, 0, clampPoint(p));
  return out;
}

/** The points without point `index`; a profile keeps at least two points. */
export function deletePoint(points: readonly ProfilePoint[], index: number): ProfilePoint[] {
  checkIndex(points, index);
  if (points.length <= MIN_POINTS) {
    throw new ProfileError(`point ${index + 1} cannot be deleted: a lathe profile needs at least ${MIN_POINTS} points`);
  }
  return points.filter((_, i) => i !== index).map((p) => [p[0], p[1]]);
}

/** The index of the point nearest to `q` within `radius` (same units), or -1. */
export function nearestPoint(points: readonly ProfilePoint[], q: ProfilePoint, radius: number): number {
  let best = -1;
  let bestD = radius;
  points.forEach((p, i) => {
    const d = Math.hypot(p[0] - q[0], p[1] - q[1]);
    if (d <= bestD) {
      best = i;
      bestD = d;
    }
  });
  return best;
}

/** The segment nearest to `q`: its index, the parameter t (0–1) of the nearest
 * place along it, that place, and the distance; null with fewer than two points. */
export function nearestSegment(
  points: readonly ProfilePoint[],
  q: ProfilePoint,
): { segment: number; t: number; at: ProfilePoint; distance: number } | null {
  let best: { segment: number; t: number; at: ProfilePoint; distance: number } | null = null;
  for (let i = 0; i + 1 < points.length; i++) {
    const [ax, az] = points[i];
    const [bx, bz] = points[i + 1];
    const dx = bx - ax;
    const dz = bz - az;
    const len2 = dx * dx + dz * dz;
    const t = len2 > 0 ? Math.min(1, Math.max(0, ((q[0] - ax) * dx + (q[1] - az) * dz) / len2)) : 0;
    const at: ProfilePoint = [ax + t * dx, az + t * dz];
    const distance = Math.hypot(q[0] - at[0], q[1] - at[1]);
    if (!best || distance < best.distance) best = { segment: i, t, at, distance };
  }
  return best;
}

/** The profile's length along its segments. */
export function profileLength(points: readonly ProfilePoint[]): number {
  let total = 0;
  for (let i = 0; i + 1 < points.length; i++) {
    total += Math.hypot(points[i + 1][0] - points[i][0], points[i + 1][1] - points[i][1]);
  }
  return total;
}

/** `n` points spaced evenly by arc length along the polyline, keeping both ends
 * (the lathe panel's "points" field). */
export function resample(points: readonly ProfilePoint[], n: number): ProfilePoint[] {
  if (!Number.isInteger(n) || n < MIN_POINTS || n > MAX_POINTS) {
    throw new ProfileError(`points = ${n}: give a whole number from ${MIN_POINTS} to ${MAX_POINTS}`);
  }
  validateProfile(points);
  const cumulative = [0];
  for (let i = 0; i + 1 < points.length; i++) {
    cumulative.push(cumulative[i] + Math.hypot(points[i + 1][0] - points[i][0], points[i + 1][1] - points[i][1]));
  }
  const total = cumulative[cumulative.length - 1];
  if (total === 0) throw new ProfileError("all profile points are at one place; a profile needs length to resample");
  const out: ProfilePoint[] = [];
  let seg = 0;
  for (let k = 0; k < n; k++) {
    const s = (total * k) / (n - 1);
    while (seg < points.length - 2 && cumulative[seg + 1] < s) seg++;
    const span = cumulative[seg + 1] - cumulative[seg];
    const t = span > 0 ? Math.min(1, Math.max(0, (s - cumulative[seg]) / span)) : 0;
    const [ax, az] = points[seg];
    const [bx, bz] = points[seg + 1];
    out.push([Math.max(0, ax + t * (bx - ax)), az + t * (bz - az)]);
  }
  out[0] = [points[0][0], points[0][1]];
  out[n - 1] = [points[points.length - 1][0], points[points.length - 1][1]];
  return out;
}

/** The bounding box of the profile: [rMin, rMax, zMin, zMax]. */
export function profileBounds(points: readonly ProfilePoint[]): [number, number, number, number] {
  let r0 = Infinity, r1 = -Infinity, z0 = Infinity, z1 = -Infinity;
  for (const [r, z] of points) {
    r0 = Math.min(r0, r);
    r1 = Math.max(r1, r);
    z0 = Math.min(z0, z);
    z1 = Math.max(z1, z);
  }
  return [r0, r1, z0, z1];
}

/** The document's `revolve` recipe for a profile, its rotation steps and sweep angle (degrees). */
export function revolveRecipe(points: readonly ProfilePoint[], segments: number, angle: number) {
  const profile = validateProfile(points);
  if (!Number.isInteger(segments) || segments < 3 || segments > 512) {
    throw new ProfileError(`rotation steps = ${segments}: give a whole number from 3 to 512`);
  }
  if (!Number.isFinite(angle) || angle <= 0 || angle > 360) {
    throw new ProfileError(`sweep angle = ${angle}: give degrees above 0 and at most 360`);
  }
  return { type: "revolve" as const, profile, segments, angle };
}

/** The profile of a document recipe, or null when it is not a usable revolve. */
export function profileOfRecipe(recipe: unknown): { points: ProfilePoint[]; segments: number; angle: number } | null {
  if (!recipe || typeof recipe !== "object") return null;
  const r = recipe as { type?: unknown; profile?: unknown; segments?: unknown; angle?: unknown };
  if (r.type !== "revolve" || !Array.isArray(r.profile)) return null;
  const points = r.profile.filter((p): p is ProfilePoint =>
    Array.isArray(p) && p.length === 2 && p.every((v) => typeof v === "number" && Number.isFinite(v)));
  if (points.length !== r.profile.length) return null;
  return {
    points: points.map((p) => [p[0], p[1]]),
    segments: typeof r.segments === "number" ? r.segments : 24,
    angle: typeof r.angle === "number" ? r.angle : 360,
  };
}

function checkIndex(points: readonly ProfilePoint[], index: number) {
  if (!Number.isInteger(index) || index < 0 || index >= points.length) {
    throw new ProfileError(`point ${index + 1} does not exist; the profile has ${points.length} points`);
  }
}
