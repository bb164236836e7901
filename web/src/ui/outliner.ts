/**
 * The outliner: the node hierarchy as a `tree` of `treeitem`s. Click selects (shift or
 * ctrl adds), double-click or F2 renames in place, drag onto a node reparents (onto the
 * strip below the tree: to the top level), the eye button toggles visibility. Instance
 * nodes are marked, and so are nodes shown in several places. Other users' selections
 * show as a bar in their colour.
 */
import { peers } from "../collab/presence";
import { childrenOf, instancesOf, listNodes, nodesMap, readNode, reparent, setFields, type NodeData } from "../doc/nodes";
import { errors, statusMap } from "../doc/status";
import type { Workspace } from "../workspace";
import { h } from "./dom";

const DRAG_TYPE = "application/x-kinegraph-node";

export function installOutliner(ws: Workspace): void {
  const { studio } = ws;
  const { doc } = studio;
  const tree = h("ul", { role: "tree", "aria-label": "Outliner", "aria-multiselectable": "true", class: "tree" });
  const rootDrop = h("div", { class: "tree-root-drop", role: "button", "aria-label": "Move to the top level", text: "Drop here: top level" });
  let renaming: string | null = null;
  let dragged: string | null = null;
  let dirty = false;
  let shown = "";

  function select(id: string, additive: boolean) {
    const current = studio.selection.get();
    if (!additive) studio.selection.set([id]);
    else studio.selection.set(current.includes(id) ? current.filter((x) => x !== id) : [...current, id]);
  }

  function startRename(node: NodeData, label: HTMLElement) {
    renaming = node.id;
    const input = h("input", { type: "text", value: node.name, "aria-label": `Rename ${node.name}`, maxlength: 200, class: "rename" });
    let done = false;
    const finish = (commit: boolean) => {
      if (done) return;
      done = true;
      renaming = null;
      const name = input.value.trim();
      if (commit && name && name !== node.name) setFields(doc, node.id, { name }, studio.origin);
      render();
    };
    input.addEventListener("keydown", (e) => {
      e.stopPropagation();
      if (e.key === "Enter") finish(true);
      if (e.key === "Escape") finish(false);
    });
    input.addEventListener("blur", () => finish(true));
    label.replaceWith(input);
    input.focus();
    input.select();
  }

  function item(node: NodeData, level: number, errs: Record<string, string>, others: Map<string, string[]>, path: Set<string>): HTMLElement {
    const selected = studio.selection.get().includes(node.id);
    const uses = instancesOf(doc, node.id).length;
    const kids = path.has(node.id) ? [] : childrenOf(doc, node.id);
    const label = h("span", { class: "label", text: node.name });
    const target = node.kind === "instance" && node.instance_of ? readNode(doc, node.instance_of) : undefined;
    const eye = h("button", {
      type: "button", class: "eye", "aria-label": `Visible: ${node.name}`, "aria-pressed": String(node.visible),
      title: node.visible ? "Hide" : "Show", text: node.visible ? "◉" : "○",
    });
    eye.addEventListener("click", (e) => {
      e.stopPropagation();
      setFields(doc, node.id, { visible: node.visible ? false : null }, studio.origin);
    });
    const row = h("div", { class: `tree-row${selected ? " selected" : ""}`, draggable: "true" },
      label,
      node.kind === "instance" ? h("span", { class: "badge", title: `instance of ${target?.name ?? node.instance_of}`, text: "instance" }) : null,
      uses ? h("span", { class: "badge", title: `shown again by ${uses} instance(s)`, text: `×${uses + 1}` }) : null,
      errs[node.id] ? h("span", { class: "badge error", title: errs[node.id], text: "⚠" }) : null,
      eye);
    const colors = others.get(node.id);
    if (colors) {
      row.style.borderLeftColor = colors[0];
      row.dataset.peers = colors.join(" ");
    }
    const li = h("li", {
      role: "treeitem", "aria-label": node.name, "aria-level": level, "aria-selected": String(selected),
      "aria-description": node.kind === "instance" ? `instance of ${target?.name ?? node.instance_of}` : uses ? `shown in ${uses + 1} places` : undefined,
      "data-node-id": node.id, tabindex: selected ? 0 : -1,
    }, row);
    if (kids.length) {
      li.setAttribute("aria-expanded", "true");
      const inner = new Set(path).add(node.id);
      li.append(h("ul", { role: "group" }, ...kids.map((k) => item(k, level + 1, errs, others, inner))));
    }
    row.addEventListener("click", (e) => select(node.id, e.shiftKey || e.ctrlKey || e.metaKey));
    label.addEventListener("dblclick", () => startRename(node, label));
    li.addEventListener("keydown", (e) => {
      if (e.target !== li) return;
      if (e.key === "F2") { e.preventDefault(); startRename(node, label); }
      if (e.key === "Enter" || e.key === " ") { e.preventDefault(); select(node.id, e.shiftKey); }
    });
    row.addEventListener("dragstart", (e) => {
      dragged = node.id;
      e.dataTransfer?.setData(DRAG_TYPE, node.id);
      e.dataTransfer?.setData("text/plain", node.name);
      if (e.dataTransfer) e.dataTransfer.effectAllowed = "move";
    });
    row.addEventListener("dragend", () => { dragged = null; if (dirty) schedule(); });
    row.addEventListener("dragover", (e) => {
      if (dragged === null || dragged === node.id) return;
      e.preventDefault();
      row.classList.add("drop");
    });
    row.addEventListener("dragleave", () => row.classList.remove("drop"));
    row.addEventListener("drop", (e) => {
      e.preventDefault();
      e.stopPropagation();
      row.classList.remove("drop");
      const id = e.dataTransfer?.getData(DRAG_TYPE) || dragged;
      dragged = null;
      if (id && id !== node.id && !reparent(doc, id, node.id, studio.origin)) {
        studio.notify(`Cannot move “${readNode(doc, id)?.name ?? id}” into “${node.name}”: it would contain itself`, "error");
      }
    });
    return li;
  }

  // arrow keys move between rows (a tree's keyboard habit); Enter selects, F2 renames
  tree.addEventListener("keydown", (e) => {
    if (e.key !== "ArrowDown" && e.key !== "ArrowUp" && e.key !== "Home" && e.key !== "End") return;
    const items = [...tree.querySelectorAll<HTMLElement>('[role="treeitem"]')];
    if (!items.length) return;
    const at = items.indexOf((e.target as HTMLElement).closest('[role="treeitem"]') as HTMLElement);
    const next = e.key === "Home" ? 0 : e.key === "End" ? items.length - 1
      : Math.min(items.length - 1, Math.max(0, at + (e.key === "ArrowDown" ? 1 : -1)));
    e.preventDefault();
    items.forEach((el, i) => { el.tabIndex = i === next ? 0 : -1; });
    items[next].focus();
  });

  rootDrop.addEventListener("dragover", (e) => { if (dragged !== null) e.preventDefault(); });
  rootDrop.addEventListener("drop", (e) => {
    e.preventDefault();
    const id = e.dataTransfer?.getData(DRAG_TYPE) || dragged;
    dragged = null;
    if (id) reparent(doc, id, null, studio.origin);
  });

  function render() {
    // a rename or a drag in progress keeps its rows: re-render afterwards
    if (renaming !== null || dragged !== null) { dirty = true; return; }
    dirty = false;
    const others = new Map<string, string[]>();
    for (const peer of peers(studio.awareness)) {
      for (const id of peer.selection) others.set(id, [...(others.get(id) ?? []), peer.user.color]);
    }
    const errs = errors(doc);
    // the same picture as now (a new scene version, say): keep the rows, so a drag or a
    // click that has begun on one is not lost
    const shape = listNodes(doc).map((n) => [n.id, n.name, n.parent, n.order, n.kind, n.instance_of, n.visible]);
    const key = JSON.stringify([shape, errs, studio.selection.get(), [...others]]);
    if (key === shown) return;
    shown = key;
    const focused = (document.activeElement as HTMLElement | null)?.closest?.("[data-node-id]")?.getAttribute("data-node-id");
    tree.replaceChildren(...childrenOf(doc, null).map((n) => item(n, 1, errs, others, new Set())));
    if (!tree.children.length) tree.append(h("li", { role: "none", class: "empty", text: "No nodes yet: use the Add menu." }));
    const rows = tree.querySelectorAll<HTMLElement>('[role="treeitem"]');
    if (rows.length && !tree.querySelector('[role="treeitem"][tabindex="0"]')) rows[0].tabIndex = 0;
    if (focused) (tree.querySelector(`[data-node-id="${CSS.escape(focused)}"]`) as HTMLElement | null)?.focus();
  }

  let queued = false;
  const schedule = () => {
    if (queued) return;
    queued = true;
    queueMicrotask(() => { queued = false; render(); });
  };
  nodesMap(doc).observeDeep(schedule);
  statusMap(doc).observeDeep(schedule);
  studio.selection.subscribe(schedule);
  // awareness changes often (cameras); only others' selections and colours matter here
  let peerKey = "";
  studio.awareness.on("change", () => {
    const key = JSON.stringify(peers(studio.awareness).map((p) => [p.user.color, p.selection]));
    if (key !== peerKey) { peerKey = key; schedule(); }
  });
  setInterval(() => { if (dirty) schedule(); }, 500);

  studio.panels.register("outliner", "Outliner", (el) => { el.append(tree, rootDrop); render(); }, "left");
}
