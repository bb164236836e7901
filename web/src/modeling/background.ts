/**
 * The document's background (`meta.background`: one RGB colour, or a [top, bottom]
 * pair for a vertical gradient, components 0–1) drawn behind the scene as
 * kinegraph draws it: `top` at the top edge, `bottom` at the bottom, linear in
 * between, in display values.
 */
import * as THREE from "three";

export type RGB = [number, number, number];

const isRgb = (v: unknown): v is RGB =>
  Array.isArray(v) && v.length === 3 && v.every((x) => typeof x === "number" && Number.isFinite(x));

/** [top, bottom] of a `meta.background` value; white when missing or malformed. */
export function parseBackground(value: unknown): [RGB, RGB] {
  if (isRgb(value)) return [[...value], [...value]];
  if (Array.isArray(value) && value.length === 2 && isRgb(value[0]) && isRgb(value[1])) {
    return [[...value[0]], [...value[1]]];
  }
  return [[1, 1, 1], [1, 1, 1]];
}

/** A full-screen quad drawn first (behind everything) with the gradient. */
export function backgroundQuad(): THREE.Mesh {
  const material = new THREE.ShaderMaterial({
    name: "kinegraph-background",
    uniforms: { top: { value: new THREE.Vector3(1, 1, 1) }, bottom: { value: new THREE.Vector3(1, 1, 1) } },
    vertexShader: /* glsl */ `
      varying float vT;
      void main() { vT = 0.5 - 0.5 * position.y; gl_Position = vec4(position.xy, 0.0, 1.0); }`,
    fragmentShader: /* glsl */ `
      uniform vec3 top;
      uniform vec3 bottom;
      varying float vT;
      void main() { gl_FragColor = vec4(top * (1.0 - vT) + bottom * vT, 1.0); }`,
    depthTest: false,
    depthWrite: false,
  });
  const quad = new THREE.Mesh(new THREE.PlaneGeometry(2, 2), material);
  quad.name = "kinegraph background";
  quad.frustumCulled = false;
  quad.renderOrder = -1e9;
  quad.userData.kinegraphBackground = true;
  return quad;
}

export function setBackground(quad: THREE.Mesh, value: unknown) {
  const [top, bottom] = parseBackground(value);
  const u = (quad.material as THREE.ShaderMaterial).uniforms;
  (u.top.value as THREE.Vector3).set(...top);
  (u.bottom.value as THREE.Vector3).set(...bottom);
}
