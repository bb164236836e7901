/**
 * Typed helpers over the document's `nodes` map (docs/studio.md, "nodes[id]"). Every
 * node is a Y.Map keyed by field name, each field a plain JSON value replaced whole.
 * Every writer takes an `origin` and runs in one transaction, so an edit is one undo
 * step for the Y.UndoManager that tracks that origin.
 */
import * as Y from "yjs";
import { newId } from "./ids";
import type { Recipe } from "./recipes";

export type Vec3 = [number, number, number];
/** a unit quaternion [w, x, y, z] */
export type Quat = [number, number, number, number];
export type NodeKind = "group" | "mesh" | "instance" | "camera" | "light";

export interface Material {
  color?: Vec3; emissive?: Vec3; ambient?: number; diffuse?: number;
  specular?: number; shininess?: number; opacity?: number; flat?: boolean;
}

/** A node with every field filled (defaults where the document has none). */
export interface NodeData {
  id: string;
  name: string;
  parent: string | null;
  order: number;
  kind: NodeKind;
  recipe: Recipe | null;
  instance_of: string | null;
  translation: Vec3;
  rotation: Quat;
  scale: Vec3;
  material: Material | null;
  visible: boolean;
  camera: Record<string, unknown>;
  light: Record<string, unknown>;
}

export type NodeFields = Partial<Omit<NodeData, "id">>;
export type NodeItem = Y.Map<unknown>;

export function nodesMap(doc: Y.Doc): Y.Map<NodeItem> {
  return doc.getMap("nodes") as Y.Map<NodeItem>;
}

function plain(value: unknown): unknown {
  return value instanceof Y.AbstractType ? value.toJSON() : value;
}

function numbers(value: unknown, n: number): number[] | null {
  return Array.isArray(value) && value.length === n && value.every((x) => typeof x === "number" && Number.isFinite(x))
    ? (value as number[]) : null;
}

/** One node read with defaults; undefined when there is no such node (or it is not a map). */
export function readNode(doc: Y.Doc, id: string): NodeData | undefined {
  const item = nodesMap(doc).get(id);
  if (!(item instanceof Y.Map)) return undefined;
  const get = (k: string) => plain(item.get(k));
  const kind = get("kind");
  const parent = get("parent");
  const name = get("name");
  const order = get("order");
  const material = get("material");
  const inst = get("instance_of");
  const recipe = get("recipe");
  const camera = get("camera");
  const light = get("light");
  return {
    id,
    name: typeof name === "string" && name ? name : id,
    parent: typeof parent === "string" ? parent : null,
    order: typeof order === "number" ? order : 0,
    kind: (["group", "mesh", "instance", "camera", "light"].includes(kind as string) ? kind : "group") as NodeKind,
    recipe: recipe && typeof recipe === "object" && !Array.isArray(recipe) ? (recipe as Recipe) : null,
    instance_of: typeof inst === "string" ? inst : null,
    translation: (numbers(get("translation"), 3) ?? [0, 0, 0]) as Vec3,
    rotation: (numbers(get("rotation"), 4) ?? [1, 0, 0, 0]) as Quat,
    scale: (numbers(get("scale"), 3) ?? [1, 1, 1]) as Vec3,
    material: material && typeof material === "object" && !Array.isArray(material) ? (material as Material) : null,
    visible: get("visible") !== false,
    camera: camera && typeof camera === "object" ? (camera as Record<string, unknown>) : {},
    light: light && typeof light === "object" ? (light as Record<string, unknown>) : {},
  };
}

/** Every node, in no particular order. */
export function listNodes(doc: Y.Doc): NodeData[] {
  const out: NodeData[] = [];
  for (const id of nodesMap(doc).keys()) {
    const node = readNode(doc, id);
    if (node) out.push(node);
  }
  return out;
}

function bySiblingOrder(a: NodeData, b: NodeData): number {
  return a.order - b.order || (a.id < b.id ? -1 : a.id > b.id ? 1 : 0);
}

/** The children of `parent` (null: the roots), sorted as the builder sorts siblings.
 * A node whose parent does not exist counts as a root. */
export function childrenOf(doc: Y.Doc, parent: string | null): NodeData[] {
  const map = nodesMap(doc);
  return listNodes(doc)
    .filter((n) => (parent === null ? n.parent === null || !map.has(n.parent) : n.parent === parent))
    .sort(bySiblingOrder);
}

/** The ids of `id` and everything below it by parent links. */
export function subtree(doc: Y.Doc, id: string): string[] {
  const kids = new Map<string, string[]>();
  for (const n of listNodes(doc)) {
    if (n.parent !== null) kids.set(n.parent, [...(kids.get(n.parent) ?? []), n.id]);
  }
  const out: string[] = [];
  const stack = [id];
  const seen = new Set<string>();
  while (stack.length) {
    const cur = stack.pop() as string;
    if (seen.has(cur)) continue;
    seen.add(cur);
    out.push(cur);
    stack.push(...(kids.get(cur) ?? []));
  }
  return out;
}

/** The instance nodes that show `id` again. */
export function instancesOf(doc: Y.Doc, id: string): string[] {
  return listNodes(doc).filter((n) => n.kind === "instance" && n.instance_of === id).map((n) => n.id);
}

/** The order number after the last child of `parent`. */
export function nextOrder(doc: Y.Doc, parent: string | null): number {
  const kids = childrenOf(doc, parent);
  return kids.length ? Math.max(...kids.map((k) => k.order)) + 1 : 0;
}

function toItem(fields: NodeFields): NodeItem {
  const entries = Object.entries(fields).filter(([, v]) => v !== undefined);
  return new Y.Map<unknown>(entries as [string, unknown][]);
}

/** Adds a node (at the end of its parent's children) and returns its id. */
export function addNode(doc: Y.Doc, fields: NodeFields, origin: object | null, id = newId("n")): string {
  doc.transact(() => {
    const parent = fields.parent ?? null;
    nodesMap(doc).set(id, toItem({ order: nextOrder(doc, parent), ...fields, parent }));
  }, origin);
  return id;
}

/** Sets fields of one node (undefined or null deletes a field: the default). */
export function setFields(doc: Y.Doc, id: string, fields: { [K in keyof NodeFields]?: NodeFields[K] | null }, origin: object | null): void {
  const item = nodesMap(doc).get(id);
  if (!(item instanceof Y.Map)) return;
  doc.transact(() => {
    for (const [key, value] of Object.entries(fields)) {
      if (value === undefined || value === null) item.delete(key);
      else item.set(key, value);
    }
  }, origin);
}

/** True when `ancestor` is `id` or above it by parent links or by an instance link
 * (an instance shows its target's whole subtree, so the target counts as inside it). */
export function contains(doc: Y.Doc, ancestor: string, id: string): boolean {
  const below = new Set<string>();
  const stack = [ancestor];
  while (stack.length) {
    const cur = stack.pop() as string;
    if (below.has(cur)) continue;
    below.add(cur);
    for (const k of subtree(doc, cur)) {
      if (!below.has(k)) stack.push(k);
      const n = readNode(doc, k);
      if (n?.kind === "instance" && n.instance_of) stack.push(n.instance_of);
    }
  }
  return below.has(id);
}

/** Moves `id` under `parent` (null: the root), last among its siblings. Refused (false)
 * when that would make a cycle. */
export function reparent(doc: Y.Doc, id: string, parent: string | null, origin: object | null): boolean {
  if (!nodesMap(doc).has(id) || (parent !== null && (!nodesMap(doc).has(parent) || contains(doc, id, parent)))) {
    return false;
  }
  setFields(doc, id, { parent, order: nextOrder(doc, parent) }, origin);
  if (parent === null) nodesMap(doc).get(id)?.delete("parent");
  return true;
}

/** Deletes the nodes with their subtrees, the instances of any of them, and the
 * tracks, paths and increments that target a deleted node. */
export function deleteNodes(doc: Y.Doc, ids: string[], origin: object | null): void {
  const doomed = new Set<string>();
  const add = (id: string) => {
    for (const k of subtree(doc, id)) {
      if (doomed.has(k)) continue;
      doomed.add(k);
      for (const inst of instancesOf(doc, k)) add(inst);
    }
  };
  ids.filter((id) => nodesMap(doc).has(id)).forEach(add);
  doc.transact(() => {
    for (const id of doomed) nodesMap(doc).delete(id);
    for (const key of ["tracks", "paths", "increments"]) {
      const items = doc.getMap(key) as Y.Map<unknown>;
      for (const [tid, item] of [...items.entries()]) {
        const target = item instanceof Y.Map ? item.get("target") : null;
        if (typeof target === "string" && doomed.has(target)) items.delete(tid);
      }
    }
  }, origin);
}

function fieldsOf(node: NodeData): NodeFields {
  const { id: _id, ...fields } = node;
  return JSON.parse(JSON.stringify(fields)) as NodeFields;
}

/** Duplicates each node beside itself: "copy" copies its subtree with new ids, "instance"
 * adds an instance node showing it again. Returns the new top nodes' ids. */
export function duplicateNodes(doc: Y.Doc, ids: string[], mode: "copy" | "instance", origin: object | null): string[] {
  const made: string[] = [];
  doc.transact(() => {
    for (const id of ids) {
      const node = readNode(doc, id);
      if (!node) continue;
      if (mode === "instance") {
        made.push(addNode(doc, { name: `${node.name} instance`, parent: node.parent, kind: "instance", instance_of: id }, origin));
        continue;
      }
      const fresh = new Map<string, string>();
      for (const k of subtree(doc, id)) fresh.set(k, newId("n"));
      for (const [old, nid] of fresh) {
        const src = readNode(doc, old) as NodeData;
        const fields = fieldsOf(src);
        if (old === id) {
          fields.name = `${src.name} copy`;
          fields.order = nextOrder(doc, src.parent);
        } else {
          fields.parent = fresh.get(src.parent as string) ?? src.parent;
        }
        nodesMap(doc).set(nid, toItem(fields));
      }
      made.push(fresh.get(id) as string);
    }
  }, origin);
  return made;
}

/** Puts the nodes into a new group under the first node's parent; returns the group's id. */
export function groupNodes(doc: Y.Doc, ids: string[], origin: object | null, name = "Group"): string | null {
  const nodes = ids.map((id) => readNode(doc, id)).filter((n): n is NodeData => !!n);
  if (!nodes.length) return null;
  const parent = nodes[0].parent;
  let group: string | null = null;
  doc.transact(() => {
    group = addNode(doc, { name, parent, kind: "group", order: nodes[0].order }, origin);
    nodes.forEach((n, i) => setFields(doc, n.id, { parent: group as string, order: i }, origin));
  }, origin);
  return group;
}

/** Dissolves a group: its children move to its parent, after it. Group transforms are
 * composed into the children's, so nothing moves. Returns the children's ids. */
export function ungroup(doc: Y.Doc, id: string, origin: object | null,
  compose: (outer: NodeData, inner: NodeData) => Pick<NodeData, "translation" | "rotation" | "scale">): string[] {
  const group = readNode(doc, id);
  if (!group || group.kind !== "group") return [];
  const kids = childrenOf(doc, id);
  doc.transact(() => {
    kids.forEach((k, i) => {
      setFields(doc, k.id, { ...compose(group, k), parent: group.parent, order: group.order + (i + 1) / (kids.length + 1) }, origin);
      if (group.parent === null) nodesMap(doc).get(k.id)?.delete("parent");
    });
    nodesMap(doc).delete(id);
  }, origin);
  return kids.map((k) => k.id);
}
