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
  register(id: string, title: string, mount: (el: HTMLElement) => void, where?: PanelPlace): void;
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
  return {
    root: shell, top, banner, viewport, status, toasts, areas,
    register(id, title, mount, where = "right") {
      if (panels.has(id)) throw new Error(`panel ${id}: registered twice`);
      const body = h("div", { class: "panel-body", id: `panel-${id}` });
      const toggle = h("button", { class: "panel-title", "aria-expanded": "true", "aria-controls": body.id, text: title });
      toggle.addEventListener("click", () => {
        body.hidden = !body.hidden;
        toggle.setAttribute("aria-expanded", String(!body.hidden));
      });
      const panel = h("section", { class: "panel", role: "region", "aria-label": title, "data-panel": id }, h("h2", {}, toggle), body);
      areas[where].append(panel);
      panels.set(id, panel);
      mount(body);
    },
    show(id) {
      const panel = panels.get(id);
      if (!panel) return;
      const body = panel.querySelector(".panel-body") as HTMLElement;
      body.hidden = false;
      panel.querySelector(".panel-title")?.setAttribute("aria-expanded", "true");
      panel.scrollIntoView({ block: "nearest" });
    },
  };
}
