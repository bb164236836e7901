/**
 * The Studio context: what every feature module gets from the workspace. A feature
 * module exports `install(studio: Studio): void`, called once from main.ts after the
 * workspace is built. Lengths are scene units (Z-up), times seconds, angles degrees.
 */
import type * as THREE from "three";
import type * as Y from "yjs";
import type { WebsocketProvider } from "y-websocket";
import type { Awareness } from "y-protocols/awareness";
import type { Signal } from "./signal";

export type { Signal } from "./signal";

export type MenuName = "File" | "Edit" | "Add" | "View" | "Help";
export type PanelPlace = "left" | "right" | "bottom";

/** Makes the material of one mesh in the loaded glb. `source` is the material three's
 * GLTFLoader made (standard PBR); `nodeId` the document node the mesh belongs to. */
export type MaterialFactory = (source: THREE.Material, mesh: THREE.Mesh, nodeId: string | undefined) => THREE.Material;

export interface Viewport {
  scene: THREE.Scene;
  camera: THREE.PerspectiveCamera;
  renderer: THREE.WebGLRenderer;
  /** helpers add preview objects here; it survives glb reloads */
  overlay: THREE.Group;
  mixer(): THREE.AnimationMixer | null;
  clips(): THREE.AnimationClip[];
  /** the three object of a document node in the loaded glb (the first, for an instanced node) */
  nodeObject(id: string): THREE.Object3D | undefined;
  requestRender(): void;
  /** replaces how the glb's materials are made (web-modeling: kinegraph's shading);
   * applies to the loaded scene at once and to every later load */
  setMaterialFactory(fn: MaterialFactory | null): void;
}

export interface Studio {
  projectId: string;
  doc: Y.Doc;
  provider: WebsocketProvider;
  awareness: Awareness;
  /** tracks edits with origin `studio.origin` only: each user undoes their own */
  undo: Y.UndoManager;
  /** pass to doc.transact(fn, studio.origin) for local, undoable edits */
  origin: object;
  /** selected node ids */
  selection: Signal<string[]>;
  /** current time (s); the playhead */
  time: Signal<number>;
  /** status.scene_version of the loaded glb */
  sceneVersion: Signal<string>;
  viewport: Viewport;
  menus: { add(menu: MenuName, label: string, action: () => void, shortcut?: string): void };
  panels: {
    register(id: string, title: string, mount: (el: HTMLElement) => void, where?: PanelPlace): void;
    show(id: string): void;
  };
  properties: { addSection(title: string, render: (nodeId: string, el: HTMLElement) => void): void };
  /** fetch relative to the server, with the token */
  api(path: string, init?: RequestInit): Promise<Response>;
  notify(message: string, kind?: "info" | "error"): void;
  /** the status line's own items: `set(id, text)` shows (or replaces) one, keyed by a
   * feature's id (e.g. "playback"); an empty text or null removes it */
  status: { set(id: string, text: string | null): void };
}
