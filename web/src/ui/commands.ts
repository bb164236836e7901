/**
 * The workspace's commands in the File, Edit, Add, View and Help menus, and Blender's
 * keys: G/R/S gizmo modes, X or Delete deletes, ctrl-Z / ctrl-shift-Z undo and redo,
 * ctrl-D duplicates (alt-D as an instance), ctrl-G groups (ctrl-alt-G ungroups), F frames
 * the selection (Home: everything).
 */
import { apiJson } from "../api";
import { addNode, deleteNodes, duplicateNodes, groupNodes, ungroup } from "../doc/nodes";
import { defaultRecipe, PRIMITIVES } from "../doc/recipes";
import { compose } from "../doc/transform";
import type { Gizmo } from "../viewport/gizmo";
import type { Workspace } from "../workspace";
import { showInfo } from "./dialogs";
import type { Menubar } from "./menubar";
import { typing } from "./dom";

const EXPORTS = ["glb", "wrl", "iv", "obj", "stl"];

export function installCommands(ws: Workspace, menubar: Menubar, gizmo: Gizmo): void {
  const { studio, view } = ws;
  const { doc, origin } = studio;
  const sel = () => studio.selection.get();

  const download = (path: string) => {
    const a = document.createElement("a");
    a.href = path;
    a.download = "";
    document.body.append(a);
    a.click();
    a.remove();
  };

  const commands = {
    undo: () => studio.undo.undo(),
    redo: () => studio.undo.redo(),
    remove: () => { if (sel().length) { deleteNodes(doc, sel(), origin); studio.selection.set([]); } },
    duplicate: () => { if (sel().length) studio.selection.set(duplicateNodes(doc, sel(), "copy", origin)); },
    instance: () => { if (sel().length) studio.selection.set(duplicateNodes(doc, sel(), "instance", origin)); },
    group: () => {
      const id = groupNodes(doc, sel(), origin);
      if (id) studio.selection.set([id]);
    },
    ungroup: () => {
      const kids = sel().flatMap((id) => ungroup(doc, id, origin, compose));
      if (kids.length) studio.selection.set(kids);
    },
    frame: () => view.frame(sel()),
    frameAll: () => view.frame([]),
  };

  const m = menubar.add;
  m("File", "New project…", () => location.assign("/"));
  m("File", "Open project…", () => location.assign("/"));
  m("File", "Duplicate project", async () => {
    try {
      const { id } = await apiJson<{ id: string }>(`/api/projects/${studio.projectId}/duplicate`, "POST", {});
      location.assign(`/p/${id}`);
    } catch (err) {
      studio.notify((err as Error).message, "error");
    }
  });
  m("File", "Download project (.kgproj)", () => download(`/api/projects/${studio.projectId}/project.kgproj`));
  for (const ext of EXPORTS) m("File", `Export .${ext}`, () => download(`/api/projects/${studio.projectId}/export.${ext}`));

  m("Edit", "Undo", commands.undo, "Ctrl+Z");
  m("Edit", "Redo", commands.redo, "Ctrl+Shift+Z");
  m("Edit", "Delete", commands.remove, "X");
  m("Edit", "Duplicate", commands.duplicate, "Ctrl+D");
  m("Edit", "Duplicate as instance", commands.instance, "Alt+D");
  m("Edit", "Group", commands.group, "Ctrl+G");
  m("Edit", "Ungroup", commands.ungroup, "Ctrl+Alt+G");

  const add = (fields: Parameters<typeof addNode>[1]) => {
    const id = addNode(doc, fields, origin);
    studio.selection.set([id]);
  };
  for (const [type, name] of PRIMITIVES) m("Add", name, () => add({ name, kind: "mesh", recipe: defaultRecipe(type) }));
  m("Add", "Group (empty)", () => add({ name: "Group", kind: "group" }));
  m("Add", "Camera", () => add({ name: "Camera", kind: "camera", translation: [6, -8, 4], camera: { fov: 40, target: [0, 0, 0.5] } }));
  m("Add", "Light", () => add({ name: "Light", kind: "light", translation: [3, -4, 6], light: { type: "point", intensity: 1 } }));

  m("View", "Frame selected", commands.frame, "F");
  m("View", "Frame all", commands.frameAll, "Home");
  m("View", "Look through scene camera", () => {
    if (!view.lookThroughSceneCamera()) studio.notify("The scene has no camera: add one with Add › Camera", "error");
  }, "0");
  m("View", "Move tool", () => gizmo.setMode("translate"), "G");
  m("View", "Rotate tool", () => gizmo.setMode("rotate"), "R");
  m("View", "Scale tool", () => gizmo.setMode("scale"), "S");

  m("Help", "Keyboard shortcuts", () => showInfo("Keyboard shortcuts", [
    "G, R, S: move, rotate, scale the selected node with the gizmo",
    "X or Delete: delete · Ctrl+D: duplicate · Alt+D: duplicate as instance",
    "Ctrl+G: group · Ctrl+Alt+G: ungroup · F: frame selected · Home: frame all",
    "Ctrl+Z: undo · Ctrl+Shift+Z: redo (each user undoes only their own edits)",
    "Mouse: left-drag orbits, right-drag pans, wheel zooms; click selects, shift-click adds",
  ]));
  m("Help", "About kinegraph studio", () => showInfo("kinegraph studio", [
    "A collaborative 3D animation workshop: the document is shared through Yjs, and the server builds it with kinegraph.",
  ]));

  document.addEventListener("keydown", (e) => {
    if (typing(e.target) || document.querySelector("dialog[open]")) return;
    const key = e.key.toLowerCase();
    const ctrl = e.ctrlKey || e.metaKey;
    let handled = true;
    if (ctrl && key === "z" && e.shiftKey) commands.redo();
    else if (ctrl && key === "y") commands.redo();
    else if (ctrl && key === "z") commands.undo();
    else if (ctrl && key === "d") commands.duplicate();
    else if (ctrl && e.altKey && key === "g") commands.ungroup();
    else if (ctrl && key === "g") commands.group();
    else if (ctrl || (e.altKey && key !== "d")) handled = false;
    else if (e.altKey && key === "d") commands.instance();
    else if (key === "x" || key === "delete") commands.remove();
    else if (key === "f") commands.frame();
    else if (key === "home") commands.frameAll();
    else if (key === "0") view.lookThroughSceneCamera();
    else if (key === "g") gizmo.setMode("translate");
    else if (key === "r") gizmo.setMode("rotate");
    else if (key === "s") gizmo.setMode("scale");
    else if (key === "escape") studio.selection.set([]);
    else handled = false;
    if (handled) e.preventDefault();
  });
}
