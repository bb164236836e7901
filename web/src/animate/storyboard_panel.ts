/**
 * The storyboard graph editor: events are circles, segments arrows between them
 * (drag from one event to another to add one, or use the form), coloured by actor,
 * the critical path bold. Timing (earliest/latest event times, segment slack) is the
 * server's critical path method (`GET /api/projects/{id}/storyboard`), shown on hover
 * and as bars on the timeline; when the server refuses the storyboard (a cycle, a
 * disconnected part) its message is drawn on the offending arcs. A segment holding a
 * nested storyboard is drawn doubled; double-click (Enter on the focused arc, or the
 * "Open" button) shows that board in place, under a breadcrumb "Storyboard › segment"
 * (Escape or the breadcrumb goes back): its arcs are edited there, and its timing is the
 * server's for the nested board, in global seconds. Durations in the document's time unit.
 */

import type { Studio } from "../studio";
import * as B from "../doc/boards";
import * as D from "./docmodel";
import { el, svg } from "./dom";
import { actorColour, MODES, normalizeTiming, offendingSegments, StoryboardGraph, type DocSegment, type StoryboardTiming } from "./storyboard";

export interface StoryboardPanel {
  root: HTMLElement;
  /** The top board's timing (seconds), or null. */
  timing(): StoryboardTiming | null;
  error(): string | null;
  refresh(): Promise<void>;
  /** The board shown: segment ids from the top (`[]`: the top board). */
  path(): string[];
  open(path: string[]): void;
}

const COL = 110, ROW = 56, R = 13;
const QUIET_MS = 600;

export function createStoryboardPanel(studio: Studio,
  onTiming: (t: StoryboardTiming | null, graph: StoryboardGraph) => void): StoryboardPanel {
  const doc = studio.doc;
  let timing: StoryboardTiming | null = null;      // the top board's
  let shown: StoryboardTiming | null = null;       // the board shown (the top, or a nested one)
  let raw: Record<string, unknown> | null = null;  // the server's last answer
  let error: string | null = null;
  let pickedSeg: string | null = null;
  let path: string[] = [];

  const modeSelect = el("select", { "aria-label": "Timing mode" }, ...MODES.map((m) => el("option", { value: m, text: m })));
  // focusable (not in the tab order), so that Escape reaches the panel after a board opens
  const plot = svg("svg", { role: "group", "aria-label": "Storyboard graph", height: "240", tabindex: "-1" });
  const errorLine = el("p", { class: "kg-error", role: "alert", "aria-label": "Storyboard error", hidden: true });
  const summary = el("p", { "aria-label": "Storyboard timing", role: "status" });
  const f = {
    id: el("input", { "aria-label": "Segment name", placeholder: "name" }),
    from: el("input", { "aria-label": "From event", size: 4 }),
    to: el("input", { "aria-label": "To event", size: 4 }),
    duration: el("input", { type: "number", "aria-label": "Duration", value: "1", step: "any", min: "0" }),
    actor: el("input", { "aria-label": "Actor", size: 8 }),
  };
  const addButton = el("button", { type: "button", text: "Add segment" });
  const form = el("div", { class: "kg-panel-row", role: "group", "aria-label": "New segment" },
    f.id, f.from, f.to, f.duration, f.actor, addButton);
  const detail = el("div", { class: "kg-panel-row", role: "group", "aria-label": "Segment" });
  const crumbs = el("nav", { class: "kg-panel-row", "aria-label": "Storyboard path" });
  const root = el("div", { class: "kg-story" }, crumbs,
    el("div", { class: "kg-panel-row" }, el("label", { class: "kg-field" }, el("span", { text: "Mode" }), modeSelect)),
    plot, errorLine, summary, form, detail);

  const eventId = (s: string): string | number => (/^\d+$/.test(s.trim()) ? Number(s.trim()) : s.trim());

  function addSegment(id: string, seg: DocSegment): void {
    const graph = StoryboardGraph.fromRecord(B.boardSegments(doc, path));
    const why = graph.refusal(seg.from, seg.to);
    // a cycle is still written: the server's message then names it on the arcs
    if (why) studio.notify(why, "error");
    B.writeBoardSegment(doc, path, id, { duration: 0, actor: null, subtiming: null, tracks: [], ...seg }, studio.origin);
  }

  /** Show the board at `to` (segment ids from the top), in place. */
  function open(to: string[]): void {
    path = B.existingPath(doc, to);
    pickedSeg = null;
    shown = B.timingAt(raw, path) ? normalizeTiming(B.timingAt(raw, path)!) : null;
    draw();
    plot.focus({ preventScroll: true });
  }
  root.addEventListener("keydown", (ev) => {
    if (ev.key !== "Escape" || !path.length) return;
    ev.preventDefault();
    const closed = path[path.length - 1]!;
    open(path.slice(0, -1));
    // the focus goes back to the arc whose board was closed
    (plot.querySelector(`[data-segment="${CSS.escape(closed)}"]`) as SVGElement | null)?.focus();
  });

  addButton.addEventListener("click", () => {
    if (!f.from.value.trim() || !f.to.value.trim()) { studio.notify("give the segment's from and to events", "error"); return; }
    const id = f.id.value.trim().replace(/[^A-Za-z0-9_.-]+/g, "_").slice(0, 64) || D.newId("seg");
    const duration = Number(f.duration.value);
    addSegment(id, { from: eventId(f.from.value), to: eventId(f.to.value), duration: Number.isFinite(duration) ? duration : 0,
      actor: f.actor.value.trim() || null });
    f.id.value = "";
  });
  modeSelect.addEventListener("change", () => B.setBoardMode(doc, path, modeSelect.value, studio.origin));

  function drawCrumbs(): void {
    const labels = B.breadcrumb(path);
    crumbs.replaceChildren();
    labels.forEach((label, i) => {
      if (i) crumbs.append(el("span", { "aria-hidden": "true", text: "›" }));
      if (i === labels.length - 1) crumbs.append(el("strong", { "aria-current": "location", text: label }));
      else {
        const b = el("button", { type: "button", text: label });
        b.addEventListener("click", () => open(path.slice(0, i)));
        crumbs.append(b);
      }
    });
  }

  function draw(): void {
    path = B.existingPath(doc, path);
    drawCrumbs();
    const graph = StoryboardGraph.fromRecord(B.boardSegments(doc, path));
    const timing = shown;
    plot.setAttribute("aria-label", path.length ? `Storyboard graph of ${path.join(" › ")}` : "Storyboard graph");
    plot.setAttribute("data-board", path.join("/"));
    modeSelect.value = B.boardMode(doc, path);
    const pos = graph.layout(), actors = graph.actors();
    const rows = Math.max(1, ...[...pos.values()].map((p) => p.row + 1));
    const cols = Math.max(1, ...[...pos.values()].map((p) => p.column + 1));
    plot.setAttribute("viewBox", `0 0 ${cols * COL + 40} ${rows * ROW + 30}`);
    plot.replaceChildren();
    plot.append(svg("defs"));
    (plot.firstChild as SVGElement).innerHTML =
      '<marker id="kg-arrow" viewBox="0 0 10 10" refX="10" refY="5" markerWidth="6" markerHeight="6" orient="auto-start-reverse"><path d="M0,0L10,5L0,10z" fill="#444"/></marker>';
    const xy = (e: string) => { const p = pos.get(e)!; return [30 + p.column * COL, 25 + p.row * ROW] as const; };
    const bad = error ? offendingSegments(error, graph) : new Set<string>();
    const critical = new Set<string>();
    if (timing) {
      const cp = timing.critical_path;
      for (let i = 0; i + 1 < cp.length; i++) critical.add(`${cp[i]}>${cp[i + 1]}`);
    }
    for (const [id, s] of graph.segments) {
      const [x1, y1] = xy(String(s.from)), [x2, y2] = xy(String(s.to));
      const len = Math.hypot(x2 - x1, y2 - y1) || 1, ux = (x2 - x1) / len, uy = (y2 - y1) / len;
      const t = timing?.segments.find((q) => q.id === id) ?? timing?.segments.find((q) => q.from === `${s.from}` && q.to === `${s.to}`);
      // bold: on the critical path (its two events consecutive there) and without slack
      const isCrit = !!t && t.critical && critical.has(`${s.from}>${s.to}`);
      const nested = B.isNested(s);
      // a nested board's total is the duration (the server's, in seconds of the film)
      const duration = nested && t ? t.duration : s.duration ?? 0;
      const hover = t ? `${id}: ${s.from} → ${s.to}, duration ${duration}, start ${t.start}, end ${t.end}, slack ${t.slack}` : `${id}: ${s.from} → ${s.to}, duration ${duration}`;
      const g = svg("g", { role: "button", tabindex: "0", "aria-label": nested ? `segment ${id} (nested storyboard)` : `segment ${id}`,
        "data-segment": id, "data-nested": nested ? "true" : null,
        "data-critical": String(isCrit), "data-start": t?.start, "data-end": t?.end, "data-slack": t?.slack, "data-error": bad.has(id) ? "true" : null, class: "kg-arc" });
      const title = svg("title");
      title.textContent = bad.has(id) ? `${hover}\n${error}` : hover;
      // a nested board: a wide pale band under the arc, so the arc reads doubled
      if (nested) g.append(svg("line", { x1: x1 + ux * R, y1: y1 + uy * R, x2: x2 - ux * R, y2: y2 - uy * R,
        stroke: actorColour(actors, s.actor), "stroke-opacity": 0.3, "stroke-width": 9, class: "kg-nested-band" }));
      g.append(title, svg("line", { x1: x1 + ux * R, y1: y1 + uy * R, x2: x2 - ux * R, y2: y2 - uy * R,
        stroke: bad.has(id) ? "#b00020" : actorColour(actors, s.actor), "stroke-width": isCrit ? 4 : 1.5,
        "stroke-dasharray": (s.duration ?? 0) === 0 ? "4 3" : null, "marker-end": "url(#kg-arrow)" }));
      const label = svg("text", { x: (x1 + x2) / 2, y: (y1 + y2) / 2 - 4, "font-size": 10, "text-anchor": "middle",
        fill: bad.has(id) ? "#b00020" : "#222" });
      const shownDuration = nested && t ? `▣ ${+(t.end - t.start).toPrecision(6)} s` : String(s.duration ?? 0);
      label.textContent = bad.has(id) ? `⚠ ${shownDuration}` : shownDuration;
      g.append(label);
      g.addEventListener("click", () => { pickedSeg = id; renderDetail(); });
      if (nested) g.addEventListener("dblclick", (ev) => { ev.preventDefault(); open([...path, id]); });
      g.addEventListener("keydown", (ev) => {
        if (ev.key !== "Enter") return;
        ev.preventDefault();
        if (nested) open([...path, id]); else { pickedSeg = id; renderDetail(); }
      });
      plot.append(g);
    }
    for (const e of graph.events()) {
      const [x, y] = xy(e);
      const et = timing?.events[e];
      const g = svg("g", { role: "button", "aria-label": `event ${e}`, "data-event": e, class: "kg-event", tabindex: "0",
        "data-earliest": et?.earliest, "data-latest": et?.latest, "data-slack": et?.slack });
      const title = svg("title");
      title.textContent = et ? `event ${e}: earliest ${et.earliest}, latest ${et.latest}, at ${et.at}, slack ${et.slack}` : `event ${e}`;
      const text = svg("text", { x, y: y + 4, "text-anchor": "middle", "font-size": 11, "pointer-events": "none" });
      text.textContent = e;
      g.append(title, svg("circle", { cx: x, cy: y, r: R, fill: "#fff", stroke: "#333", "stroke-width": et && et.slack === 0 ? 2.5 : 1 }), text);
      plot.append(g);
    }
    if (error) { errorLine.hidden = false; errorLine.textContent = error; } else { errorLine.hidden = true; errorLine.textContent = ""; }
    summary.textContent = !timing ? "" : path.length
      ? `${path.join(" › ")}: total ${timing.total} (${+(timingSpan()).toPrecision(6)} s in the film) · critical path ${timing.critical_path.join(" → ")}`
      : `total ${timing.total} · critical path ${timing.critical_path.join(" → ")}`;
    renderDetail();
  }

  // drag from one event to another adds a segment
  let from: string | null = null;
  plot.addEventListener("pointerdown", (ev) => {
    const g = (ev.target as Element).closest?.("[data-event]");
    from = g ? g.getAttribute("data-event") : null;
  });
  plot.addEventListener("pointerup", (ev) => {
    const g = document.elementFromPoint(ev.clientX, ev.clientY)?.closest?.("[data-event]");
    const to = g?.getAttribute("data-event");
    if (from !== null && to && to !== from) {
      const dur = Number(f.duration.value);
      addSegment(D.newId("seg"), { from: eventId(from), to: eventId(to), duration: Number.isFinite(dur) ? dur : 1, actor: f.actor.value.trim() || null });
    }
    from = null;
  });

  /** The film seconds the shown nested board spans (its segment's interval). */
  function timingSpan(): number {
    if (!shown) return 0;
    const times = Object.values(shown.events);
    return times.length ? Math.max(...times.map((e) => e.latest)) - Math.min(...times.map((e) => e.earliest)) : 0;
  }

  function renderDetail(): void {
    detail.replaceChildren();
    const segs = B.boardSegments(doc, path), at = [...path];
    const s = pickedSeg ? segs[pickedSeg] : undefined;
    if (!pickedSeg || !s) return;
    const id = pickedSeg, nested = B.isNested(s);
    const write = (fields: Partial<DocSegment>) => B.writeBoardSegment(doc, at, id, fields, studio.origin);
    // a nested board's total is the segment's duration: the field shows it, read-only
    const dur = el("input", { type: "number", step: "any", min: "0", value: String(s.duration ?? 0), "aria-label": `Duration of ${id}`,
      disabled: nested, title: nested ? "the nested storyboard's total" : null });
    dur.addEventListener("change", () => write({ duration: Math.max(0, Number(dur.value) || 0) }));
    const actor = el("input", { value: s.actor ?? "", "aria-label": `Actor of ${id}` });
    actor.addEventListener("change", () => write({ actor: actor.value.trim() || null }));
    const sub = el("input", { value: (s.subtiming ?? []).join(", "), placeholder: "0, 0.1, 0.6, 1", "aria-label": `Sub-timing of ${id}`, disabled: nested });
    sub.addEventListener("change", () => {
      const vals = sub.value.split(/[ ,]+/).filter(Boolean).map(Number);
      write({ subtiming: vals.length >= 2 && vals.every(Number.isFinite) ? vals : null });
    });
    const nest = el("button", { type: "button", text: nested ? `Open ${id}` : `Make ${id} nested`,
      disabled: !nested && path.length >= B.MAX_NESTING });
    nest.addEventListener("click", () => {
      if (!nested) B.makeNested(doc, at, id, D.newId("seg"), studio.origin);
      open([...at, id]);
    });
    const drives = el("select", { multiple: true, "aria-label": `Items driven by ${id}`, size: 3 });
    for (const item of [...D.tracks(doc), ...D.paths(doc), ...D.incrementsItems(doc)]) {
      const opt = el("option", { value: item.id, text: item.id, selected: (s.tracks ?? []).includes(item.id) });
      drives.append(opt);
    }
    drives.addEventListener("change", () => write({ tracks: [...drives.selectedOptions].map((o) => o.value) }));
    const remove = el("button", { type: "button", text: `Delete ${id}` });
    remove.addEventListener("click", () => { B.deleteBoardSegment(doc, at, id, studio.origin); pickedSeg = null; });
    detail.append(el("strong", { text: id }), dur, actor, sub, subtimingPlot(s.subtiming ?? null), drives, nest, remove);
  }

  async function refresh(): Promise<void> {
    const graph = StoryboardGraph.fromRecord(D.segments(doc));
    const statusErrors = (doc.getMap("status").get("errors") ?? {}) as Record<string, string>;
    if (graph.segments.size === 0) { timing = shown = raw = null; error = null; draw(); onTiming(null, graph); return; }
    const ends = graph.ends();
    // the server's last build refused the storyboard: its own message, without asking
    // again (a refusal answers 400, which the browser logs as an error)
    const refusedBy = typeof statusErrors.storyboard === "string" ? statusErrors.storyboard
      : [...graph.segments.keys()].map((id) => statusErrors[id]).find((m) => typeof m === "string");
    if (refusedBy) {
      timing = shown = raw = null;
      error = refusedBy;
    } else if (graph.order() === null || ends.starts.length !== 1 || ends.finishes.length !== 1) {
      // the server would refuse it (a 400): show its build message from the status, or
      // say locally what is wrong while that arrives
      timing = shown = raw = null;
      error = graph.order() === null ? "the storyboard has a cycle"
          : `the storyboard needs one start and one end event (starts ${ends.starts.join(", ")}; ends ${ends.finishes.join(", ")})`;
    } else if (builtAt < editedAt) {
      // the server has not rebuilt since our last edit: its answer would be stale; the
      // status change that follows its rebuild asks again
      return;
    } else {
      try {
        const r = await studio.api(`/api/projects/${encodeURIComponent(studio.projectId)}/storyboard`);
        const body = (await r.json().catch(() => ({}))) as Record<string, unknown> & { error?: string };
        if (r.ok) { raw = body; timing = normalizeTiming(body); error = null; }
        else if (r.status === 400) { timing = raw = null; error = body.error ?? `storyboard refused (HTTP ${r.status})`; }
        else { timing = raw = null; error = typeof statusErrors.storyboard === "string" ? statusErrors.storyboard : null; }
      } catch {
        timing = raw = null;
        error = typeof statusErrors.storyboard === "string" ? statusErrors.storyboard : null;
      }
    }
    path = B.existingPath(doc, path);
    const at = B.timingAt(raw, path);
    shown = at ? normalizeTiming(at) : null;
    draw();
    onTiming(timing, graph);
  }

  let timer = 0;
  // the timing is asked for once edits and the server's rebuilds have gone quiet: the
  // server answers for its copy of the document, which must have caught up with ours
  // (asking earlier gets a refusal of a half-received storyboard)
  const schedule = () => { clearTimeout(timer); timer = window.setTimeout(() => void refresh(), QUIET_MS); };
  let editedAt = 0, builtAt = 0;
  doc.getMap("storyboard").observeDeep(() => { editedAt = performance.now(); draw(); schedule(); });
  doc.getMap("status").observeDeep(() => { builtAt = performance.now(); schedule(); });
  draw();
  void refresh();
  return { root, timing: () => timing, error: () => error, refresh, path: () => [...path], open };
}

/** The sub-timing Bézier time map drawn small: control values over [0, 1]. */
function subtimingPlot(values: number[] | null): SVGSVGElement {
  const W = 80, H = 50, plot = svg("svg", { viewBox: `0 0 ${W} ${H}`, width: W, height: H, role: "img", "aria-label": "Sub-timing curve" });
  const v = values && values.length >= 2 ? values : [0, 1];
  const n = v.length - 1, pts: string[] = [];
  for (let i = 0; i <= 40; i++) {
    const s = i / 40;
    // Bernstein form of the Bézier time map
    let y = 0, c = 1;
    for (let k = 0; k <= n; k++) {
      y += c * s ** k * (1 - s) ** (n - k) * v[k]!;
      c = (c * (n - k)) / (k + 1);
    }
    pts.push(`${(s * W).toFixed(2)},${(H - y * H).toFixed(2)}`);
  }
  plot.append(svg("polyline", { points: pts.join(" "), fill: "none", stroke: "#1f77b4" }));
  return plot;
}
