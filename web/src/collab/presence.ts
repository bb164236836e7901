/**
 * Presence through Yjs awareness (docs/studio.md, awareness): each client publishes
 * `user: {name, color}`, `selection` (node ids), `camera: {position, target, up, fov}`,
 * `time` (s) and `following` (the client id it follows, or null). The local name and
 * colour are asked once and kept in localStorage.
 */
import type { Awareness } from "y-protocols/awareness";

export interface UserInfo { name: string; color: string }
export interface CameraState { position: number[]; target: number[]; up: number[]; fov: number }
export interface Peer {
  clientId: number;
  user: UserInfo;
  selection: string[];
  camera: CameraState | null;
  time: number | null;
  following: number | null;
}

const STORAGE_KEY = "kinegraph.user";
export const PALETTE = ["#e6194b", "#3cb44b", "#4363d8", "#f58231", "#911eb4", "#42d4f4", "#f032e6", "#9a6324"];

/** The remembered user, or null when none was chosen yet. */
export function storedUser(storage: Storage = localStorage): UserInfo | null {
  try {
    const data = JSON.parse(storage.getItem(STORAGE_KEY) ?? "null") as unknown;
    if (data && typeof data === "object" && typeof (data as UserInfo).name === "string"
      && /^#[0-9a-fA-F]{6}$/.test((data as UserInfo).color)) {
      return { name: (data as UserInfo).name.slice(0, 60), color: (data as UserInfo).color };
    }
  } catch {
    // a corrupt entry: ask again
  }
  return null;
}

export function storeUser(user: UserInfo, storage: Storage = localStorage): void {
  storage.setItem(STORAGE_KEY, JSON.stringify(user));
}

/** A colour from the palette for a new user. */
export function randomColor(): string {
  return PALETTE[Math.floor(Math.random() * PALETTE.length)];
}

function asPeer(clientId: number, state: Record<string, unknown>): Peer | null {
  const user = state.user as UserInfo | undefined;
  if (!user || typeof user.name !== "string") return null;
  const selection = Array.isArray(state.selection) ? state.selection.filter((s): s is string => typeof s === "string") : [];
  const camera = state.camera && typeof state.camera === "object" ? (state.camera as CameraState) : null;
  return {
    clientId,
    user: { name: user.name, color: typeof user.color === "string" ? user.color : "#888888" },
    selection,
    camera,
    time: typeof state.time === "number" ? state.time : null,
    following: typeof state.following === "number" ? state.following : null,
  };
}

/** The other clients with a user, by client id. */
export function peers(awareness: Awareness): Peer[] {
  const out: Peer[] = [];
  awareness.getStates().forEach((state, clientId) => {
    if (clientId === awareness.clientID) return;
    const peer = asPeer(clientId, state as Record<string, unknown>);
    if (peer) out.push(peer);
  });
  return out.sort((a, b) => a.clientId - b.clientId);
}
