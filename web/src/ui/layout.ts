/**
 * The workspace layout: menu bar on top, outliner left, viewport centre, properties
 * right, a bottom area (timeline etc.), the status line last. Panels registered by
 * feature modules become collapsible regions in one of the side areas.
 */
import type { PanelPlace } from "../studio";
import { h } from "./dom";

export interface Layout {
  root: HTMLElement;
  top: HTMLElement;
  banner: HTMLElement;
  viewport: HTMLElement;
  status: HTMLElement;
  toasts: HTMLElement;
  areas: Record<PanelPlace, HTMLElement>;
  /** `onToggle` hears the panel open (true) and close; `collapsed` starts it closed */
  register(id: string, title: string, mount: (el: HTMLElement) => void, where?: PanelPlace,
    options?: { collapsed?: boolean; onToggle?: (open: boolean) => void }): void;
  show(id: string): void;
}

export function createLayout(root: HTMLElement): Layout {
  const top = h("header", { class: "top" });
  const banner = h("div", { class: "banner", role: "alert" });
  banner.hidden = true;
  const areas: Record<PanelPlace, HTMLElement> = {
    left: h("aside", { class: "area left" }),
    right: h("aside", { class: "area right" }),
    bottom: h("section", { class: "area bottom" }),
  };
  const viewport = h("div", { class: "viewport" });
  const status = h("footer", { class: "statusline", role: "status", "aria-label": "Status" });
  const toasts = h("div", { class: "toasts", "aria-live": "polite" });
  const shell = h("div", { class: "workspace" }, top, banner, areas.left, viewport, areas.right, areas.bottom, status, toasts);
  root.replaceChildren(shell);

  const panels = new Map<string, HTMLElement>();
  const toggles = new Map<string, (open: boolean) => void>();
  return {
    root: shell, top, banner, viewport, status, toasts, areas,
    register(id, title, mount, where = "right", options = {}) {
      if (panels.has(id)) throw new Error(`panel ${id}: registered twice`);
      const body = h("div", { class: "panel-body", id: `panel-${id}` });
      const toggle = h("button", { class: "panel-title", "aria-expanded": "true", "aria-controls": body.id },
        h("span", { class: "chev", "aria-hidden": "true", text: "▾" }), title);
      const setOpen = (open: boolean) => {
        body.hidden = !open;
        toggle.setAttribute("aria-expanded", String(open));
        options.onToggle?.(open);
      };
      toggle.addEventListener("click", () => setOpen(body.hidden));
      toggles.set(id, setOpen);
      const panel = h("section", { class: "panel", role: "region", "aria-label": title, "data-panel": id }, h("h2", {}, toggle), body);
      areas[where].append(panel);
      panels.set(id, panel);
      mount(body);
      if (options.collapsed) setOpen(false);
    },
    show(id) {
      const panel = panels.get(id);
      if (!panel) return;
      toggles.get(id)?.(true);
      panel.scrollIntoView({ block: "nearest" });
    },
  };
}
