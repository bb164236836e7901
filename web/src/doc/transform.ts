/** Transform arithmetic between the document's fields ([w, x, y, z] quaternions,
 * degrees for the properties panel) and three.js. */
import * as THREE from "three";
import type { NodeData, Quat, Vec3 } from "./nodes";

type TRS = Pick<NodeData, "translation" | "rotation" | "scale">;

export function toThreeQuat(q: Quat): THREE.Quaternion {
  return new THREE.Quaternion(q[1], q[2], q[3], q[0]).normalize();
}

export function fromThreeQuat(q: THREE.Quaternion): Quat {
  return [q.w, q.x, q.y, q.z].map(round) as Quat;
}

/** A quaternion as XYZ Euler angles in degrees (rotation about x, then y, then z). */
export function quatToEulerDegrees(q: Quat): Vec3 {
  const e = new THREE.Euler().setFromQuaternion(toThreeQuat(q), "XYZ");
  return [e.x, e.y, e.z].map((a) => round(THREE.MathUtils.radToDeg(a))) as Vec3;
}

export function eulerDegreesToQuat(deg: Vec3): Quat {
  const e = new THREE.Euler(...deg.map((d) => THREE.MathUtils.degToRad(d)) as Vec3, "XYZ");
  return fromThreeQuat(new THREE.Quaternion().setFromEuler(e));
}

export function matrixOf(t: TRS): THREE.Matrix4 {
  return new THREE.Matrix4().compose(new THREE.Vector3(...t.translation), toThreeQuat(t.rotation), new THREE.Vector3(...t.scale));
}

/** The single transform equal to `outer` applied after `inner` (for ungrouping). */
export function compose(outer: TRS, inner: TRS): TRS {
  const m = matrixOf(outer).multiply(matrixOf(inner));
  const p = new THREE.Vector3();
  const q = new THREE.Quaternion();
  const s = new THREE.Vector3();
  m.decompose(p, q, s);
  return { translation: p.toArray().map(round) as Vec3, rotation: fromThreeQuat(q), scale: s.toArray().map(round) as Vec3 };
}

/** Rounds to 1e-9 so that float noise does not reach the document. */
export function round(x: number): number {
  const r = Math.round(x * 1e9) / 1e9;
  return Object.is(r, -0) ? 0 : r;
}
