/**
 * A project's workspace at `/p/{id}`: builds the Studio context (document, provider,
 * awareness, undo, viewport, menus, panels) and installs the workspace's own parts, then
 * the feature modules (modeling, animate).
 */
import * as THREE from "three";
import * as Y from "yjs";
import { WebsocketProvider } from "y-websocket";
import { api } from "./api";
import { createUndo } from "./collab/undo";
import { storedUser } from "./collab/presence";
import { installPresence } from "./collab/follow";
import { nodesMap, readNode } from "./doc/nodes";
import { sceneVersion, statusMap } from "./doc/status";
import { sameList, signal } from "./signal";
import type { Studio } from "./studio";
import { installCommands } from "./ui/commands";
import { askUser } from "./ui/dialogs";
import { createLayout } from "./ui/layout";
import { createMenubar } from "./ui/menubar";
import { installHistory } from "./ui/history";
import { installOutliner } from "./ui/outliner";
import { installProperties } from "./ui/properties";
import { installStatusLine, statusItems } from "./ui/statusline";
import { h } from "./ui/dom";
import { installGizmo } from "./viewport/gizmo";
import { installLiveTransforms } from "./viewport/live";
import { installPicking } from "./viewport/picking";
import { createViewport, type ViewportHost } from "./viewport/viewport";
import { install as installModeling } from "./modeling/index";
import { install as installAnimate } from "./animate/index";

/** The workspace's own handles beside the Studio context, for its parts. */
export interface Workspace {
  studio: Studio;
  view: ViewportHost;
  layout: ReturnType<typeof createLayout>;
  /** shows another glb (a history snapshot) instead of the live scene; null: back to live */
  preview(url: string | null): Promise<void>;
}

export function openWorkspace(root: HTMLElement, projectId: string): Workspace {
  document.title = "kinegraph studio";
  const layout = createLayout(root);
  const menubar = createMenubar();
  layout.top.append(menubar.element);

  const doc = new Y.Doc();
  const origin = { user: "local" };
  const wsBase = `${location.protocol === "https:" ? "wss:" : "ws:"}//${location.host}/yjs`;
  // no BroadcastChannel: tabs of one browser sync through the server like everyone else
  const provider = new WebsocketProvider(wsBase, projectId, doc, { disableBc: true, maxBackoffTime: 1500 });
  const awareness = provider.awareness;
  const undo = createUndo(doc, origin);

  const isNode = (name: string) => nodesMap(doc).has(name);
  const view = createViewport(layout.viewport, isNode, (id) => readNode(doc, id)?.kind);

  const notify = (message: string, kind: "info" | "error" = "info") => {
    const toast = h("div", { class: `toast ${kind}`, role: kind === "error" ? "alert" : "status", text: message });
    layout.toasts.append(toast);
    setTimeout(() => toast.remove(), kind === "error" ? 8000 : 4000);
  };

  const sectionRenderers: { title: string; render: (id: string, el: HTMLElement) => void }[] = [];
  const studio: Studio = {
    projectId, doc, provider, awareness, undo, origin,
    selection: signal<string[]>([], sameList),
    time: signal(0),
    sceneVersion: signal(""),
    viewport: view,
    menus: { add: menubar.add },
    panels: { register: layout.register, show: layout.show },
    properties: { addSection: (title, render) => sectionRenderers.push({ title, render }) },
    api,
    notify,
    status: statusItems(layout.status),
  };
  let previewing = false;
  const ws: Workspace = {
    studio, view, layout,
    async preview(url) {
      if (url === null) {
        if (!previewing) return;
        previewing = false;
        studio.sceneVersion.set(""); // forces the live scene back in
        await loadScene();
        return;
      }
      previewing = true;
      try {
        await view.load(url);
      } catch (err) {
        notify(`Could not load the snapshot: ${(err as Error).message}`, "error");
      }
    },
  };

  // the scene: reload scene.glb whenever the server's scene version moves on
  let wanted = "";
  let loading = false;
  async function loadScene() {
    if (loading || previewing) return;
    loading = true;
    try {
      while (wanted && wanted !== studio.sceneVersion.get()) {
        const target = wanted;
        const response = await api(`/api/projects/${projectId}/scene.glb?v=${target}`, { cache: "no-store" });
        if (!response.ok) throw new Error(`scene.glb: HTTP ${response.status}`);
        const version = response.headers.get("X-Scene-Version") ?? target;
        const url = URL.createObjectURL(new Blob([await response.arrayBuffer()], { type: "model/gltf-binary" }));
        try {
          await view.load(url);
        } finally {
          URL.revokeObjectURL(url);
        }
        studio.sceneVersion.set(version);
        if (version !== target && wanted === target) break; // the server is behind: the next status change reloads
      }
    } catch (err) {
      notify(`Could not load the scene: ${(err as Error).message}`, "error");
    } finally {
      loading = false;
    }
  }
  const onStatus = () => {
    wanted = sceneVersion(doc);
    void loadScene();
  };
  statusMap(doc).observeDeep(onStatus);
  provider.on("sync", (synced: boolean) => { if (synced) onStatus(); });

  const onMeta = () => {
    const bg = doc.getMap("meta").get("background");
    const colors = Array.isArray(bg) && Array.isArray(bg[0]) ? bg : Array.isArray(bg) ? [bg, bg] : null;
    if (colors && colors.length === 2) {
      view.setBackground(new THREE.Color().setRGB(...(colors[0] as [number, number, number]), THREE.SRGBColorSpace),
        new THREE.Color().setRGB(...(colors[1] as [number, number, number]), THREE.SRGBColorSpace));
    }
    const name = doc.getMap("meta").get("name");
    if (typeof name === "string") document.title = `${name} — kinegraph studio`;
  };
  doc.getMap("meta").observe(onMeta);
  studio.time.subscribe((t) => { view.setTime(t); view.requestRender(); });

  // selections whose nodes disappear (deleted here or elsewhere) shrink
  nodesMap(doc).observe(() => {
    const kept = studio.selection.get().filter(isNode);
    studio.selection.set(kept);
  });

  installOutliner(ws);
  installProperties(ws, sectionRenderers);
  const presence = installPresence(ws);
  installStatusLine(ws, presence);
  installPicking(ws);
  const gizmo = installGizmo(ws);
  installLiveTransforms(ws);
  installCommands(ws, menubar, gizmo);
  installHistory(ws);

  const user = storedUser();
  if (user) awareness.setLocalStateField("user", user);
  else askUser((u) => awareness.setLocalStateField("user", u));

  installModeling(studio);
  installAnimate(studio);
  (window as unknown as { kinegraphStudio: Studio }).kinegraphStudio = studio;
  return ws;
}
