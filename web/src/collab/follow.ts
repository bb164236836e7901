/**
 * Presence in the workspace: publishes this user's selection, camera and time through
 * awareness, outlines everyone's selection in the viewport (others in their colour), and
 * follows another user's camera (and time) on request; any local navigation stops
 * following.
 */
import { signal, type Signal } from "../signal";
import type { Workspace } from "../workspace";
import { peers, type CameraState } from "./presence";

export interface Presence {
  /** the client id followed, or null */
  following: Signal<number | null>;
  follow(clientId: number | null): void;
}

const LOCAL_OUTLINE = "#ff9f1a";
const CAMERA_EVERY_MS = 100;

export function installPresence(ws: Workspace): Presence {
  const { studio, view } = ws;
  const { awareness } = studio;
  const following = signal<number | null>(null);
  let applying = false;

  studio.selection.subscribe((ids) => awareness.setLocalStateField("selection", ids));
  awareness.setLocalStateField("selection", studio.selection.get());
  awareness.setLocalStateField("following", null);

  let last = 0;
  let timer: ReturnType<typeof setTimeout> | null = null;
  const publishCamera = () => {
    timer = null;
    last = performance.now();
    awareness.setLocalStateField("camera", view.cameraState());
  };
  view.controls.addEventListener("change", () => {
    if (timer !== null) return;
    timer = setTimeout(publishCamera, Math.max(0, CAMERA_EVERY_MS - (performance.now() - last)));
  });
  publishCamera();
  studio.time.subscribe((t) => { if (!applying) awareness.setLocalStateField("time", t); });

  // local navigation (drag, wheel, keys on the canvas) ends following
  view.controls.addEventListener("start", () => { if (!applying) follow(null); });

  function follow(clientId: number | null) {
    following.set(clientId);
    awareness.setLocalStateField("following", clientId);
    apply();
  }

  function apply() {
    const id = following.get();
    if (id === null) return;
    const peer = peers(awareness).find((p) => p.clientId === id);
    if (!peer) { follow(null); return; }
    applying = true;
    try {
      if (peer.camera) view.setCameraState(peer.camera as CameraState);
      if (peer.time !== null) studio.time.set(peer.time);
    } finally {
      applying = false;
    }
  }

  let outlined = "";
  function outlines(force = false) {
    const map = new Map<string, string[]>();
    const own = (awareness.getLocalState()?.user as { color?: string } | undefined)?.color ?? LOCAL_OUTLINE;
    for (const id of studio.selection.get()) map.set(id, [own]);
    for (const peer of peers(awareness)) {
      for (const id of peer.selection) map.set(id, [...(map.get(id) ?? []), peer.user.color]);
    }
    const key = JSON.stringify([...map]);
    if (key === outlined && !force) return;
    outlined = key;
    view.setOutlines(map);
  }
  studio.selection.subscribe(() => outlines());
  studio.sceneVersion.subscribe(() => outlines(true));
  awareness.on("change", () => { outlines(); apply(); });

  return { following, follow };
}

export type { CameraState };
