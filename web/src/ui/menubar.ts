/**
 * The menu bar: a `menubar` whose top `menuitem`s (File, Edit, Add, View, Help) open
 * `menu`s of `menuitem`s. Keyboard: arrows move, Enter/Space run, Escape closes.
 */
import type { MenuName } from "../studio";
import { h } from "./dom";

export const MENUS: MenuName[] = ["File", "Edit", "Add", "View", "Help"];

export interface Menubar {
  element: HTMLElement;
  add(menu: MenuName, label: string, action: () => void, shortcut?: string): void;
  close(): void;
}

export function createMenubar(): Menubar {
  const bar = h("div", { role: "menubar", "aria-label": "Main menu", class: "menubar" });
  const lists = new Map<MenuName, HTMLElement>();
  const tops = new Map<MenuName, HTMLElement>();
  let open: MenuName | null = null;

  function close() {
    if (open === null) return;
    (lists.get(open) as HTMLElement).hidden = true;
    (tops.get(open) as HTMLElement).setAttribute("aria-expanded", "false");
    open = null;
  }

  function show(name: MenuName, focusFirst = false) {
    close();
    open = name;
    const list = lists.get(name) as HTMLElement;
    list.hidden = false;
    (tops.get(name) as HTMLElement).setAttribute("aria-expanded", "true");
    if (focusFirst) (list.querySelector('[role="menuitem"]') as HTMLElement | null)?.focus();
  }

  for (const name of MENUS) {
    const top = h("button", { role: "menuitem", "aria-haspopup": "menu", "aria-expanded": "false", class: "menu-top", text: name });
    const list = h("div", { role: "menu", "aria-label": name, class: "menu-list" });
    list.hidden = true;
    top.addEventListener("click", () => (open === name ? close() : show(name)));
    top.addEventListener("mouseenter", () => { if (open !== null && open !== name) show(name); });
    top.addEventListener("keydown", (e) => {
      if (e.key === "Escape") close();
      if (e.key === "ArrowDown" || e.key === "Enter" || e.key === " ") { e.preventDefault(); show(name, true); }
      if (e.key === "ArrowRight" || e.key === "ArrowLeft") {
        const next = MENUS[(MENUS.indexOf(name) + (e.key === "ArrowRight" ? 1 : MENUS.length - 1)) % MENUS.length];
        (tops.get(next) as HTMLElement).focus();
      }
    });
    list.addEventListener("keydown", (e) => {
      const items = [...list.querySelectorAll<HTMLElement>('[role="menuitem"]')];
      const i = items.indexOf(document.activeElement as HTMLElement);
      if (e.key === "ArrowDown") { e.preventDefault(); items[(i + 1) % items.length]?.focus(); }
      if (e.key === "ArrowUp") { e.preventDefault(); items[(i + items.length - 1) % items.length]?.focus(); }
      if (e.key === "Escape") { close(); top.focus(); }
    });
    lists.set(name, list);
    tops.set(name, top);
    bar.append(h("div", { class: "menu" }, top, list));
  }
  document.addEventListener("pointerdown", (e) => { if (!bar.contains(e.target as Node)) close(); });

  return {
    element: bar,
    close,
    add(menu, label, action, shortcut) {
      const item = h("button", { role: "menuitem", class: "menu-item", "aria-keyshortcuts": shortcut },
        h("span", { text: label }), shortcut ? h("kbd", { "aria-hidden": "true", text: shortcut }) : null);
      item.addEventListener("click", () => { close(); action(); });
      (lists.get(menu) as HTMLElement).append(item);
    },
  };
}
