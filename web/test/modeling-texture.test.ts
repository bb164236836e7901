import * as THREE from "three";
import { describe, expect, it } from "vitest";
import { materialFactory, rawTexels, sharedUniforms } from "../src/modeling/shading";
import { isTextureFile, pictureAssets, textureOf, withTexture } from "../src/modeling/texture";

describe("texture section helpers", () => {
  it("accepts PNG and JPEG pictures only", () => {
    expect(["a.png", "B.JPG", "c.jpeg"].every(isTextureFile)).toBe(true);
    expect(["clip.mp4", "box.obj", "png", "x.gif"].some(isTextureFile)).toBe(false);
    expect(pictureAssets([{ asset: "a", name: "a.png", kind: "image" }, { asset: "b", name: "b.mp4", kind: "video" },
      { asset: "c", name: "c.stl", kind: "mesh" }]).map((a) => a.asset)).toEqual(["a"]);
  });
  it("fills defaults and ignores broken fields", () => {
    expect(textureOf(null)).toBeNull();
    expect(textureOf({ texture: { asset: "h" } })).toEqual({ asset: "h", wrap: "repeat", filter: "mipmap", scale: [1, 1] });
    expect(textureOf({ texture: { asset: "h", wrap: "bad" as never, scale: [2, NaN] } })?.wrap).toBe("repeat");
  });
  it("the first texture whitens the colour, later edits keep the other fields", () => {
    const first = withTexture({ color: [0.1, 0.2, 0.3], specular: 0.6 }, { asset: "h" });
    expect(first).toEqual({ color: [1, 1, 1], specular: 0.6, texture: { asset: "h", wrap: "repeat", filter: "mipmap", scale: [1, 1] } });
    const tinted = { ...first, color: [0.5, 0.5, 0.5] as [number, number, number] };
    const second = withTexture(tinted, { wrap: "clamp", scale: [4, 2] });
    expect(second?.color).toEqual([0.5, 0.5, 0.5]);
    expect(second?.texture).toEqual({ asset: "h", wrap: "clamp", filter: "mipmap", scale: [4, 2] });
    expect(withTexture(second, null)).toEqual({ color: [0.5, 0.5, 0.5], specular: 0.6 });
    expect(withTexture({ texture: { asset: "h" } }, null)).toBeNull();
    expect(withTexture(null, { wrap: "clamp" })).toBeNull(); // no picture: nothing to set
  });
});

describe("the viewport's kinegraph material keeps the glb's texture", () => {
  it("samples the texture's stored values where the mesh has uvs", () => {
    const map = new THREE.Texture();
    map.colorSpace = THREE.SRGBColorSpace;
    map.wrapS = THREE.ClampToEdgeWrapping;
    const source = new THREE.MeshStandardMaterial({ map });
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute("position", new THREE.Float32BufferAttribute([0, 0, 0, 1, 0, 0, 0, 1, 0], 3));
    const factory = materialFactory(sharedUniforms());
    const plain = factory(source, new THREE.Mesh(geometry)) as THREE.ShaderMaterial;
    expect(plain.defines.KG_MAP).toBeUndefined(); // no uvs: untextured
    geometry.setAttribute("uv", new THREE.Float32BufferAttribute([0, 0, 1, 0, 0, 1], 2));
    const textured = factory(source, new THREE.Mesh(geometry)) as THREE.ShaderMaterial;
    expect(textured.defines.KG_MAP).toBe("");
    const used = textured.uniforms.kgMap.value as THREE.Texture;
    expect(used).toBe(rawTexels(map));
    expect(used.colorSpace).toBe(THREE.NoColorSpace);
    expect(used.wrapS).toBe(THREE.ClampToEdgeWrapping);
    expect(used.source).toBe(map.source);
    expect(map.colorSpace).toBe(THREE.SRGBColorSpace); // the glb's own texture is left as it is
  });
});
