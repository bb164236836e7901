/**
 * Transform edits shown at once: when a node's translation, rotation, scale or
 * visibility changes in the document (here or from another user), its objects in the
 * loaded glb take the new values right away, before the server's rebuilt scene.glb
 * arrives (which then replaces them with the same values). Geometry, material and
 * hierarchy edits wait for the rebuild.
 */
import * as THREE from "three";
import * as Y from "yjs";
import { nodesMap, readNode } from "../doc/nodes";
import { toThreeQuat } from "../doc/transform";
import type { Workspace } from "../workspace";

const LIVE_FIELDS = new Set(["translation", "rotation", "scale", "visible"]);

export function installLiveTransforms(ws: Workspace): void {
  const { studio, view } = ws;
  nodesMap(studio.doc).observeDeep((events, transaction) => {
    // this user's own gizmo drag: the object is ahead of its throttled writes already
    if (transaction.local && view.gizmoActive()) return;
    const touched = new Set<string>();
    for (const event of events) {
      if (!(event.target instanceof Y.Map) || event.target === nodesMap(studio.doc)) continue;
      if (![...(event as Y.YMapEvent<unknown>).keysChanged].some((k) => LIVE_FIELDS.has(k))) continue;
      const id = event.path[0];
      if (typeof id === "string") touched.add(id);
    }
    if (!touched.size) return;
    for (const id of touched) {
      const node = readNode(studio.doc, id);
      if (!node) continue;
      view.content.traverse((o: THREE.Object3D) => {
        if (o.name !== id) return;
        o.position.set(...node.translation);
        o.quaternion.copy(toThreeQuat(node.rotation));
        o.scale.set(...node.scale);
        o.visible = node.visible;
      });
    }
    view.requestRender();
  });
}
