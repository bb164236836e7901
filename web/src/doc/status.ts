/** The server's `status` map: scene version and build errors (read-only for clients). */
import * as Y from "yjs";

export function statusMap(doc: Y.Doc): Y.Map<unknown> {
  return doc.getMap("status") as Y.Map<unknown>;
}

export function sceneVersion(doc: Y.Doc): string {
  const v = statusMap(doc).get("scene_version");
  return typeof v === "string" ? v : "";
}

/** id → one-line error, for nodes and every other failing item. */
export function errors(doc: Y.Doc): Record<string, string> {
  let raw = statusMap(doc).get("errors");
  if (raw instanceof Y.AbstractType) raw = raw.toJSON();
  const out: Record<string, string> = {};
  if (raw && typeof raw === "object") {
    for (const [k, v] of Object.entries(raw as Record<string, unknown>)) out[k] = String(v);
  }
  return out;
}
