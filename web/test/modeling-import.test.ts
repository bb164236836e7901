import { describe, expect, it } from "vitest";
import { importProblem, nodeName } from "../src/modeling/importer";

describe("import checks", () => {
  it("names files it cannot take", () => {
    expect(importProblem("cup.OBJ", 10)).toBeNull();
    expect(importProblem("cup.fbx", 10)).toMatch(/cup\.fbx: not a mesh file; import \.obj/);
    expect(importProblem("big.stl", 40 * 1048576)).toMatch(/40\.0 MiB; at most 32 MiB/);
    expect(nodeName("C:\\models\\teapot.glb")).toBe("teapot");
    expect(nodeName(".obj")).toBe("Imported");
  });
});
