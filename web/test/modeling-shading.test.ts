import * as THREE from "three";
import { describe, expect, it } from "vitest";
import { parseBackground } from "../src/modeling/background";
import {
  DEFAULT_MATERIAL, MAX_LIGHTS, kinegraphMaterial, lightOfDict, lightsOfScene, materialOfExtras, packLights,
  setLights, sharedUniforms, specularCutoff,
} from "../src/modeling/shading";

describe("kinegraph materials from glTF extras", () => {
  it("fills kinegraph's defaults and keeps given fields", () => {
    expect(materialOfExtras(undefined)).toEqual(DEFAULT_MATERIAL);
    const m = materialOfExtras({ color: [0.35, 0.35, 0.4], specular: 0.5, flat: true, opacity: "x" });
    expect(m.color).toEqual([0.35, 0.35, 0.4]);
    expect(m.specular).toBe(0.5);
    expect(m.flat).toBe(true);
    expect(m.opacity).toBe(1);
    const shader = kinegraphMaterial({ ...m, opacity: 0.5 }, sharedUniforms());
    expect(shader.transparent).toBe(true);
    expect(shader.defines.KG_FLAT).toBe("");
    expect(shader.side).toBe(THREE.DoubleSide);
    expect(specularCutoff(32)).toBeCloseTo(Math.exp(Math.log(1e-7) / 32));
  });
});

describe("lights", () => {
  it("packs lights as kinegraph's GL backend does (16 floats each)", () => {
    const spot = lightOfDict({ type: "SpotLight", position: [0, 0, 5], direction: [0, 0, -2], angle: Math.PI / 6,
      blend: 0.15, color: [1, 0.5, 0], intensity: 2, attenuation: [1, 0.1, 0.01] });
    expect(spot).not.toBeNull();
    const packed = packLights([spot!]);
    expect(packed).toHaveLength(4 * MAX_LIGHTS);
    const row = packed.slice(0, 4).flatMap((v) => v.toArray());
    expect(row.slice(0, 4)).toEqual([3, 2, 1, 0]);
    expect(row.slice(4, 10)).toEqual([0, 0, 5, 0, 0, -1]);
    expect(row.slice(10, 13)).toEqual([1, 0.1, 0.01]);
    expect(row[13]).toBeCloseTo(Math.cos(Math.PI / 6));
    expect(row[14]).toBeCloseTo(Math.cos((Math.PI / 6) * 0.85));
    expect(lightOfDict({ type: "AreaLight" })).toBeNull();
  });

  it("reads a glb's light extras through its Z-up node, with kinegraph's defaults when none", () => {
    const root = new THREE.Group();
    const zUp = new THREE.Group();
    zUp.userData.kinegraph = { role: "z_up" };
    zUp.quaternion.setFromAxisAngle(new THREE.Vector3(1, 0, 0), -Math.PI / 2); // Z up → Y up
    root.add(zUp);
    expect(lightsOfScene(root).map((l) => l.kind)).toEqual([0, 1, 1]);
    const sun = new THREE.Object3D();
    sun.userData.kinegraph = { role: "light", light: { type: "DirectionalLight", direction: [0, 0, -1], intensity: 1 } };
    zUp.add(sun);
    root.userData.kinegraph = { ambient: [{ color: [1, 1, 1], intensity: 0.2 }] };
    const lights = lightsOfScene(root);
    expect(lights.map((l) => l.kind)).toEqual([0, 1]);
    expect(lights[1].direction[1]).toBeCloseTo(-1); // kinegraph's down is three's −y here
    const shared = sharedUniforms();
    setLights(shared, lights);
    expect(shared.kgLightCount.value).toBe(2);
  });

  it("parses meta.background", () => {
    expect(parseBackground([0.5, 0.5, 0.5])).toEqual([[0.5, 0.5, 0.5], [0.5, 0.5, 0.5]]);
    expect(parseBackground([[0.75, 0.85, 0.95], [1, 1, 1]])).toEqual([[0.75, 0.85, 0.95], [1, 1, 1]]);
    expect(parseBackground("blue")).toEqual([[1, 1, 1], [1, 1, 1]]);
  });
});
