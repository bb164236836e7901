/**
 * The timeline panel: a ruler in frames and seconds, the playhead (an ARIA slider),
 * the work range, one row per animated node and property with its keys as diamonds,
 * increments sequences and storyboard segments as blocks, and the playback controls.
 * Keys are selected (click, shift-click, box), moved (drag, snapped to frames),
 * copied, pasted at the playhead, deleted, and given an interpolation. Every edit is
 * one transaction with the studio's origin (undoable, merged with other users').
 */

import type { Studio } from "../studio";
import type { Interpolation } from "./channel";
import { INTERPOLATIONS } from "./channel";
import * as D from "./docmodel";
import { el, style, typing } from "./dom";
import { copyKeys, deleteKeys, moveKeys, pasteKeys, setInterpolation, type KeyClip } from "./keys";
import { sequenceBlocks, totalFrames } from "./increments";
import { advance, describe, frameOf, initialState, stepFrame, type LoopMode, type PlaybackState } from "./playback";
import { TIMELINE_CSS } from "./styles";

/** Selected keys: track id → key times (document units). */
export type KeySelection = Map<string, Set<number>>;

export interface Timeline {
  root: HTMLElement;
  selection: KeySelection;
  /** [first, last] seconds of the work range */
  range(): [number, number];
  /** the view's end (s): the animation's duration */
  duration(): number;
  play(on: boolean): void;
  playing(): boolean;
  insertKeys(): void;
  refresh(): void;
  /** extra bars under the rows (storyboard segments): [label, start s, end s, colour, bold] */
  setSegmentBars(bars: { label: string; start: number; end: number; colour: string; critical: boolean }[]): void;
}

export function createTimeline(studio: Studio): Timeline {
  style("kg-timeline", TIMELINE_CSS);
  const doc = studio.doc;
  const selection: KeySelection = new Map();
  let clip: { perTrack: Map<string, KeyClip>; t0: number } | null = null;
  let state: PlaybackState = initialState(studio.time.get());
  const carry = { value: 0 };
  let mode: LoopMode = "loop";
  let rate = 1;
  let workRange: [number | null, number | null] = [null, null];
  let bars: Parameters<Timeline["setSegmentBars"]>[0] = [];

  const playButton = el("button", { type: "button", "aria-label": "Play", "aria-pressed": "false", text: "▶" });
  const loopSelect = el("select", { "aria-label": "Loop mode" },
    el("option", { value: "loop", text: "Loop" }), el("option", { value: "pingpong", text: "Ping-pong" }),
    el("option", { value: "once", text: "Once" }));
  const rateInput = el("input", { type: "number", "aria-label": "Playback rate", value: "1", step: "0.25", min: "-8", max: "8" });
  const startInput = el("input", { type: "number", "aria-label": "Work range start (frame)", step: "1", min: "0" });
  const endInput = el("input", { type: "number", "aria-label": "Work range end (frame)", step: "1", min: "0" });
  const interpSelect = el("select", { "aria-label": "Key interpolation" },
    el("option", { value: "", text: "Interpolation…" }),
    ...INTERPOLATIONS.map((k) => el("option", { value: k, text: k })));
  const button = (label: string, text: string) => el("button", { type: "button", "aria-label": label, text });
  const insertButton = button("Insert key", "◆ Key");
  const copyButton = button("Copy keys", "Copy");
  const pasteButton = button("Paste keys", "Paste");
  const deleteButton = button("Delete keys", "Delete");
  const fpsInput = el("input", { type: "number", "aria-label": "Frame rate", step: "any", min: "1", max: "1000", title: "frames per second" });
  const durationInput = el("input", { type: "number", "aria-label": "Duration (s)", step: "any", min: "0", placeholder: "auto" });
  const status = el("span", { class: "kg-tl-status", role: "status", "aria-label": "Playback status" });
  const toolbar = el("div", { class: "kg-tl-toolbar", role: "toolbar", "aria-label": "Timeline tools" },
    playButton, loopSelect, rateInput, el("span", { text: "range" }), startInput, endInput,
    insertButton, interpSelect, copyButton, pasteButton, deleteButton,
    el("span", { text: "fps" }), fpsInput, el("span", { text: "duration" }), durationInput, status);

  const ruler = el("div", { class: "kg-tl-ruler", "aria-hidden": "true" });
  const playhead = el("div", { class: "kg-tl-playhead", role: "slider", tabindex: "0", "aria-label": "Playhead",
    "aria-valuemin": "0", "aria-valuemax": "24", "aria-valuenow": "0", "aria-orientation": "horizontal" });
  const rangeBand = el("div", { class: "kg-tl-range", "aria-hidden": "true" });
  const rows = el("div", { class: "kg-tl-rows" });
  const boxEl = el("div", { class: "kg-tl-box", hidden: true });
  const inner = el("div", { class: "kg-tl-inner" }, ruler, rangeBand, rows, playhead, boxEl);
  const lanes = el("div", { class: "kg-tl-lanes" }, inner);
  const root = el("div", { class: "kg-timeline" }, toolbar, lanes);

  const fps = () => D.meta(doc).fps;
  const unit = () => D.secondsPerUnit(D.meta(doc));

  function duration(): number {
    const m = D.meta(doc), u = D.secondsPerUnit(m);
    if (m.duration) return m.duration * u;
    let end = 0;
    for (const t of D.tracks(doc)) end = Math.max(end, (t.start + (t.keys[t.keys.length - 1]?.time ?? 0)) * u);
    for (const p of D.paths(doc)) end = Math.max(end, (p.end ?? p.start) * u);
    for (const i of D.incrementsItems(doc)) end = Math.max(end, i.start * u + totalFrames(i.sequences) / m.fps);
    for (const c of studio.viewport.clips()) end = Math.max(end, c.duration);
    for (const b of bars) end = Math.max(end, b.end);
    return end > 0 ? end : 1;
  }

  function range(): [number, number] {
    const f = fps(), d = duration();
    const lo = workRange[0] === null ? 0 : workRange[0] / f;
    const hi = workRange[1] === null ? d : workRange[1] / f;
    return [Math.min(lo, hi), Math.max(lo, hi)];
  }

  const xOf = (seconds: number) => `${(100 * seconds) / duration()}%`;
  function secondsAt(clientX: number): number {
    const r = rows.getBoundingClientRect();
    const frac = Math.min(1, Math.max(0, (clientX - r.left) / Math.max(1, r.width)));
    return frameOf(frac * duration(), fps()) / fps();
  }

  function renderRuler(): void {
    ruler.replaceChildren();
    const d = duration(), f = fps(), frames = Math.round(d * f);
    // label every 1, 2, 5, 10 … frames, so that about a dozen labels fit
    const steps = [1, 2, 5, 10, 12, 24, 48, 120, 240, 480, 1200, 2400];
    const step = steps.find((s) => frames / s <= 12) ?? Math.ceil(frames / 12);
    for (let fr = 0; fr <= frames; fr += step) {
      ruler.append(el("span", { class: "kg-tl-tick", style: `left:${xOf(fr / f)}`,
        text: `${fr} · ${(fr / f).toFixed(fr % f === 0 ? 0 : 2)}s` }));
    }
  }

  function renderPlayhead(): void {
    const t = studio.time.get(), f = fps();
    playhead.style.left = xOf(t);
    playhead.setAttribute("aria-valuemax", String(Math.round(duration() * f)));
    playhead.setAttribute("aria-valuenow", String(frameOf(t, f)));
    playhead.setAttribute("aria-valuetext", `frame ${frameOf(t, f)}, ${t.toFixed(2)} s`);
    const [lo, hi] = range();
    rangeBand.style.left = xOf(lo);
    rangeBand.style.width = `${(100 * (hi - lo)) / duration()}%`;
    const text = describe({ ...state, time: t }, f);
    status.textContent = text;
    studio.status.set("playback", text);   // the status line shows the frame and dropped frames too
  }

  function nodeName(id: string): string {
    const n = doc.getMap("nodes").get(id) as { get?(k: string): unknown } | undefined;
    const name = n && typeof n.get === "function" ? n.get("name") : undefined;
    return typeof name === "string" && name ? name : id;
  }

  let drawn = "";
  function renderRows(): void {
    // rebuild only when something shown changed (keeps elements stable under the pointer)
    const shown = JSON.stringify([D.tracks(doc), D.incrementsItems(doc), bars, duration(), fps(),
      [...selection].map(([k, v]) => [k, [...v]]), [...doc.getMap("nodes").keys()].map(nodeName)]);
    if (shown === drawn) return;
    drawn = shown;
    rows.replaceChildren();
    const u = unit();
    for (const track of D.tracks(doc)) {
      const label = `${nodeName(track.target)} ${track.property}`;
      const lane = el("div", { class: "kg-tl-lane" });
      const sel = selection.get(track.id);
      for (const key of track.keys) {
        const seconds = (track.start + key.time) * u;
        const frame = frameOf(seconds, fps());
        const picked = !!sel?.has(key.time);
        const diamond = el("button", { type: "button", class: `kg-tl-key kg-${key.interpolation ?? "linear"}`,
          style: `left:${xOf(seconds)}`, "aria-pressed": String(picked),
          "aria-label": `key ${label} frame ${frame}`, "data-track": track.id, "data-time": String(key.time),
          title: `${label} · frame ${frame} · ${key.interpolation ?? "linear"}` });
        lane.append(diamond);
      }
      rows.append(el("div", { class: "kg-tl-row", role: "group", "aria-label": label, "data-track": track.id },
        el("span", { class: "kg-tl-label", text: label }), lane));
    }
    for (const inc of D.incrementsItems(doc)) {
      const label = `${nodeName(inc.target)} increments`;
      const lane = el("div", { class: "kg-tl-lane" });
      for (const b of sequenceBlocks(inc.sequences)) {
        const s0 = inc.start * u + b.start / fps(), s1 = s0 + b.frames / fps();
        lane.append(el("div", { class: "kg-tl-block", role: "img", "aria-label": `sequence ${b.index + 1}: frames ${b.start}–${b.start + b.frames}`,
          style: `left:${xOf(s0)};width:${(100 * (s1 - s0)) / duration()}%`, text: `${b.index + 1}` }));
      }
      rows.append(el("div", { class: "kg-tl-row", role: "group", "aria-label": label },
        el("span", { class: "kg-tl-label", text: label }), lane));
    }
    if (bars.length) {
      const lane = el("div", { class: "kg-tl-lane kg-tl-bars" });
      bars.forEach((b, i) => lane.append(el("div", { class: `kg-tl-bar${b.critical ? " kg-critical" : ""}`, role: "img",
        "aria-label": `segment ${b.label}: ${b.start.toFixed(2)}–${b.end.toFixed(2)} s`,
        style: `left:${xOf(b.start)};width:${(100 * Math.max(0, b.end - b.start)) / duration()}%;top:${(i % 4) * 6}px;background:${b.colour}`,
        title: b.label })));
      rows.append(el("div", { class: "kg-tl-row", role: "group", "aria-label": "storyboard segments" },
        el("span", { class: "kg-tl-label", text: "storyboard" }), lane));
    }
  }

  function renderDocFields(): void {
    const m = D.meta(doc);
    if (document.activeElement !== fpsInput) fpsInput.value = String(m.fps);
    if (document.activeElement !== durationInput) durationInput.value = m.duration === null ? "" : String(m.duration * D.secondsPerUnit(m));
  }

  function refresh(): void { renderRuler(); renderRows(); renderPlayhead(); renderDocFields(); }

  // -- keys -------------------------------------------------------------------------
  function selectedIndices(track: D.Track): number[] {
    const sel = selection.get(track.id);
    return sel ? track.keys.flatMap((k, i) => (sel.has(k.time) ? [i] : [])) : [];
  }

  function editSelected(fn: (track: D.Track, indices: number[]) => D.Track["keys"] | null): boolean {
    let ok = true;
    const updates: [string, D.Track["keys"]][] = [];
    for (const track of D.tracks(doc)) {
      const idx = selectedIndices(track);
      if (!idx.length) continue;
      const keys = fn(track, idx);
      if (keys === null) { ok = false; break; }
      updates.push([track.id, keys]);
    }
    if (!ok || !updates.length) return false;
    doc.transact(() => {
      for (const [id, keys] of updates) {
        if (keys.length) D.writeItem(doc, "tracks", id, { keys }, studio.origin);
        else D.deleteItem(doc, "tracks", id, studio.origin);
      }
    }, studio.origin);
    return true;
  }

  function moveSelected(dtSeconds: number): void {
    const dt = dtSeconds / unit();
    const moved = new Map<string, Set<number>>();
    const ok = editSelected((track, idx) => {
      const out = moveKeys(track.keys, idx, dt);
      if (out) moved.set(track.id, new Set(idx.map((i) => track.keys[i]!.time + dt)));
      return out;
    });
    if (ok) { selection.clear(); moved.forEach((v, k) => selection.set(k, v)); }
    else studio.notify("keys not moved: a key would land on another key or before 0", "error");
    refresh();
  }

  function copySelected(): void {
    const perTrack = new Map<string, KeyClip>();
    let t0 = Infinity;
    for (const track of D.tracks(doc)) {
      const idx = selectedIndices(track);
      if (!idx.length) continue;
      t0 = Math.min(t0, track.start + track.keys[idx[0]!]!.time);
      perTrack.set(track.id, copyKeys(track.keys, idx));
    }
    // each track's clip keeps its offset from the earliest copied key
    for (const track of D.tracks(doc)) {
      const c = perTrack.get(track.id);
      const first = selectedIndices(track)[0];
      if (c && first !== undefined) {
        const shift = track.start + track.keys[first]!.time - t0;
        c.keys = c.keys.map((k) => ({ ...k, time: k.time + shift }));
      }
    }
    clip = perTrack.size ? { perTrack, t0 } : null;
    studio.notify(clip ? `copied keys of ${perTrack.size} track(s)` : "no keys selected to copy");
  }

  function pasteAtPlayhead(): void {
    if (!clip) { studio.notify("nothing to paste: copy keys first"); return; }
    const at = frameOf(studio.time.get(), fps()) / fps() / unit();
    const all = D.tracks(doc);
    doc.transact(() => {
      for (const [id, c] of clip!.perTrack) {
        const track = all.find((t) => t.id === id);
        if (track) D.writeItem(doc, "tracks", id, { keys: pasteKeys(track.keys, c, Math.max(0, at - track.start)) }, studio.origin);
      }
    }, studio.origin);
    refresh();
  }

  function insertKeys(): void {
    const nodes = studio.selection.get();
    if (!nodes.length) { studio.notify("select a node to key its transform", "error"); return; }
    for (const id of nodes) D.insertKeys(doc, id, studio.time.get(), studio.origin);
    refresh();
  }

  // -- pointer: scrub, select, drag, box ---------------------------------------------
  let drag: { kind: "scrub" | "keys" | "box"; x0: number; y0: number; moved: boolean; t0: number } | null = null;

  lanes.addEventListener("pointerdown", (ev) => {
    const target = ev.target as HTMLElement;
    lanes.setPointerCapture?.(ev.pointerId);
    if (target.classList.contains("kg-tl-key")) {
      const id = target.dataset.track!, t = Number(target.dataset.time);
      const sel = selection.get(id);
      if (!sel?.has(t)) {
        if (!ev.shiftKey) selection.clear();
        selection.set(id, new Set([...(selection.get(id) ?? []), t]));
      } else if (ev.shiftKey) {
        sel.delete(t);
      }
      drag = { kind: "keys", x0: ev.clientX, y0: ev.clientY, moved: false, t0: secondsAt(ev.clientX) };
      renderRows();
    } else if (target === ruler || target.classList.contains("kg-tl-tick") || target === playhead) {
      drag = { kind: "scrub", x0: ev.clientX, y0: ev.clientY, moved: false, t0: 0 };
      studio.time.set(secondsAt(ev.clientX));
    } else {
      drag = { kind: "box", x0: ev.clientX, y0: ev.clientY, moved: false, t0: 0 };
    }
    ev.preventDefault();
  });
  lanes.addEventListener("pointermove", (ev) => {
    if (!drag) return;
    if (Math.abs(ev.clientX - drag.x0) + Math.abs(ev.clientY - drag.y0) > 3) drag.moved = true;
    if (drag.kind === "scrub") studio.time.set(secondsAt(ev.clientX));
    else if (drag.kind === "box" && drag.moved) {
      const r = inner.getBoundingClientRect();
      Object.assign(boxEl.style, { left: `${Math.min(ev.clientX, drag.x0) - r.left}px`, top: `${Math.min(ev.clientY, drag.y0) - r.top}px`,
        width: `${Math.abs(ev.clientX - drag.x0)}px`, height: `${Math.abs(ev.clientY - drag.y0)}px` });
      boxEl.hidden = false;
    } else if (drag.kind === "keys" && drag.moved) {
      const dx = secondsAt(ev.clientX) - drag.t0;
      for (const k of rows.querySelectorAll<HTMLElement>(".kg-tl-key[aria-pressed=true]")) k.style.transform = `translateX(${(dx / duration()) * rows.clientWidth}px)`;
    }
  });
  lanes.addEventListener("pointerup", (ev) => {
    const d = drag;
    drag = null;
    boxEl.hidden = true;
    if (!d) return;
    if (d.kind === "keys" && d.moved) {
      const dt = secondsAt(ev.clientX) - d.t0;
      if (Math.abs(dt) > 1e-9) moveSelected(dt); else { drawn = ""; renderRows(); }
    } else if (d.kind === "box") {
      if (!d.moved) { selection.clear(); studio.time.set(secondsAt(ev.clientX)); renderRows(); return; }
      const x0 = Math.min(d.x0, ev.clientX), x1 = Math.max(d.x0, ev.clientX);
      const y0 = Math.min(d.y0, ev.clientY), y1 = Math.max(d.y0, ev.clientY);
      if (!ev.shiftKey) selection.clear();
      for (const k of rows.querySelectorAll<HTMLElement>(".kg-tl-key")) {
        const r = k.getBoundingClientRect(), cx = r.left + r.width / 2, cy = r.top + r.height / 2;
        if (cx >= x0 && cx <= x1 && cy >= y0 && cy <= y1) {
          const id = k.dataset.track!;
          selection.set(id, new Set([...(selection.get(id) ?? []), Number(k.dataset.time)]));
        }
      }
      renderRows();
    }
  });

  // -- playback -----------------------------------------------------------------------
  let last = 0, raf = 0;
  function tick(now: number): void {
    if (!state.playing) return;
    const wall = last ? (now - last) / 1000 : 0;
    last = now;
    state = advance({ ...state, time: studio.time.get() }, { fps: fps(), rate, mode, range: range() }, wall, carry);
    studio.time.set(state.time);
    renderPlayhead();
    if (state.playing) raf = requestAnimationFrame(tick); else play(false);
  }
  function play(on: boolean): void {
    if (on === state.playing) return;
    cancelAnimationFrame(raf);
    if (on) {
      const [lo, hi] = range();
      let t = studio.time.get();
      if (mode === "once" && frameOf(t, fps()) >= frameOf(hi, fps())) t = lo;
      if (t < lo || t > hi) t = lo;
      studio.time.set(t);
      state = { ...initialState(t), playing: true };
      carry.value = 0;
      last = 0;
      raf = requestAnimationFrame(tick);
    } else {
      state = { ...state, playing: false };
    }
    playButton.setAttribute("aria-pressed", String(on));
    playButton.setAttribute("aria-label", on ? "Pause" : "Play");
    playButton.textContent = on ? "⏸" : "▶";
    renderPlayhead();
  }

  function settings() { return { fps: fps(), rate, mode, range: range() }; }

  playButton.addEventListener("click", () => play(!state.playing));
  loopSelect.addEventListener("change", () => { mode = loopSelect.value as LoopMode; });
  rateInput.addEventListener("change", () => {
    const v = Number(rateInput.value);
    if (Number.isFinite(v) && v !== 0) rate = v; else rateInput.value = String(rate);
  });
  const rangeChanged = () => {
    workRange = [startInput.value === "" ? null : Number(startInput.value), endInput.value === "" ? null : Number(endInput.value)];
    renderPlayhead();
  };
  startInput.addEventListener("change", rangeChanged);
  endInput.addEventListener("change", rangeChanged);
  interpSelect.addEventListener("change", () => {
    const v = interpSelect.value as Interpolation | "";
    if (v) editSelected((t, idx) => setInterpolation(t.keys, idx, v));
    interpSelect.value = "";
    refresh();
  });
  fpsInput.addEventListener("change", () => {
    try { D.setFrameRate(doc, Number(fpsInput.value), studio.origin); } catch (err) { studio.notify((err as Error).message, "error"); }
    refresh();
  });
  durationInput.addEventListener("change", () => {
    const v = durationInput.value === "" ? null : Number(durationInput.value);
    if (v !== null && !(v >= 0.001 && v <= 3600)) { studio.notify("duration: give 0.001 to 3600 seconds, or leave it empty for automatic", "error"); return; }
    const m = D.meta(doc);
    doc.transact(() => doc.getMap("meta").set("duration", v === null ? null : v / D.secondsPerUnit(m)), studio.origin);
  });
  insertButton.addEventListener("click", insertKeys);
  copyButton.addEventListener("click", copySelected);
  pasteButton.addEventListener("click", pasteAtPlayhead);
  deleteButton.addEventListener("click", () => { editSelected((t, idx) => deleteKeys(t.keys, idx)); selection.clear(); refresh(); });

  playhead.addEventListener("keydown", (ev) => {
    const f = fps();
    const moves: Record<string, number> = { ArrowLeft: -1, ArrowRight: 1, PageDown: -10, PageUp: 10, ArrowDown: -1, ArrowUp: 1 };
    if (ev.key in moves) studio.time.set(stepFrame(studio.time.get(), moves[ev.key]!, { ...settings(), range: [0, duration()] }));
    else if (ev.key === "Home") studio.time.set(0);
    else if (ev.key === "End") studio.time.set(frameOf(duration(), f) / f);
    else return;
    ev.preventDefault();
    ev.stopPropagation();
  });

  // capture phase: a key the timeline handles (Delete of selected keys) must not also
  // reach the workspace's shortcuts (Delete removes the selected nodes there)
  document.addEventListener("keydown", (ev) => {
    if (typing(ev.target) || ev.altKey || !root.isConnected || document.querySelector("dialog[open]")) return;
    const mod = ev.ctrlKey || ev.metaKey;
    const inTimeline = root.contains(document.activeElement);
    if (ev.target === playhead && ev.key !== " " && ev.key !== "i" && ev.key !== "I") return;
    // Space on a focused control is that control's own click
    const onControl = (ev.target as Element | null)?.closest?.("button,a,summary,[role=button],[role=treeitem],[role=menuitem]");
    let handled = true;
    if (ev.key === " " && !mod && !onControl) play(!state.playing);
    else if ((ev.key === "ArrowLeft" || ev.key === "ArrowRight") && !mod && !(ev.target as Element | null)?.closest?.("[role=menubar],[role=tree]")) {
      studio.time.set(stepFrame(studio.time.get(), ev.key === "ArrowLeft" ? -1 : 1, { ...settings(), range: [0, duration()] }));
    } else if ((ev.key === "i" || ev.key === "I") && !mod) insertKeys();
    else if (mod && ev.key === "c" && inTimeline) copySelected();
    else if (mod && ev.key === "v" && inTimeline) pasteAtPlayhead();
    else if ((ev.key === "Delete" || ev.key === "Backspace") && inTimeline) {
      editSelected((t, idx) => deleteKeys(t.keys, idx));
      selection.clear();
      refresh();
    } else handled = false;
    if (handled) { ev.preventDefault(); ev.stopImmediatePropagation(); }
  }, { capture: true });

  studio.time.subscribe(() => renderPlayhead());
  let pending = false;
  const schedule = () => {
    if (pending) return;
    pending = true;
    requestAnimationFrame(() => { pending = false; refresh(); });
  };
  for (const name of ["tracks", "increments", "paths", "meta", "nodes"]) doc.getMap(name).observeDeep(schedule);
  studio.sceneVersion.subscribe(schedule);
  new ResizeObserver(() => renderPlayhead()).observe(lanes);
  refresh();

  return {
    root, selection, range, duration, play, playing: () => state.playing, insertKeys, refresh,
    setSegmentBars(next) { bars = next; schedule(); },
  };
}
