import { describe, expect, it } from "vitest";
import {
  PolygonError, formatFaces, hexColor, parseFaces, parseHexColor, parseVertices, polygonIssues,
  polygonsOfRecipe, polyhedronRecipe, splitRows, type PolygonFace, type Vec3,
} from "../src/modeling/polygons";

const tetra: Vec3[] = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]];
const red: [number, number, number] = [1, 0, 0];
const faces: PolygonFace[] = [
  { vertices: [0, 2, 1], color: red },
  { vertices: [0, 1, 3], color: [0, 1, 0] },
  { vertices: [1, 2, 3], color: [0, 0, 1] },
  { vertices: [0, 3, 2], color: [1, 1, 0] },
];

describe("polygon validation", () => {
  it("accepts a tetrahedron", () => {
    expect(polygonIssues(tetra, faces)).toEqual([]);
  });

  it("names the row: index out of range, repeated vertex, too few, collinear", () => {
    const bad = faces.map((f) => ({ ...f }));
    bad[2] = { vertices: [1, 2, 7], color: red };
    let issues = polygonIssues(tetra, bad);
    expect(issues).toHaveLength(1);
    expect(issues[0]).toMatchObject({ table: "faces", row: 2 });
    expect(issues[0].message).toMatch(/face 2: vertex index 7 is out of range; the vertices are 0–3/);
    bad[2] = { vertices: [1, 1, 3], color: red };
    expect(polygonIssues(tetra, bad)[0].message).toMatch(/face 2: vertex 1 is repeated/);
    bad[2] = { vertices: [1, 2], color: red };
    expect(polygonIssues(tetra, bad)[0].message).toMatch(/face 2: 2 vertices/);
    issues = polygonIssues([[0, 0, 0], [1, 0, 0], [2, 0, 0]], [{ vertices: [0, 1, 2], color: red }]);
    expect(issues[0].message).toMatch(/one line/);
    expect(polygonIssues([[0, 0, NaN], [1, 0, 0], [0, 1, 0]], [{ vertices: [0, 1, 2], color: red }])[0])
      .toMatchObject({ table: "vertices", row: 0 });
  });

  it("names a vertex row that repeats an earlier one", () => {
    const issues = polygonIssues([...tetra, [1, 0, 0]], faces);
    expect(issues).toEqual([{ table: "vertices", row: 4, message: expect.stringMatching(/vertex 4 repeats vertex 1/) }]);
  });

  it("checks quads for planarity with a tolerance", () => {
    const square: Vec3[] = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0.0001]];
    const quad = [{ vertices: [0, 1, 2, 3], color: red }];
    expect(polygonIssues(square, quad)).toEqual([]);
    square[3] = [0, 1, 0.2];
    const issues = polygonIssues(square, quad);
    expect(issues[0]).toMatchObject({ table: "faces", row: 0 });
    expect(issues[0].message).toMatch(/not planar/);
    expect(polygonIssues(square, quad, 0.5)).toEqual([]);
  });

  it("builds the polyhedron recipe and reads it back", () => {
    const r = polyhedronRecipe(tetra, faces);
    expect(r.type).toBe("polyhedron");
    expect(r.faces[3]).toEqual({ vertices: [0, 3, 2], color: [1, 1, 0] });
    expect(polygonsOfRecipe(r)).toEqual({ vertices: tetra, faces });
    expect(() => polyhedronRecipe(tetra, [{ vertices: [0, 1, 9], color: red }])).toThrow(PolygonError);
  });
});

describe("pasting from a spreadsheet", () => {
  it("splits tab-separated rows and skips a header", () => {
    expect(splitRows("1\t2\t3\n\n4\t5\t6\r\n")).toEqual([["1", "2", "3"], ["4", "5", "6"]]);
    expect(parseVertices("x\ty\tz\n0\t0\t0\n1\t0,5\t2e-1")).toEqual([[0, 0, 0], [1, 0.5, 0.2]]);
    expect(() => parseVertices("0\t0")).toThrow(/vertex row 0: 2 cells/);
    expect(() => parseVertices("0\t0\t0\n0\tq\t1")).toThrow(/vertex row 1, column y/);
  });

  it("reads faces with hex or numeric colours", () => {
    const f = parseFaces("0\t1\t2\t#ff0000\n0\t1\t2\t3\t0\t1\t0\n1\t2\t3");
    expect(f[0]).toEqual({ vertices: [0, 1, 2], color: [1, 0, 0] });
    expect(f[1]).toEqual({ vertices: [0, 1, 2, 3], color: [0, 1, 0] });
    expect(f[2].vertices).toEqual([1, 2, 3]);
    expect(parseHexColor("#00ff80")?.[2]).toBeCloseTo(128 / 255);
    expect(hexColor([1, 0.5, 0])).toBe("#ff8000");
    expect(parseFaces(formatFaces(faces))).toEqual(faces.map((x) => ({ ...x, color: x.color.map((c) => Math.round(c * 255) / 255) })));
  });
});
