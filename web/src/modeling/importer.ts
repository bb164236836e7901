/**
 * Mesh import (File → Import mesh…, or a file dropped on the viewport): the file
 * (OBJ, STL, PLY, glb or glTF, at most 32 MiB) is uploaded to
 * `POST /api/projects/{id}/assets?name=FILE` with upload progress (XMLHttpRequest),
 * then a mesh node with the recipe `{"type": "mesh_asset", "asset": <sha256>}` is
 * added.
 */
import type { Studio } from "../studio";
import { addNode } from "../doc/nodes";
import { element } from "./dom";

export const MESH_EXTENSIONS = [".obj", ".stl", ".ply", ".glb", ".gltf"];
export const MAX_UPLOAD = 32 * 1024 * 1024;

/** The upload's answer (201). */
export interface AssetInfo {
  asset: string;
  name: string;
  format: string;
  vertices: number;
  faces: number;
}

/** Why a file cannot be imported, or null when it can. */
export function importProblem(name: string, size: number): string | null {
  const lower = name.toLowerCase();
  if (!MESH_EXTENSIONS.some((e) => lower.endsWith(e))) {
    return `${name}: not a mesh file; import ${MESH_EXTENSIONS.join(", ")}`;
  }
  if (size > MAX_UPLOAD) return `${name} is ${(size / 1048576).toFixed(1)} MiB; at most 32 MiB can be imported`;
  return null;
}

/** A node name from a file name: its stem. */
export function nodeName(fileName: string): string {
  const stem = fileName.replace(/^.*[\\/]/, "").replace(/\.[^.]+$/, "");
  return (stem || "Imported").slice(0, 200);
}

function token(): string | null {
  return new URLSearchParams(location.search).get("token");
}

/** Uploads with progress (0–1) reports; resolves with the server's answer. */
export function upload(projectId: string, file: File, progress: (fraction: number) => void): Promise<AssetInfo> {
  return new Promise((resolve, reject) => {
    const xhr = new XMLHttpRequest();
    const q = new URLSearchParams({ name: file.name });
    const t = token();
    if (t) q.set("token", t);
    xhr.open("POST", `/api/projects/${encodeURIComponent(projectId)}/assets?${q}`);
    if (t) xhr.setRequestHeader("X-Kinegraph-Token", t);
    xhr.setRequestHeader("Content-Type", "application/octet-stream");
    xhr.upload.onprogress = (e) => { if (e.lengthComputable) progress(e.loaded / e.total); };
    xhr.onload = () => {
      let body: unknown = null;
      try { body = JSON.parse(xhr.responseText); } catch { /* not JSON: told below */ }
      if (xhr.status === 201 && body && typeof (body as AssetInfo).asset === "string") {
        progress(1);
        resolve(body as AssetInfo);
      } else {
        const error = body && typeof (body as { error?: unknown }).error === "string" ? (body as { error: string }).error
          : `the server answered ${xhr.status}`;
        reject(new Error(`${file.name}: ${error}`));
      }
    };
    xhr.onerror = () => reject(new Error(`${file.name}: the upload failed (no connection to the server)`));
    xhr.send(file);
  });
}

export function installImport(studio: Studio): { choose(): void; importFile(file: File): Promise<void> } {
  const picker = document.createElement("input");
  picker.type = "file";
  picker.accept = MESH_EXTENSIONS.join(",");
  picker.hidden = true;
  picker.setAttribute("aria-label", "Mesh file to import");
  document.body.append(picker);
  picker.addEventListener("change", () => {
    const file = picker.files?.[0];
    picker.value = "";
    if (file) void importFile(file);
  });

  /** A small progress box over the page while a file uploads. */
  function progressBox(name: string) {
    const box = element("div", undefined, "kg-import-progress");
    box.setAttribute("role", "dialog");
    box.setAttribute("aria-label", `Importing ${name}`);
    Object.assign(box.style, { position: "fixed", right: "16px", bottom: "40px", background: "#fff",
      border: "1px solid #bbb", padding: "8px 12px", zIndex: "50", font: "13px sans-serif" });
    const label = element("div", `Uploading ${name}…`);
    const bar = element("progress");
    bar.max = 1;
    bar.value = 0;
    bar.setAttribute("aria-label", `Upload of ${name}`);
    box.append(label, bar);
    document.body.append(box);
    return { set: (f: number) => { bar.value = f; }, text: (t: string) => { label.textContent = t; }, close: () => box.remove() };
  }

  async function importFile(file: File) {
    const problem = importProblem(file.name, file.size);
    if (problem) {
      studio.notify(problem, "error");
      return;
    }
    const box = progressBox(file.name);
    try {
      const info = await upload(studio.projectId, file, box.set);
      box.text(`Building ${file.name}…`);
      const id = addNode(studio.doc, { name: nodeName(file.name), kind: "mesh",
        recipe: { type: "mesh_asset", asset: info.asset } }, studio.origin);
      studio.selection.set([id]);
      studio.notify(`Imported ${file.name}: ${info.vertices} vertices, ${info.faces} faces`);
    } catch (e) {
      studio.notify(e instanceof Error ? e.message : String(e), "error");
    } finally {
      box.close();
    }
  }

  // drag and drop onto the viewport
  const target = studio.viewport.renderer.domElement.parentElement ?? studio.viewport.renderer.domElement;
  target.addEventListener("dragover", (e) => {
    if (e.dataTransfer?.types.includes("Files")) {
      e.preventDefault();
      e.dataTransfer.dropEffect = "copy";
    }
  });
  target.addEventListener("drop", (e) => {
    const file = e.dataTransfer?.files?.[0];
    if (!file) return;
    e.preventDefault();
    void importFile(file);
  });

  return { choose: () => picker.click(), importFile };
}
