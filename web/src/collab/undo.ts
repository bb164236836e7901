/**
 * Each user's own undo: a Y.UndoManager over the editable top-level maps that tracks
 * only this client's origin, so remote edits are never undone here. A gesture (one
 * gizmo drag, one slider drag) is one undo step however many throttled writes it makes.
 */
import * as Y from "yjs";

/** The top-level keys a user edits (`status` is the server's). */
export const EDITABLE_KEYS = ["meta", "nodes", "tracks", "paths", "increments", "storyboard"] as const;

/** Edits this close together (ms) merge into one undo step, as typing in a field does. */
export const CAPTURE_MS = 400;

export function createUndo(doc: Y.Doc, origin: object): Y.UndoManager {
  const scope = EDITABLE_KEYS.map((k) => doc.getMap(k));
  return new Y.UndoManager(scope, { trackedOrigins: new Set([origin]), captureTimeout: CAPTURE_MS });
}

/** Groups every edit between `begin()` and `end()` into one undo step: the step before
 * is closed first, pauses inside the gesture do not split it, and the next edit after
 * `end()` starts a new step. */
export function gesture(undo: Y.UndoManager): { begin(): void; end(): void } {
  let saved: number | null = null;
  return {
    begin() {
      if (saved !== null) return;
      undo.stopCapturing();
      saved = undo.captureTimeout;
      undo.captureTimeout = Number.MAX_SAFE_INTEGER;
    },
    end() {
      if (saved === null) return;
      undo.captureTimeout = saved;
      saved = null;
      undo.stopCapturing();
    },
  };
}
