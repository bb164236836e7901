import { describe, expect, it } from "vitest";
import * as Y from "yjs";
import {
  addNode, childrenOf, contains, deleteNodes, duplicateNodes, groupNodes, instancesOf, nodesMap, readNode,
  reparent, setFields, subtree, ungroup,
} from "../src/doc/nodes";
import { compose, eulerDegreesToQuat, quatToEulerDegrees } from "../src/doc/transform";
import { defaultRecipe } from "../src/doc/recipes";
import { isId, newId } from "../src/doc/ids";

const me = { user: "test" };

function scene() {
  const doc = new Y.Doc();
  const a = addNode(doc, { name: "A", kind: "mesh", recipe: defaultRecipe("cuboid") }, me);
  const b = addNode(doc, { name: "B", kind: "mesh", recipe: defaultRecipe("sphere") }, me);
  return { doc, a, b };
}

describe("ids", () => {
  it("are valid document ids and differ", () => {
    const ids = new Set(Array.from({ length: 100 }, () => newId("n")));
    expect(ids.size).toBe(100);
    for (const id of ids) expect(isId(id)).toBe(true);
  });
});

describe("nodes", () => {
  it("store fields in a Y.Map per node and read back with defaults", () => {
    const { doc, a } = scene();
    expect(nodesMap(doc).get(a)).toBeInstanceOf(Y.Map);
    const n = readNode(doc, a);
    expect(n?.recipe).toEqual({ type: "cuboid", size: [1, 1, 1], center: false });
    expect(n?.translation).toEqual([0, 0, 0]);
    expect(n?.rotation).toEqual([1, 0, 0, 0]);
    expect(n?.visible).toBe(true);
    setFields(doc, a, { translation: [1, 2, 3], visible: false }, me);
    expect(readNode(doc, a)?.translation).toEqual([1, 2, 3]);
    setFields(doc, a, { visible: null }, me);
    expect(nodesMap(doc).get(a)?.has("visible")).toBe(false);
  });

  it("ignore malformed fields (the server reports them), reading defaults", () => {
    const { doc, a } = scene();
    nodesMap(doc).get(a)?.set("translation", "up");
    nodesMap(doc).get(a)?.set("kind", 7);
    const n = readNode(doc, a);
    expect(n?.translation).toEqual([0, 0, 0]);
    expect(n?.kind).toBe("group");
  });

  it("group, reparent, refuse cycles, ungroup keeping world transforms", () => {
    const { doc, a, b } = scene();
    setFields(doc, a, { translation: [1, 0, 0] }, me);
    const g = groupNodes(doc, [a, b], me) as string;
    expect(childrenOf(doc, null).map((n) => n.id)).toEqual([g]);
    expect(childrenOf(doc, g).map((n) => n.id)).toEqual([a, b]);
    expect(reparent(doc, g, a, me)).toBe(false); // g contains a
    expect(reparent(doc, b, a, me)).toBe(true);
    expect(subtree(doc, g).sort()).toEqual([g, a, b].sort());
    setFields(doc, g, { translation: [0, 0, 5], rotation: eulerDegreesToQuat([0, 0, 90]) }, me);
    const kids = ungroup(doc, g, me, compose);
    expect(kids).toEqual([a]);
    expect(readNode(doc, g)).toBeUndefined();
    const t = readNode(doc, a)?.translation as number[];
    expect(t[0]).toBeCloseTo(0);
    expect(t[1]).toBeCloseTo(1);
    expect(t[2]).toBeCloseTo(5);
    expect(quatToEulerDegrees(readNode(doc, a)?.rotation as [number, number, number, number])[2]).toBeCloseTo(90);
    expect(readNode(doc, b)?.parent).toBe(a);
  });

  it("duplicate as a copy (new ids, whole subtree) or as an instance (a DAG)", () => {
    const { doc, a, b } = scene();
    reparent(doc, b, a, me);
    const [copy] = duplicateNodes(doc, [a], "copy", me);
    expect(copy).not.toBe(a);
    expect(readNode(doc, copy)?.name).toBe("A copy");
    expect(childrenOf(doc, copy)).toHaveLength(1);
    expect(childrenOf(doc, copy)[0].id).not.toBe(b);
    const [inst] = duplicateNodes(doc, [a], "instance", me);
    expect(readNode(doc, inst)).toMatchObject({ kind: "instance", instance_of: a });
    expect(instancesOf(doc, a)).toEqual([inst]);
    // an instance shows its target's subtree: putting it inside that subtree would loop
    expect(contains(doc, inst, b)).toBe(true);
    expect(reparent(doc, inst, b, me)).toBe(false);
    expect(reparent(doc, inst, copy, me)).toBe(true);
  });

  it("delete subtrees, instances of deleted nodes and the tracks on them", () => {
    const { doc, a, b } = scene();
    reparent(doc, b, a, me);
    const [inst] = duplicateNodes(doc, [b], "instance", me);
    reparent(doc, inst, null, me);
    const tracks = doc.getMap("tracks");
    tracks.set("t1", new Y.Map<unknown>([["target", b], ["property", "translation"]]));
    tracks.set("t2", new Y.Map<unknown>([["target", "other"], ["property", "translation"]]));
    deleteNodes(doc, [a], me);
    expect([...nodesMap(doc).keys()]).toEqual([]);
    expect([...tracks.keys()]).toEqual(["t2"]);
  });
});
