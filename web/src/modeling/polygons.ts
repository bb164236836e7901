/**
 * Typed polygons (pure): a vertex table (x, y, z in scene units) and a face table
 * (3 or 4 vertex indices counted from 0, and an RGB colour 0–1 per face), their
 * validation naming the bad row, tab-separated text pasted from a spreadsheet, and
 * the document's `polyhedron` recipe.
 */

export type Vec3 = [number, number, number];
export type RGB = [number, number, number];
export interface PolygonFace {
  vertices: number[];
  color: RGB;
}

/** One problem: which table, which row (from 0) and what is wrong. */
export interface PolygonIssue {
  table: "vertices" | "faces";
  row: number;
  message: string;
}

export class PolygonError extends Error {
  constructor(message: string) {
    super(message);
    this.name = "PolygonError";
  }
}

/** A quad counts as planar when its fourth corner is off the plane of the other
 * three by at most this fraction of the quad's size (its longest diagonal). */
export const PLANAR_TOLERANCE = 1e-3;
export const MAX_VERTICES = 100_000;

/** Every problem of the tables, vertices first; empty when they make a polyhedron. */
export function polygonIssues(
  vertices: readonly Vec3[],
  faces: readonly PolygonFace[],
  tolerance = PLANAR_TOLERANCE,
): PolygonIssue[] {
  const issues: PolygonIssue[] = [];
  if (vertices.length < 3) {
    issues.push({ table: "vertices", row: -1, message: `${vertices.length} vertices: a polyhedron needs at least 3` });
  }
  if (vertices.length > MAX_VERTICES) {
    issues.push({ table: "vertices", row: -1, message: `${vertices.length} vertices: at most ${MAX_VERTICES} are allowed` });
  }
  const first = new Map<string, number>();
  vertices.forEach((v, i) => {
    if (!Array.isArray(v) || v.length !== 3 || !v.every(Number.isFinite)) {
      issues.push({ table: "vertices", row: i, message: `vertex ${i}: expected three numbers x, y, z` });
      return;
    }
    // a second row at the same place splits the surface there: faces share one vertex
    const key = v.join(",");
    const earlier = first.get(key);
    if (earlier !== undefined) {
      issues.push({ table: "vertices", row: i, message: `vertex ${i} repeats vertex ${earlier} (${v.join(", ")}); let the faces share vertex ${earlier}` });
    } else {
      first.set(key, i);
    }
  });
  if (faces.length === 0) issues.push({ table: "faces", row: -1, message: "no faces: add at least one face" });
  faces.forEach((f, k) => {
    const issue = faceIssue(vertices, f, k, tolerance);
    if (issue) issues.push({ table: "faces", row: k, message: issue });
  });
  return issues;
}

function faceIssue(vertices: readonly Vec3[], f: PolygonFace, k: number, tolerance: number): string | null {
  const ids = f.vertices;
  if (ids.length < 3) return `face ${k}: ${ids.length} vertices; a face needs 3 or 4`;
  if (ids.length > 4) return `face ${k}: ${ids.length} vertices; a face has 3 or 4 (split it)`;
  for (const i of ids) {
    if (!Number.isInteger(i) || i < 0 || i >= vertices.length) {
      return `face ${k}: vertex index ${i} is out of range; the vertices are 0–${vertices.length - 1}`;
    }
  }
  const seen = new Set<number>();
  for (const i of ids) {
    if (seen.has(i)) return `face ${k}: vertex ${i} is repeated; each corner must be a different vertex`;
    seen.add(i);
  }
  if (!Array.isArray(f.color) || f.color.length !== 3 || !f.color.every((c) => Number.isFinite(c) && c >= 0 && c <= 1)) {
    return `face ${k}: the colour must be three numbers from 0 to 1`;
  }
  const p = ids.map((i) => vertices[i]);
  if (!p.every((v) => Array.isArray(v) && v.length === 3 && v.every(Number.isFinite))) return null; // told above
  const n = cross(sub(p[1], p[0]), sub(p[2], p[0]));
  const area = Math.hypot(...n);
  const size = Math.max(...p.map((a) => Math.max(...p.map((b) => Math.hypot(...sub(a, b))))));
  if (area <= 1e-12 * size * size) return `face ${k}: its first three vertices are on one line (the face has no area)`;
  if (ids.length === 4) {
    const off = Math.abs(dot(n, sub(p[3], p[0]))) / area;
    if (off > tolerance * size) {
      return `face ${k}: the quad is not planar (vertex ${ids[3]} is ${off.toPrecision(3)} off the plane of the others); split it into two triangles`;
    }
  }
  return null;
}

/** Throws a PolygonError with the first issue's message; passes otherwise. */
export function validatePolygons(vertices: readonly Vec3[], faces: readonly PolygonFace[], tolerance = PLANAR_TOLERANCE) {
  const issues = polygonIssues(vertices, faces, tolerance);
  if (issues.length) throw new PolygonError(issues[0].message);
}

/** The document's `polyhedron` recipe (validated). */
export function polyhedronRecipe(vertices: readonly Vec3[], faces: readonly PolygonFace[]) {
  validatePolygons(vertices, faces);
  return {
    type: "polyhedron" as const,
    vertices: vertices.map((v) => [v[0], v[1], v[2]]),
    faces: faces.map((f) => ({ vertices: [...f.vertices], color: [f.color[0], f.color[1], f.color[2]] })),
  };
}

/** The tables of a document recipe, or null when it is not a polyhedron. */
export function polygonsOfRecipe(recipe: unknown): { vertices: Vec3[]; faces: PolygonFace[] } | null {
  if (!recipe || typeof recipe !== "object") return null;
  const r = recipe as { type?: unknown; vertices?: unknown; faces?: unknown };
  if (r.type !== "polyhedron" || !Array.isArray(r.vertices) || !Array.isArray(r.faces)) return null;
  const vertices = r.vertices.map((v) => (Array.isArray(v) ? [Number(v[0]), Number(v[1]), Number(v[2])] : [NaN, NaN, NaN]) as Vec3);
  const faces = r.faces.map((f): PolygonFace => {
    if (Array.isArray(f)) return { vertices: f.map(Number), color: [0.8, 0.8, 0.8] };
    const o = (f ?? {}) as { vertices?: unknown; color?: unknown };
    const color = Array.isArray(o.color) ? (o.color.map(Number) as RGB) : ([0.8, 0.8, 0.8] as RGB);
    return { vertices: Array.isArray(o.vertices) ? o.vertices.map(Number) : [], color };
  });
  return { vertices, faces };
}

/** Cells of pasted text: rows split on newlines, cells on tabs (spreadsheets),
 * or on commas/semicolons/spaces when a row has no tab; blank rows dropped. */
export function splitRows(text: string): string[][] {
  return text
    .split(/\r?\n/)
    .map((line) => line.trim())
    .filter((line) => line.length > 0)
    .map((line) => (line.includes("\t") ? line.split("\t") : line.split(/[,;\s]+/)).map((c) => c.trim()).filter((c) => c !== ""));
}

function cellNumber(cell: string, what: string): number {
  const v = Number(cell.replace(",", "."));
  if (cell === "" || !Number.isFinite(v)) throw new PolygonError(`${what}: ${JSON.stringify(cell)} is not a number`);
  return v;
}

/** Pasted vertex rows `x y z`; a first row of words (a header) is skipped. */
export function parseVertices(text: string): Vec3[] {
  const rows = dropHeader(splitRows(text));
  return rows.map((cells, i) => {
    if (cells.length !== 3) throw new PolygonError(`vertex row ${i}: ${cells.length} cells; expected x, y, z`);
    return cells.map((c, j) => cellNumber(c, `vertex row ${i}, column ${"xyz"[j]}`)) as Vec3;
  });
}

/** A colour cell: `#rrggbb`. */
export function parseHexColor(cell: string): RGB | null {
  const m = /^#?([0-9a-f]{2})([0-9a-f]{2})([0-9a-f]{2})$/i.exec(cell.trim());
  return m ? [parseInt(m[1], 16) / 255, parseInt(m[2], 16) / 255, parseInt(m[3], 16) / 255] : null;
}

export function hexColor(c: RGB): string {
  return "#" + c.map((v) => Math.round(Math.min(1, Math.max(0, v)) * 255).toString(16).padStart(2, "0")).join("");
}

/** Pasted face rows: 3 or 4 indices, then optionally a colour as `#rrggbb` or as
 * three numbers 0–1 (so 3 + 3 or 4 + 3 cells); a header row is skipped. Faces
 * without a colour get `fallback`. */
export function parseFaces(text: string, fallback: RGB = [0.8, 0.8, 0.8]): PolygonFace[] {
  const rows = dropHeader(splitRows(text));
  return rows.map((cells, k) => {
    let color: RGB = [fallback[0], fallback[1], fallback[2]];
    let ids = cells;
    const hex = cells.length ? parseHexColor(cells[cells.length - 1]) : null;
    if (hex && cells[cells.length - 1].includes("#")) {
      color = hex;
      ids = cells.slice(0, -1);
    } else if (cells.length === 6 || cells.length === 7) {
      color = cells.slice(-3).map((c, j) => cellNumber(c, `face row ${k}, colour ${"rgb"[j]}`)) as RGB;
      ids = cells.slice(0, -3);
    }
    return { vertices: ids.map((c, j) => cellNumber(c, `face row ${k}, vertex ${j + 1}`)), color };
  });
}

/** Tab-separated text of the tables (for copying back into a spreadsheet). */
export function formatVertices(vertices: readonly Vec3[]): string {
  return vertices.map((v) => v.join("\t")).join("\n");
}

export function formatFaces(faces: readonly PolygonFace[]): string {
  return faces.map((f) => [...f.vertices, hexColor(f.color)].join("\t")).join("\n");
}

function dropHeader(rows: string[][]): string[][] {
  if (rows.length && rows[0].some((c) => /[a-df-z]/i.test(c) && !c.startsWith("#"))) return rows.slice(1);
  return rows;
}

function sub(a: Vec3, b: Vec3): Vec3 {
  return [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
}
function cross(a: Vec3, b: Vec3): Vec3 {
  return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
}
function dot(a: Vec3, b: Vec3): number {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
