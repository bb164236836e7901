import { describe, expect, it } from "vitest";
import { isMatteFile, matteAssets, matteLabel } from "../src/animate/matte";

describe("matte chooser", () => {
  it("accepts pictures and videos by extension", () => {
    expect(["sky.png", "SKY.JPG", "a.jpeg", "clip.mp4", "c.webm", "c.MOV"].every(isMatteFile)).toBe(true);
    expect(["box.stl", "x.gif", "png", ".png", "a.png.txt"].some(isMatteFile)).toBe(false);
  });
  it("lists only the project's pictures and videos, named with kind and size", () => {
    const assets = [{ asset: "a", name: "box.stl", kind: "mesh" }, { asset: "b", name: "sky.png", kind: "image", width: 64, height: 48 },
      { asset: "c", name: "clip.mp4", kind: "video" }, { asset: "d", name: "old.obj" }];
    expect(matteAssets(assets).map((a) => a.asset)).toEqual(["b", "c"]);
    expect(matteLabel(assets[1]!)).toBe("sky.png (picture, 64×48)");
    expect(matteLabel(assets[2]!)).toBe("clip.mp4 (video)");
  });
});
