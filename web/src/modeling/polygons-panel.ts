/**
 * The typed polygons panel (Add → Polygons): a vertex table (x, y, z) and a face
 * table (3 or 4 vertex indices counted from 0, a colour each). Every edit is
 * validated; a bad row is marked (aria-invalid), its message is shown and the
 * face is outlined in red in the viewport's preview. Pasting tab-separated text
 * (from a spreadsheet) into a table replaces its rows. "Create" adds a mesh node
 * with a `polyhedron` recipe.
 */
import * as THREE from "three";
import type { Studio } from "../studio";
import { addNode, readNode, setFields } from "../doc/nodes";
import {
  PolygonError, hexColor, parseFaces, parseHexColor, parseVertices, polygonIssues, polygonsOfRecipe,
  polyhedronRecipe, type PolygonFace, type Vec3,
} from "./polygons";
import { DEFAULT_MATERIAL, kinegraphMaterial, type SharedUniforms } from "./shading";
import { zUpNode } from "./lathe";
import { button, element, field } from "./dom";

const PALETTE: [number, number, number][] = [[0.9, 0.3, 0.25], [0.3, 0.7, 0.35], [0.25, 0.45, 0.9], [0.95, 0.8, 0.2],
  [0.7, 0.35, 0.85], [0.2, 0.75, 0.8]];

/** A starting shape: a tetrahedron. */
function tetrahedron(): { vertices: Vec3[]; faces: PolygonFace[] } {
  return {
    vertices: [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
    faces: [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]].map((v, i) => ({ vertices: v, color: PALETTE[i] })),
  };
}

export interface PolygonsPanel {
  open(nodeId?: string): void;
}

export function installPolygons(studio: Studio, shared: SharedUniforms): PolygonsPanel {
  let vertices: Vec3[] = [];
  let faces: PolygonFace[] = [];
  let editing: string | null = null;
  let vertexBody: HTMLTableSectionElement;
  let faceBody: HTMLTableSectionElement;
  let errors: HTMLElement;
  let createButton: HTMLButtonElement;
  let mounted = false;
  const preview = new THREE.Group();
  preview.name = "polygons preview";
  studio.viewport.overlay.add(preview);

  function mount(el: HTMLElement) {
    mounted = true;
    el.classList.add("kg-polygons");
    const vTable = table("Vertices", ["#", "x", "y", "z", ""]);
    vertexBody = vTable.tBodies[0];
    const fTable = table("Faces", ["#", "vertices", "colour", ""]);
    faceBody = fTable.tBodies[0];
    errors = element("div", "", "kg-polygons-errors");
    errors.setAttribute("role", "alert");
    errors.setAttribute("aria-label", "Polygon errors");
    createButton = button("Create", () => create());
    const addVertex = button("Add vertex", () => { vertices = [...vertices, [0, 0, 0]]; render(); });
    const addFace = button("Add face", () => {
      faces = [...faces, { vertices: [0, 1, 2], color: PALETTE[faces.length % PALETTE.length] }];
      render();
    });
    const hint = element("p", "Paste rows from a spreadsheet into a table (tab-separated) to replace it. " +
      "Faces list 3 or 4 vertex numbers, then optionally a colour (#rrggbb).", "kg-hint");
    const vGroup = group("Vertex table", vTable, addVertex);
    const fGroup = group("Face table", fTable, addFace);
    vGroup.addEventListener("paste", (e) => paste(e, "vertices"));
    fGroup.addEventListener("paste", (e) => paste(e, "faces"));
    el.append(hint, vGroup, fGroup, errors, createButton);
    render();
  }

  function group(name: string, tableEl: HTMLTableElement, add: HTMLButtonElement): HTMLElement {
    const g = element("section");
    g.setAttribute("role", "group");
    g.setAttribute("aria-label", name);
    g.append(tableEl, add);
    return g;
  }

  function table(caption: string, heads: string[]): HTMLTableElement {
    const t = element("table");
    t.setAttribute("aria-label", caption);
    t.createCaption().textContent = caption;
    const row = t.createTHead().insertRow();
    for (const h of heads) row.append(element("th", h));
    t.createTBody();
    return t;
  }

  function paste(e: ClipboardEvent, which: "vertices" | "faces") {
    const text = e.clipboardData?.getData("text/plain") ?? "";
    if (!text.includes("\t") && !text.includes("\n")) return; // a single value: the input takes it
    e.preventDefault();
    try {
      if (which === "vertices") vertices = parseVertices(text);
      else faces = parseFaces(text).map((f, i) => (f.color ? f : { ...f, color: PALETTE[i % PALETTE.length] }));
      render();
    } catch (err) {
      errors.textContent = err instanceof PolygonError ? err.message : String(err);
    }
  }

  function numberCell(value: number, name: string, set: (v: number) => void): HTMLTableCellElement {
    const td = element("td");
    const input = field("number", { step: "any", "aria-label": name });
    input.value = String(value);
    input.addEventListener("change", () => { set(input.value === "" ? NaN : Number(input.value)); validate(); });
    td.append(input);
    return td;
  }

  /** Rebuilds both tables from the model, then validates. */
  function render() {
    if (!mounted) return;
    vertexBody.replaceChildren();
    vertices.forEach((v, i) => {
      const tr = vertexBody.insertRow();
      tr.dataset.row = String(i);
      tr.append(element("td", String(i)));
      ["x", "y", "z"].forEach((axis, j) => tr.append(numberCell(v[j], `vertex ${i} ${axis}`, (x) => { vertices[i][j] = x; })));
      const td = element("td");
      td.append(button("Remove", () => { vertices = vertices.filter((_, k) => k !== i); render(); }, `remove vertex ${i}`));
      td.lastElementChild?.setAttribute("aria-label", `remove vertex ${i}`);
      tr.append(td);
    });
    faceBody.replaceChildren();
    faces.forEach((f, k) => {
      const tr = faceBody.insertRow();
      tr.dataset.row = String(k);
      tr.append(element("td", String(k)));
      const idx = field("text", { "aria-label": `face ${k} vertices`, size: "10" });
      idx.value = f.vertices.join(" ");
      idx.addEventListener("change", () => {
        const parts = idx.value.trim().split(/[\s,;]+/).filter((s) => s !== "");
        faces[k] = { ...faces[k], vertices: parts.map(Number) };
        validate();
      });
      const color = field("color", { "aria-label": `face ${k} colour` });
      color.value = hexColor(f.color);
      color.addEventListener("input", () => {
        const c = parseHexColor(color.value);
        if (c) faces[k] = { ...faces[k], color: c };
        validate();
      });
      const tdI = element("td");
      tdI.append(idx);
      const tdC = element("td");
      tdC.append(color);
      const tdR = element("td");
      const remove = button("Remove", () => { faces = faces.filter((_, j) => j !== k); render(); });
      remove.setAttribute("aria-label", `remove face ${k}`);
      tdR.append(remove);
      tr.append(tdI, tdC, tdR);
    });
    validate();
  }

  function validate() {
    const issues = polygonIssues(vertices, faces);
    for (const body of [vertexBody, faceBody]) {
      for (const tr of Array.from(body.rows)) {
        tr.removeAttribute("aria-invalid");
        tr.classList.remove("kg-invalid");
        tr.title = "";
        for (const input of Array.from(tr.querySelectorAll("input"))) input.removeAttribute("aria-invalid");
      }
    }
    errors.replaceChildren();
    for (const issue of issues) {
      const body = issue.table === "vertices" ? vertexBody : faceBody;
      const tr = issue.row >= 0 ? body.rows[issue.row] : undefined;
      if (tr) {
        tr.setAttribute("aria-invalid", "true");
        tr.classList.add("kg-invalid");
        tr.title = issue.message;
        for (const input of Array.from(tr.querySelectorAll("input"))) {
          input.setAttribute("aria-invalid", "true");
          input.setAttribute("aria-errormessage", "kg-polygon-error");
        }
      }
      errors.append(element("p", issue.message));
    }
    if (errors.firstElementChild) errors.firstElementChild.id = "kg-polygon-error";
    createButton.disabled = issues.length > 0;
    createButton.textContent = editing ? "Update" : "Create";
    updatePreview(issues.filter((i) => i.table === "faces").map((i) => i.row));
  }

  function clearPreview() {
    for (const child of [...preview.children]) {
      preview.remove(child);
      const m = child as THREE.Mesh;
      m.geometry?.dispose();
      (m.material as THREE.Material | undefined)?.dispose();
    }
  }

  /** The faces that are valid as a coloured solid, the bad ones as red outlines. */
  function updatePreview(bad: number[]) {
    clearPreview();
    const ok = (f: PolygonFace) => f.vertices.every((i) => Number.isInteger(i) && i >= 0 && i < vertices.length
      && vertices[i].every(Number.isFinite));
    const positions: number[] = [];
    const colors: number[] = [];
    faces.forEach((f, k) => {
      if (bad.includes(k) || !ok(f) || f.vertices.length < 3) return;
      for (let t = 1; t + 1 < f.vertices.length; t++) {
        for (const i of [f.vertices[0], f.vertices[t], f.vertices[t + 1]]) {
          positions.push(...vertices[i]);
          colors.push(...f.color);
        }
      }
    });
    // the node's frame once its mesh is loaded, else the scene's (kinegraph's world)
    const frame = (editing ? studio.viewport.nodeObject(editing) : undefined) ?? zUpNode(studio.viewport.scene);
    const place = (o: THREE.Object3D) => {
      if (frame) {
        frame.updateWorldMatrix(true, false);
        o.matrixAutoUpdate = false;
        o.matrix.copy(frame.matrixWorld);
      }
      preview.add(o);
    };
    if (positions.length) {
      const g = new THREE.BufferGeometry();
      g.setAttribute("position", new THREE.Float32BufferAttribute(positions, 3));
      g.setAttribute("color", new THREE.Float32BufferAttribute(colors, 3));
      g.computeVertexNormals();
      place(new THREE.Mesh(g, kinegraphMaterial({ ...DEFAULT_MATERIAL, flat: true }, shared, true)));
    }
    for (const k of bad) {
      const f = faces[k];
      if (!f || !ok(f) || f.vertices.length < 2) continue;
      const g = new THREE.BufferGeometry().setFromPoints(f.vertices.map((i) => new THREE.Vector3(...vertices[i])));
      const line = new THREE.LineLoop(g, new THREE.LineBasicMaterial({ color: 0xff0000, depthTest: false }));
      line.name = `bad face ${k}`;
      line.renderOrder = 10;
      place(line);
    }
    studio.viewport.requestRender();
  }

  function create() {
    let recipe;
    try {
      recipe = polyhedronRecipe(vertices, faces);
    } catch (e) {
      errors.textContent = e instanceof Error ? e.message : String(e);
      return;
    }
    if (editing && readNode(studio.doc, editing)) {
      setFields(studio.doc, editing, { recipe }, studio.origin);
      studio.notify(`Updated the polygons of ${readNode(studio.doc, editing)?.name ?? editing}`);
    } else {
      editing = addNode(studio.doc, { name: "Polygons", kind: "mesh", recipe }, studio.origin);
      studio.selection.set([editing]);
      studio.notify("Added a polyhedron; the server is building it");
    }
    const version = studio.sceneVersion.get();
    const off = studio.sceneVersion.subscribe((v) => {
      if (v !== version) { off(); clearPreview(); studio.viewport.requestRender(); }
    });
  }

  studio.panels.register("polygons", "Polygons", mount, "right");

  return {
    open(nodeId?: string) {
      const parsed = nodeId ? polygonsOfRecipe(readNode(studio.doc, nodeId)?.recipe) : null;
      editing = parsed ? nodeId ?? null : null;
      const start = parsed ?? tetrahedron();
      vertices = start.vertices;
      faces = start.faces;
      studio.panels.show("polygons");
      render();
    },
  };
}
