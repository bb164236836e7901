/**
 * kinegraph's shading model in three.js: the Blinn–Phong formula of kinegraph's
 * renderer (its CPU kernels and its GL backend), so that the viewport looks like
 * `kinegraph render`. For a surface point P with unit normal N seen along V
 * (towards the eye), each light gives a radiance Lc (colour × intensity) and a unit
 * vector L towards the light:
 *
 *   ambient:      D += ambient · Lc
 *   directional:  L = −direction
 *   point:        L = (pos − P)/d, Lc /= (c + l·d + q·d²)
 *   spot:         as point, times a smoothstep from cos(angle) to cos(angle·(1 − blend))
 *
 * and D += diffuse · Lc · max(N·L, 0); where N·L > 0 also
 * S += specular · Lc · max(N·H, 0)^shininess with H = normalize(L + V).
 * The pixel is clamp(emissive + base · D + S, 0, 1), in display values: no colour
 * management, no tone mapping. Both sides of every triangle are lit (the back as if
 * it faced the eye), as kinegraph draws them.
 *
 * The material parameters come from the glb: kinegraph writes each material's own
 * fields into the glTF material's extras (`extras.kinegraph`), each light into its
 * node's extras (`extras.kinegraph.light`, positions and directions in kinegraph's
 * Z-up world) and the ambient lights into the scene's extras. GLTFLoader copies
 * extras into `userData`.
 *
 * A textured material (the glb's baseColorTexture, on a mesh with TEXCOORD_0) keeps
 * its image: the base colour is then texture × colour (alpha × opacity), the texel
 * values used as they are stored (sRGB-encoded, as kinegraph's renderer uses them),
 * with the file's sampler (wrap, filters; GLTFLoader reads it).
 */
import * as THREE from "three";

/** The most lights one material takes (kinegraph's GL backend takes 16 too). */
export const MAX_LIGHTS = 16;

/** kinegraph's Material fields (defaults as in kinegraph.scene.Material). */
export interface KgMaterial {
  color: [number, number, number];
  ambient: number;
  diffuse: number;
  specular: number;
  shininess: number;
  opacity: number;
  emissive: [number, number, number];
  flat: boolean;
}

export const DEFAULT_MATERIAL: KgMaterial = {
  color: [0.8, 0.8, 0.8], ambient: 0.25, diffuse: 0.75, specular: 0.25, shininess: 32,
  opacity: 1, emissive: [0, 0, 0], flat: false,
};

/** One light in the shader's terms (three's world coordinates). */
export interface KgLight {
  kind: 0 | 1 | 2 | 3; // ambient, directional, point, spot
  radiance: [number, number, number];
  position: [number, number, number];
  direction: [number, number, number]; // the way the light travels (unit)
  attenuation: [number, number, number]; // c, l, q
  cosOuter: number;
  cosInner: number;
}

/** kinegraph's default lights (kinegraph.scene.default_lights), Z-up world. */
export function defaultLights(): Record<string, unknown>[] {
  return [
    { type: "AmbientLight", color: [1, 1, 1], intensity: 0.35 },
    { type: "DirectionalLight", direction: [-0.4, -0.6, -1.0], color: [1, 1, 1], intensity: 0.85 },
    { type: "DirectionalLight", direction: [0.7, 0.4, -0.3], color: [1, 1, 1], intensity: 0.3 },
  ];
}

const num = (v: unknown, d: number) => (typeof v === "number" && Number.isFinite(v) ? v : d);
const vec3 = (v: unknown, d: [number, number, number]): [number, number, number] =>
  Array.isArray(v) && v.length >= 3 && v.slice(0, 3).every((x) => typeof x === "number" && Number.isFinite(x))
    ? [v[0], v[1], v[2]] : [d[0], d[1], d[2]];

/** A kinegraph material from a glTF material's `extras.kinegraph` (missing fields: defaults). */
export function materialOfExtras(extras: unknown): KgMaterial {
  const e = (extras && typeof extras === "object" ? extras : {}) as Record<string, unknown>;
  const d = DEFAULT_MATERIAL;
  return {
    color: vec3(e.color, d.color), ambient: num(e.ambient, d.ambient), diffuse: num(e.diffuse, d.diffuse),
    specular: num(e.specular, d.specular), shininess: Math.max(1e-3, num(e.shininess, d.shininess)),
    opacity: num(e.opacity, d.opacity), emissive: vec3(e.emissive, d.emissive), flat: e.flat === true,
  };
}

/** A shader light from kinegraph's light dict (`Light.to_dict()`: type, color,
 * intensity, position, direction, attenuation, angle in radians, blend), its
 * vectors carried from kinegraph's world to three's by `toWorld`. */
export function lightOfDict(d: Record<string, unknown>, toWorld?: THREE.Matrix4): KgLight | null {
  const type = d.type;
  const kind = type === "AmbientLight" ? 0 : type === "DirectionalLight" ? 1 : type === "PointLight" ? 2
    : type === "SpotLight" ? 3 : -1;
  if (kind < 0) return null;
  const color = vec3(d.color, [1, 1, 1]);
  const k = Math.max(0, num(d.intensity, 1));
  const pos = new THREE.Vector3(...vec3(d.position, [0, 0, 0]));
  const dir = new THREE.Vector3(...vec3(d.direction, [0, 0, -1]));
  if (dir.lengthSq() === 0) dir.set(0, 0, -1);
  dir.normalize();
  if (toWorld) {
    pos.applyMatrix4(toWorld);
    dir.transformDirection(toWorld);
  }
  const angle = num(d.angle, Math.PI / 6);
  const blend = num(d.blend, 0.15);
  return {
    kind: kind as KgLight["kind"],
    radiance: [color[0] * k, color[1] * k, color[2] * k],
    position: [pos.x, pos.y, pos.z],
    direction: [dir.x, dir.y, dir.z],
    attenuation: vec3(d.attenuation, [1, 0, 0]),
    cosOuter: Math.cos(angle),
    cosInner: Math.cos(angle * (1 - blend)),
  };
}

/** Lights packed as kinegraph's GL backend packs them: four vec4 per light, the 16
 * floats (kind, rgb, position, direction, attenuation, cos outer, cos inner, pad). */
export function packLights(lights: readonly KgLight[]): THREE.Vector4[] {
  const out: THREE.Vector4[] = [];
  for (let i = 0; i < MAX_LIGHTS; i++) {
    const l = lights[i];
    if (!l) {
      out.push(new THREE.Vector4(), new THREE.Vector4(), new THREE.Vector4(), new THREE.Vector4());
      continue;
    }
    const r = [l.kind, ...l.radiance, ...l.position, ...l.direction, ...l.attenuation, l.cosOuter, l.cosInner, 0];
    for (let j = 0; j < 16; j += 4) out.push(new THREE.Vector4(r[j], r[j + 1], r[j + 2], r[j + 3]));
  }
  return out;
}

/** The uniforms every kinegraph material shares (one light set per scene). */
export interface SharedUniforms {
  kgLights: { value: THREE.Vector4[] };
  kgLightCount: { value: number };
}

export function sharedUniforms(): SharedUniforms {
  return { kgLights: { value: packLights([]) }, kgLightCount: { value: 0 } };
}

export function setLights(shared: SharedUniforms, lights: readonly KgLight[]) {
  const packed = packLights(lights.slice(0, MAX_LIGHTS));
  shared.kgLights.value.forEach((v, i) => v.copy(packed[i]));
  shared.kgLightCount.value = Math.min(lights.length, MAX_LIGHTS);
}

/** The lights of a loaded kinegraph glb under `root`: each light node's own
 * kinegraph light (extras), the scene's ambient lights; kinegraph's defaults when
 * the file names none. Vectors in three's world (through the Z-up node). */
export function lightsOfScene(root: THREE.Object3D): KgLight[] {
  let zUp: THREE.Object3D | undefined;
  const dicts: Record<string, unknown>[] = [];
  let found = false;
  root.traverse((o) => {
    const kg = (o.userData as { kinegraph?: Record<string, unknown> }).kinegraph;
    if (!kg) return;
    if (kg.role === "z_up" && !zUp) zUp = o;
    if (kg.role === "light" && kg.light && typeof kg.light === "object") {
      dicts.push(kg.light as Record<string, unknown>);
      found = true;
    }
    if (Array.isArray(kg.ambient)) {
      for (const a of kg.ambient) dicts.push({ type: "AmbientLight", ...(a as object) });
      found = true;
    }
  });
  if (!zUp) return [];
  zUp.updateWorldMatrix(true, false);
  const m = zUp.matrixWorld;
  return (found ? dicts : defaultLights()).map((d) => lightOfDict(d, m)).filter((l): l is KgLight => l !== null);
}

const VERTEX = /* glsl */ `
varying vec3 vWorld;
varying vec3 vNormal;
varying vec3 vBase;
varying vec2 vUv;
uniform vec3 kgColor;
void main() {
  vec4 w = modelMatrix * vec4(position, 1.0);
#ifdef KG_MAP
  vUv = uv;
#endif
  vWorld = w.xyz;
  vNormal = transpose(inverse(mat3(modelMatrix))) * normal;
#ifdef KG_VERTEX_COLOR
  vBase = color.rgb;
#else
  vBase = kgColor;
#endif
  gl_Position = projectionMatrix * viewMatrix * w;
}
`;

const FRAGMENT = /* glsl */ `
#define MAX_LIGHTS ${MAX_LIGHTS}
uniform vec4 kgLights[4 * MAX_LIGHTS];
uniform int kgLightCount;
uniform vec4 kgMaterial;     // ambient, diffuse, specular, shininess
uniform vec3 kgEmissive;
uniform float kgOpacity;
uniform float kgSpecCutoff;  // N·H below which the highlight is < 1e-7: skipped
varying vec3 vWorld;
varying vec3 vNormal;
varying vec3 vBase;
varying vec2 vUv;
#ifdef KG_MAP
uniform sampler2D kgMap;
#endif

void surfaceLight(vec3 P, vec3 N, vec3 V, out vec3 D, out vec3 S) {
  D = vec3(0.0);
  S = vec3(0.0);
  for (int i = 0; i < MAX_LIGHTS; ++i) {
    if (i >= kgLightCount) break;
    vec4 a = kgLights[4 * i], b = kgLights[4 * i + 1], c = kgLights[4 * i + 2], d = kgLights[4 * i + 3];
    int kind = int(a.x + 0.5);
    vec3 radiance = a.yzw;
    if (kind == 0) { D += kgMaterial.x * radiance; continue; }
    vec3 L;
    float scale = 1.0;
    if (kind == 1) {
      L = -vec3(b.w, c.x, c.y);
    } else {
      L = b.xyz - P;
      float dist = length(L);
      if (dist <= 0.0) continue;
      L /= dist;
      scale = 1.0 / (c.z + c.w * dist + d.x * dist * dist);
      if (kind == 3) {
        float cosT = -dot(L, vec3(b.w, c.x, c.y));
        float outer = d.y, inner = d.z, spot;
        if (cosT >= inner) spot = 1.0;
        else if (cosT <= outer) spot = 0.0;
        else { float t = (cosT - outer) / (inner - outer); spot = t * t * (3.0 - 2.0 * t); }
        scale *= spot;
      }
    }
    float ndl = dot(N, L);
    if (ndl > 0.0 && scale != 0.0) {
      D += kgMaterial.y * ndl * scale * radiance;
      vec3 H = L + V;
      float hn = length(H);
      if (hn > 0.0 && kgMaterial.z > 0.0) {
        float ndh = dot(N, H) / hn;
        if (ndh > kgSpecCutoff) S += kgMaterial.z * scale * pow(ndh, kgMaterial.w) * radiance;
      }
    }
  }
}

void main() {
  vec3 toEye = cameraPosition - vWorld;
  float e = length(toEye);
  vec3 V = e > 0.0 ? toEye / e : vec3(0.0, 0.0, 1.0);
#ifdef KG_FLAT
  // the face's own normal, turned towards the eye (kinegraph's flat shading)
  vec3 N = normalize(cross(dFdx(vWorld), dFdy(vWorld)));
  if (dot(N, toEye) < 0.0) N = -N;
#else
  vec3 N = normalize(vNormal);
  if (!gl_FrontFacing) N = -N;
#endif
  vec3 D, S;
  surfaceLight(vWorld, N, V, D, S);
#ifdef KG_MAP
  vec4 texel = texture2D(kgMap, vUv);
  vec3 base = vBase * texel.rgb;
  float alpha = kgOpacity * texel.a;
#else
  vec3 base = vBase;
  float alpha = kgOpacity;
#endif
  gl_FragColor = vec4(clamp(kgEmissive + base * D + S, 0.0, 1.0), alpha);
}
`;

/** kinegraph's specular cutoff (kinegraph.render.shading.specular_cutoff). */
export function specularCutoff(shininess: number): number {
  return Math.exp(Math.log(1e-7) / shininess);
}

/** A three ShaderMaterial drawing `m` with kinegraph's shading under the shared lights;
 * `map`: its texture (the mesh then needs a `uv` attribute). */
export function kinegraphMaterial(m: KgMaterial, shared: SharedUniforms, vertexColors = false,
  map: THREE.Texture | null = null, translucent = false): THREE.ShaderMaterial {
  const defines: Record<string, string> = {};
  if (m.flat) defines.KG_FLAT = "";
  if (vertexColors) defines.KG_VERTEX_COLOR = "";
  if (map) defines.KG_MAP = "";
  const material = new THREE.ShaderMaterial({
    name: "kinegraph",
    defines,
    vertexColors,
    uniforms: {
      ...shared,
      kgColor: { value: new THREE.Vector3(...m.color) },
      kgMaterial: { value: new THREE.Vector4(m.ambient, m.diffuse, m.specular, m.shininess) },
      kgEmissive: { value: new THREE.Vector3(...m.emissive) },
      kgOpacity: { value: m.opacity },
      kgSpecCutoff: { value: specularCutoff(m.shininess) },
      ...(map ? { kgMap: { value: map } } : {}),
    },
    vertexShader: VERTEX,
    fragmentShader: FRAGMENT,
    side: THREE.DoubleSide,
    // a texture with translucent texels blends (the glb says so: alphaMode BLEND)
    transparent: m.opacity < 1 || (!!map && translucent),
    depthWrite: m.opacity >= 1 && !(map && translucent),
  });
  material.userData.kinegraph = { ...m };
  return material;
}

/** Whether a three material is one of ours. */
export function isKinegraphMaterial(m: THREE.Material | THREE.Material[]): boolean {
  const list = Array.isArray(m) ? m : [m];
  return list.some((x) => x instanceof THREE.ShaderMaterial && x.name === "kinegraph");
}

/** The viewport's material factory: a kinegraph material for each glb material. */
export function materialFactory(shared: SharedUniforms) {
  return (source: THREE.Material, mesh: THREE.Mesh): THREE.Material => {
    const extras = (source.userData as { kinegraph?: unknown }).kinegraph;
    const m = materialOfExtras(extras);
    const geometry = mesh.geometry as THREE.BufferGeometry | undefined;
    const colored = !!geometry?.getAttribute?.("color");
    const sourceMap = (source as THREE.MeshStandardMaterial).map ?? null;
    const map = sourceMap && geometry?.getAttribute?.("uv") ? rawTexels(sourceMap) : null;
    return kinegraphMaterial(m, shared, colored, map, source.transparent);
  };
}

const raw = new WeakMap<THREE.Texture, THREE.Texture>();

/** The glb's texture sampled without sRGB decoding (the shader works in display values,
 * as kinegraph does): a copy sharing the image, made once per texture. */
export function rawTexels(map: THREE.Texture): THREE.Texture {
  let copy = raw.get(map);
  if (!copy) {
    copy = map.clone();
    copy.colorSpace = THREE.NoColorSpace;
    copy.needsUpdate = true;
    raw.set(map, copy);
  }
  return copy;
}
