import { describe, expect, it } from "vitest";
import { describeSnapshot, parseSnapshots } from "../src/modeling/history";
import { importProblem, nodeName } from "../src/modeling/importer";

describe("history listing", () => {
  it("keeps well-formed snapshots, newest first, ids as text", () => {
    const snaps = parseSnapshots([
      { id: 1, time: 100, author: "Ada", updates: 3 },
      { id: "x" },
      { time: 5 },
      null,
      { id: 2, time: 200, author: null, updates: 1 },
    ]);
    expect(snaps.map((s) => s.id)).toEqual(["2", "1", "x"]);
    expect(snaps[0].author).toBeNull();
    expect(parseSnapshots({})).toEqual([]);
    expect(describeSnapshot(snaps[1], "en-GB")).toMatch(/by Ada \(3 updates\)$/);
    expect(describeSnapshot(snaps[0], "en-GB")).toMatch(/\(1 update\)$/);
  });
});

describe("import checks", () => {
  it("names files it cannot take", () => {
    expect(importProblem("cup.OBJ", 10)).toBeNull();
    expect(importProblem("cup.fbx", 10)).toMatch(/cup\.fbx: not a mesh file; import \.obj/);
    expect(importProblem("big.stl", 40 * 1048576)).toMatch(/40\.0 MiB; at most 32 MiB/);
    expect(nodeName("C:\\models\\teapot.glb")).toBe("teapot");
    expect(nodeName(".obj")).toBe("Imported");
  });
});
