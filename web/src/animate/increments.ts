/**
 * Incremental motion (Puppet Theater) as kinegraph's `Increments` accumulates it, for
 * the increments panel and the sequence blocks on the timeline. A sequence lasts
 * `frames` frames; each frame adds `rotation` (degrees about x, y, z), multiplies by
 * `scale` and adds `translation` (scene units). Left-out increments are kept from
 * the previous sequence (the first: none). Frame f means "after f increments".
 */

export type Triple = [number, number, number];

/** A sequence as the document stores it (`increments[id].sequences[n]`). */
export interface DocSequence {
  frames?: number;
  rotation?: Triple | null;
  scale?: Triple | null;
  translation?: Triple | null;
}

export interface ResolvedSequence { frames: number; rotation: Triple; scale: Triple; translation: Triple }

export const DEFAULT_FRAMES = 24;

/** Each sequence with its kept-over increments filled in. */
export function resolveSequences(seqs: DocSequence[]): ResolvedSequence[] {
  const out: ResolvedSequence[] = [];
  let last: ResolvedSequence = { frames: DEFAULT_FRAMES, rotation: [0, 0, 0], scale: [1, 1, 1], translation: [0, 0, 0] };
  for (const s of seqs) {
    last = {
      frames: s.frames ?? DEFAULT_FRAMES,
      rotation: s.rotation ? [...s.rotation] : last.rotation,
      scale: s.scale ? [...s.scale] : last.scale,
      translation: s.translation ? [...s.translation] : last.translation,
    };
    out.push(last);
  }
  return out;
}

export interface Pose {
  /** accumulated Euler angles (degrees, fixed axes x then y then z) */
  eulerDegrees: Triple;
  /** quaternion w, x, y, z of those angles: R = Rz · Ry · Rx */
  rotation: [number, number, number, number];
  scale: Triple;
  translation: Triple;
}

function quatMultiply(a: number[], b: number[]): [number, number, number, number] {
  const [aw, ax, ay, az] = a as [number, number, number, number];
  const [bw, bx, by, bz] = b as [number, number, number, number];
  return [aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
    aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw];
}

/** Quaternion of Euler angles in radians about fixed x, then y, then z. */
export function eulerXyzToQuaternion(a: Triple): [number, number, number, number] {
  const axis = (k: number, angle: number) => {
    const q = [Math.cos(angle / 2), 0, 0, 0];
    q[1 + k] = Math.sin(angle / 2);
    return q;
  };
  let q: number[] = axis(0, a[0]);
  q = quatMultiply(axis(1, a[1]), q);
  return quatMultiply(axis(2, a[2]), q);
}

/** The pose relative to the initial one at (fractional) frame f; frames outside
 * [0, total] hold the end poses. */
export function poseAt(seqs: DocSequence[], frame: number): Pose {
  const res = resolveSequences(seqs);
  const euler: Triple = [0, 0, 0], logScale: Triple = [0, 0, 0], trans: Triple = [0, 0, 0];
  let start = 0;
  for (const s of res) {
    const e = Math.min(s.frames, Math.max(0, frame - start));
    for (let k = 0; k < 3; k++) {
      euler[k]! += e * s.rotation[k]!;
      logScale[k]! += e * Math.log(s.scale[k]!);
      trans[k]! += e * s.translation[k]!;
    }
    start += s.frames;
  }
  const rad = euler.map((d) => (d * Math.PI) / 180) as Triple;
  return { eulerDegrees: euler, rotation: eulerXyzToQuaternion(rad),
    scale: logScale.map(Math.exp) as Triple, translation: trans };
}

export function totalFrames(seqs: DocSequence[]): number {
  return resolveSequences(seqs).reduce((n, s) => n + s.frames, 0);
}

/** Blocks for the timeline: each sequence's first frame and length. */
export function sequenceBlocks(seqs: DocSequence[]): { index: number; start: number; frames: number }[] {
  let start = 0;
  return resolveSequences(seqs).map((s, index) => {
    const block = { index, start, frames: s.frames };
    start += s.frames;
    return block;
  });
}

/** Append a sequence: the given increments, the rest kept from the last one. */
export function appendSequence(seqs: DocSequence[], next: DocSequence): DocSequence[] {
  const frames = next.frames ?? DEFAULT_FRAMES;
  if (!(Number.isInteger(frames) && frames >= 1 && frames <= 1e6)) {
    throw new Error(`frames ${frames}: give a whole number of frames from 1 to 1000000`);
  }
  for (const r of next.rotation ?? []) {
    if (!(Math.abs(r) <= 360)) throw new Error(`rotation ${r}°: each per-frame angle lies in −360…360 degrees`);
  }
  for (const k of next.scale ?? []) {
    if (!(k >= 0.001 && k <= 1000)) throw new Error(`scale ${k}: each factor lies in 0.001…1000`);
  }
  const seq: DocSequence = { frames };
  if (next.rotation) seq.rotation = [...next.rotation];
  if (next.scale) seq.scale = [...next.scale];
  if (next.translation) seq.translation = [...next.translation];
  return [...seqs, seq];
}
