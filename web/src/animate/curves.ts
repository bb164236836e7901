/**
 * The curve editor: value over time of the selected nodes' tracks, one polyline per
 * component, evaluated by the browser's copy of kinegraph's Channel (./channel.ts).
 * Keys are dots; Bézier keys show their handles, dragged free or aligned; TCB keys
 * get tension, continuity and bias fields. "Frame all" fits every curve, "Frame
 * selected" the selected key. The SVG carries its view (`data-view`: t0 t1 v0 v1
 * width height, seconds and values) so a test can read drawn values back.
 */

import type { Studio } from "../studio";
import { ChannelCurve, type DocKey } from "./channel";
import * as D from "./docmodel";
import { el, numberField, svg } from "./dom";
import { setHandle, setTcb } from "./keys";

const COLOURS = ["#d62728", "#2ca02c", "#1f77b4", "#9467bd"];
const WIDTH = 600, HEIGHT = 220, PAD = 12;

interface View { t0: number; t1: number; v0: number; v1: number }

export interface CurveEditor { root: HTMLElement; refresh(): void; frameAll(): void }

export function createCurveEditor(studio: Studio): CurveEditor {
  const doc = studio.doc;
  let view: View = { t0: 0, t1: 1, v0: -1, v1: 1 };
  let picked: { track: string; index: number } | null = null;
  let handleMode: "free" | "aligned" = "aligned";
  let framed = false;

  const plot = svg("svg", { viewBox: `0 0 ${WIDTH} ${HEIGHT}`, role: "img", "aria-label": "Curves", height: String(HEIGHT) });
  const modeSelect = el("select", { "aria-label": "Handle mode" },
    el("option", { value: "aligned", text: "aligned handles" }), el("option", { value: "free", text: "free handles" }));
  const frameAllButton = el("button", { type: "button", text: "Frame all" });
  const frameSelButton = el("button", { type: "button", text: "Frame selected" });
  const fields = el("div", { class: "kg-panel-row", "aria-label": "Key parameters", role: "group" });
  const root = el("div", { class: "kg-curves" },
    el("div", { class: "kg-panel-row" }, frameAllButton, frameSelButton, modeSelect), plot, fields);

  const x = (t: number) => PAD + ((t - view.t0) / (view.t1 - view.t0 || 1)) * (WIDTH - 2 * PAD);
  const y = (v: number) => HEIGHT - PAD - ((v - view.v0) / (view.v1 - view.v0 || 1)) * (HEIGHT - 2 * PAD);
  const tAt = (px: number) => view.t0 + ((px - PAD) / (WIDTH - 2 * PAD)) * (view.t1 - view.t0);
  const vAt = (py: number) => view.v0 + ((HEIGHT - PAD - py) / (HEIGHT - 2 * PAD)) * (view.v1 - view.v0);

  function shown(): { track: D.Track; curve: ChannelCurve; scale: number }[] {
    const sel = new Set(studio.selection.get());
    const u = D.secondsPerUnit(D.meta(doc));
    return D.tracks(doc).filter((t) => sel.has(t.target) && t.property !== "visible").flatMap((track) => {
      try {
        return [{ track, curve: new ChannelCurve(track.keys, track.property === "rotation", u), scale: u }];
      } catch { return []; }
    });
  }

  function fit(items: { curve: ChannelCurve; track: D.Track; scale: number }[], onlyKey = false): void {
    let t0 = Infinity, t1 = -Infinity, v0 = Infinity, v1 = -Infinity;
    for (const { curve, track, scale } of items) {
      const off = track.start * scale;
      const [a, b] = curve.domain;
      const keysWanted = onlyKey && picked ? [picked.index] : null;
      const ts = keysWanted ? keysWanted.map((i) => curve.times[i]!) : sampleTimes(a, b, 64);
      for (const t of ts) {
        t0 = Math.min(t0, t + off); t1 = Math.max(t1, t + off);
        for (const v of curve.at(t)) { v0 = Math.min(v0, v); v1 = Math.max(v1, v); }
      }
    }
    if (!Number.isFinite(t0)) return;
    const dt = Math.max(t1 - t0, 0.5), dv = Math.max(v1 - v0, 0.5);
    view = { t0: t0 - dt * 0.05, t1: t0 + dt * 1.05, v0: v0 - dv * 0.1, v1: v0 + dv * 1.1 };
  }

  function render(): void {
    const items = shown();
    if (!framed && items.length) { fit(items); framed = true; }
    plot.setAttribute("data-view", [view.t0, view.t1, view.v0, view.v1, WIDTH, HEIGHT].join(" "));
    plot.replaceChildren();
    plot.append(svg("line", { x1: 0, x2: WIDTH, y1: y(0), y2: y(0), stroke: "#ccc" }));
    const now = studio.time.get();
    plot.append(svg("line", { x1: x(now), x2: x(now), y1: 0, y2: HEIGHT, stroke: "#e5484d" }));
    for (const { track, curve, scale } of items) {
      const off = track.start * scale;
      const times = sampleTimes(view.t0, view.t1, 241);
      const values = times.map((t) => curve.at(t - off));
      for (let c = 0; c < curve.dim; c++) {
        const pts = times.map((t, i) => `${x(t).toFixed(3)},${y(values[i]![c]!).toFixed(3)}`).join(" ");
        plot.append(svg("polyline", { points: pts, fill: "none", stroke: COLOURS[c % 4], "stroke-width": 1.5,
          "data-track": track.id, "data-component": c, "data-times": times.map((t) => t.toFixed(6)).join(" ") }));
      }
      curve.times.forEach((t, i) => {
        const key = track.keys[i]!;
        const isPicked = picked?.track === track.id && picked.index === i;
        for (let c = 0; c < curve.dim; c++) {
          if (key.interpolation === "bezier" || (i > 0 && track.keys[i - 1]!.interpolation === "bezier")) {
            const [hin, hout] = curve.handlePoints(i, c);
            for (const [side, p] of [["in", hin], ["out", hout]] as const) {
              plot.append(svg("line", { x1: x(t + off), y1: y(curve.values[i]![c]!), x2: x(p[0] + off), y2: y(p[1]), stroke: "#999" }));
              const h = svg("rect", { x: x(p[0] + off) - 3, y: y(p[1]) - 3, width: 6, height: 6, fill: "#fff", stroke: "#333",
                class: "kg-handle", "data-track": track.id, "data-index": i, "data-side": side, "data-component": c,
                "aria-label": `${side} handle of key ${i}` });
              plot.append(h);
            }
          }
          plot.append(svg("circle", { cx: x(t + off), cy: y(curve.values[i]![c]!), r: isPicked ? 5 : 3.5,
            fill: isPicked ? "#1f6feb" : COLOURS[c % 4], class: "kg-curve-key", "data-track": track.id, "data-index": i }));
        }
      });
    }
    renderFields();
  }

  function renderFields(): void {
    fields.replaceChildren();
    if (!picked) { fields.append(el("span", { text: "pick a key for its parameters" })); return; }
    const track = D.tracks(doc).find((t) => t.id === picked!.track);
    const key = track?.keys[picked.index];
    if (!track || !key) return;
    fields.append(el("span", { text: `key ${picked.index} · ${key.interpolation ?? "linear"}` }));
    if (key.interpolation === "tcb") {
      for (const name of ["tension", "continuity", "bias"] as const) {
        fields.append(numberField(name[0]!.toUpperCase() + name.slice(1), key[name] ?? 0, (v) => {
          D.writeItem(doc, "tracks", track.id, { keys: setTcb(track.keys, picked!.index, { [name]: v }) }, studio.origin);
        }, { step: 0.1, min: -1, max: 1 }));
      }
    }
  }

  // dragging a Bézier handle writes it back (relative (dt, dvalue) in document units)
  let dragging: { track: string; index: number; side: "in" | "out"; component: number } | null = null;
  const svgPoint = (ev: PointerEvent) => {
    const r = plot.getBoundingClientRect();
    return [((ev.clientX - r.left) / r.width) * WIDTH, ((ev.clientY - r.top) / r.height) * HEIGHT] as const;
  };
  plot.addEventListener("pointerdown", (ev) => {
    const t = ev.target as SVGElement;
    if (t.classList.contains("kg-handle")) {
      dragging = { track: t.dataset.track!, index: Number(t.dataset.index), side: t.dataset.side as "in" | "out",
        component: Number(t.dataset.component) };
      plot.setPointerCapture?.(ev.pointerId);
    } else if (t.classList.contains("kg-curve-key")) {
      picked = { track: t.dataset.track!, index: Number(t.dataset.index) };
      render();
    }
  });
  plot.addEventListener("pointerup", (ev) => {
    if (!dragging) return;
    const d = dragging;
    dragging = null;
    const track = D.tracks(doc).find((t) => t.id === d.track);
    if (!track) return;
    const m = D.meta(doc), u = D.secondsPerUnit(m);
    const curve = new ChannelCurve(track.keys, track.property === "rotation", u);
    const [px, py] = svgPoint(ev);
    const off = track.start * u;
    const dt = (tAt(px) - off - curve.times[d.index]!) / u;
    const dv = vAt(py) - curve.values[d.index]![d.component]!;
    // per-component handles: keep the other components' resolved offsets
    const side = d.side === "in" ? curve.inHandles[d.index]! : curve.outHandles[d.index]!;
    const dvs = side.dv.slice();
    dvs[d.component] = dv;
    let keys: DocKey[] = setHandle(track.keys, d.index, d.side, [dt, dv], handleMode);
    if (curve.dim > 1) {
      const k = { ...keys[d.index]! };
      const h = k[`${d.side}_handle`] as [number, number];
      k[`${d.side}_handle`] = [h[0], dvs];
      const other = d.side === "in" ? "out_handle" : "in_handle";
      if (handleMode === "aligned" && k[other]) {
        const oh = k[other] as [number, number];
        const otherSide = d.side === "in" ? curve.outHandles[d.index]! : curve.inHandles[d.index]!;
        const odv = otherSide.dv.slice();
        odv[d.component] = oh[1];
        k[other] = [oh[0], odv];
      }
      keys = keys.slice();
      keys[d.index] = k;
    }
    D.writeItem(doc, "tracks", track.id, { keys }, studio.origin);
  });

  modeSelect.addEventListener("change", () => { handleMode = modeSelect.value as "free" | "aligned"; });
  const frameAll = () => { fit(shown()); render(); };
  frameAllButton.addEventListener("click", frameAll);
  frameSelButton.addEventListener("click", () => { fit(shown().filter((s) => s.track.id === picked?.track), true); render(); });

  let pending = false;
  const schedule = () => {
    if (pending) return;
    pending = true;
    requestAnimationFrame(() => { pending = false; render(); });
  };
  doc.getMap("tracks").observeDeep(schedule);
  doc.getMap("meta").observeDeep(schedule);
  studio.selection.subscribe(() => { framed = false; picked = null; schedule(); });
  studio.time.subscribe(schedule);
  render();
  return { root, refresh: render, frameAll };
}

/** `count` equally spaced times over [a, b] (seconds). */
export function sampleTimes(a: number, b: number, count: number): number[] {
  if (count < 2 || b <= a) return [a];
  return Array.from({ length: count }, (_, i) => a + ((b - a) * i) / (count - 1));
}
