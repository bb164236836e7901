/**
 * The render panel: settings (size in pixels, fps, shading, anti-aliasing samples
 * per pixel 1/4/16, frame range, fades in and out in frames, format, a background picture
 * or video for a matte), "Render" starts a server job
 * (`POST /api/projects/{id}/renders`) whose progress events
 * (`GET /api/renders/{job}/events`, Server-Sent Events read through `studio.api` so
 * the token goes along) drive a progress bar with frames done, frames per second and
 * time left; the job can be cancelled; the result plays in the page and downloads;
 * past renders are listed. "Preview" renders a quick 24-frame low-resolution loop
 * from the playhead and plays it in place.
 */

import type { Studio } from "../studio";
import * as D from "./docmodel";
import { el } from "./dom";
import { createMatteChooser } from "./matte";

export interface RenderJob {
  job: string; project?: string; state: "queued" | "running" | "done" | "failed" | "cancelled";
  frames_done: number; frames_total: number; fps?: number | null; eta?: number | null; error?: string | null;
  created?: number; settings?: Record<string, unknown>;
}

export const FINAL_STATES = new Set(["done", "failed", "cancelled"]);
export const SHADINGS = ["flat", "gouraud", "phong", "wireframe", "hidden-line"];

/** Parse the `data:` lines of a Server-Sent Events text chunk stream. Returns the
 * complete events' data and the unfinished rest. */
export function parseSse(buffer: string): { events: string[]; rest: string } {
  const events: string[] = [];
  const blocks = buffer.split(/\r?\n\r?\n/);
  const rest = blocks.pop() ?? "";
  for (const block of blocks) {
    const data = block.split(/\r?\n/).filter((l) => l.startsWith("data:")).map((l) => l.slice(5).trimStart());
    if (data.length) events.push(data.join("\n"));
  }
  return { events, rest };
}

export function progressText(j: RenderJob): string {
  const pct = j.frames_total ? Math.round((100 * j.frames_done) / j.frames_total) : 0;
  const parts = [`${j.state}`, `${j.frames_done}/${j.frames_total} frames (${pct} %)`];
  if (j.fps) parts.push(`${j.fps.toFixed(1)} frames/s`);
  if (j.eta !== null && j.eta !== undefined && j.state === "running") parts.push(`${Math.ceil(j.eta)} s left`);
  if (j.error) parts.push(j.error);
  return parts.join(" · ");
}

export function createRenderPanel(studio: Studio): { root: HTMLElement; refreshList(): Promise<void> } {
  const pid = encodeURIComponent(studio.projectId);
  const num = (label: string, value: number, step = "1") => el("input", { type: "number", "aria-label": label, value: String(value), step });
  const width = num("Width", 320), height = num("Height", 240), fps = num("Render fps", 24, "any");
  const first = num("First frame", 0), last = num("Last frame", 23);
  const fadeIn = num("Fade in (frames)", 0), fadeOut = num("Fade out (frames)", 0);
  const shading = el("select", { "aria-label": "Shading" }, ...SHADINGS.map((s) => el("option", { value: s, text: s, selected: s === "gouraud" })));
  const aa = el("select", { "aria-label": "Anti-aliasing" }, el("option", { value: "1", text: "off" }),
    el("option", { value: "4", text: "4×", selected: true }), el("option", { value: "16", text: "16×" }));
  const format = el("select", { "aria-label": "Format" }, el("option", { value: "mp4", text: "MP4" }),
    el("option", { value: "gif", text: "GIF" }), el("option", { value: "png", text: "PNG sequence" }));
  const renderButton = el("button", { type: "button", text: "Render" });
  const previewButton = el("button", { type: "button", text: "Preview" });
  const cancelButton = el("button", { type: "button", text: "Cancel render", disabled: true });
  const bar = el("progress", { max: "100", value: "0", "aria-label": "Render progress" });
  const barText = el("span", { role: "status", "aria-label": "Render status" });
  const result = el("div", { class: "kg-render-result", "aria-label": "Render result", role: "region" });
  const list = el("ul", { "aria-label": "Past renders" });
  const matte = createMatteChooser(studio);
  const field = (label: string, input: HTMLElement) => el("label", { class: "kg-field" }, el("span", { text: label }), input);
  const root = el("div", { class: "kg-render", role: "group", "aria-label": "Render settings" },
    el("div", { class: "kg-panel-row" }, field("W", width), field("H", height), field("fps", fps), field("shading", shading),
      field("AA", aa), field("format", format)),
    el("div", { class: "kg-panel-row" }, field("frames", first), last, field("fade in", fadeIn), field("fade out", fadeOut)),
    matte.root,
    el("div", { class: "kg-panel-row" }, renderButton, previewButton, cancelButton),
    el("div", { class: "kg-panel-row" }, bar, barText), result, list);

  let currentJob: string | null = null;

  function settings(preview: boolean): Record<string, unknown> {
    if (preview) {
      const m = D.meta(studio.doc);
      const f0 = Math.round(studio.time.get() * m.fps);
      return { size: [160, 120], fps: m.fps, shading: "gouraud", aa: 1, format: "gif", frames: [f0, f0 + 23], fade_in: 0, fade_out: 0,
        matte: matte.value() };
    }
    return { size: [Number(width.value), Number(height.value)], fps: Number(fps.value), shading: shading.value, aa: Number(aa.value),
      format: format.value, frames: first.value === "" || last.value === "" ? null : [Number(first.value), Number(last.value)],
      fade_in: Math.max(0, Math.round(Number(fadeIn.value) || 0)), fade_out: Math.max(0, Math.round(Number(fadeOut.value) || 0)),
      matte: matte.value() };
  }

  function show(j: RenderJob): void {
    bar.value = j.frames_total ? (100 * j.frames_done) / j.frames_total : 0;
    bar.setAttribute("aria-valuenow", String(Math.round(bar.value)));
    barText.textContent = progressText(j);
  }

  async function start(preview: boolean): Promise<void> {
    const r = await studio.api(`/api/projects/${pid}/renders`, { method: "POST", headers: { "Content-Type": "application/json" },
      body: JSON.stringify(settings(preview)) });
    const body = (await r.json().catch(() => ({}))) as { job?: string; error?: string };
    if (!r.ok || !body.job) { studio.notify(`render refused: ${body.error ?? `HTTP ${r.status}`}`, "error"); return; }
    currentJob = body.job;
    cancelButton.disabled = false;
    const final = await follow(body.job);
    cancelButton.disabled = true;
    currentJob = null;
    if (final?.state === "done") await showResult(final, preview);
    else if (final) studio.notify(`render ${final.state}${final.error ? `: ${final.error}` : ""}`, final.state === "failed" ? "error" : "info");
    await refreshList();
  }

  /** Read the job's events until a final state; falls back to polling the status. */
  async function follow(job: string): Promise<RenderJob | null> {
    let lastJob: RenderJob | null = null;
    try {
      const r = await studio.api(`/api/renders/${encodeURIComponent(job)}/events`);
      if (r.ok && r.body) {
        const reader = r.body.pipeThrough(new TextDecoderStream()).getReader();
        let buffer = "";
        for (;;) {
          const { value, done } = await reader.read();
          if (done) break;
          const parsed = parseSse(buffer + value);
          buffer = parsed.rest;
          for (const data of parsed.events) {
            try { lastJob = JSON.parse(data) as RenderJob; show(lastJob); } catch { /* a keep-alive or comment line */ }
          }
          if (lastJob && FINAL_STATES.has(lastJob.state)) { await reader.cancel().catch(() => undefined); return lastJob; }
        }
      }
    } catch { /* fall back to polling below */ }
    for (let i = 0; i < 3600; i++) {
      const r = await studio.api(`/api/renders/${encodeURIComponent(job)}`);
      if (!r.ok) return lastJob;
      lastJob = (await r.json()) as RenderJob;
      show(lastJob);
      if (FINAL_STATES.has(lastJob.state)) return lastJob;
      await new Promise((ok) => setTimeout(ok, 500));
    }
    return lastJob;
  }

  async function showResult(j: RenderJob, preview: boolean): Promise<void> {
    const r = await studio.api(`/api/renders/${encodeURIComponent(j.job)}/result`);
    if (!r.ok) { studio.notify(`render result: HTTP ${r.status}`, "error"); return; }
    const blob = await r.blob();
    const url = URL.createObjectURL(blob);
    const kind = blob.type || "";
    const fmt = String((j.settings?.format as string | undefined) ?? (kind.includes("gif") ? "gif" : kind.includes("zip") ? "png" : "mp4"));
    result.replaceChildren();
    if (fmt === "mp4") result.append(el("video", { src: url, controls: true, loop: true, autoplay: true, muted: true, "aria-label": "Rendered video" }));
    else if (fmt === "gif") result.append(el("img", { src: url, alt: preview ? "Preview loop" : "Rendered animation" }));
    const ext = fmt === "png" ? "zip" : fmt;
    result.append(el("a", { href: url, download: `${studio.projectId}-${j.job}.${ext}`, text: `Download ${ext.toUpperCase()}` }));
  }

  async function refreshList(): Promise<void> {
    try {
      const r = await studio.api(`/api/projects/${pid}/renders`);
      if (!r.ok) return;
      const jobs = (await r.json()) as RenderJob[];
      list.replaceChildren(...jobs.map((j) => {
        const item = el("li", { text: `${j.job} · ${progressText(j)} ` });
        if (j.state === "done") {
          const open = el("button", { type: "button", text: "Show", "aria-label": `Show render ${j.job}` });
          open.addEventListener("click", () => void showResult(j, false));
          item.append(open);
        }
        return item;
      }));
    } catch { /* the list is optional: the server may not offer renders */ }
  }

  renderButton.addEventListener("click", () => void start(false));
  previewButton.addEventListener("click", () => void start(true));
  cancelButton.addEventListener("click", () => {
    if (currentJob) void studio.api(`/api/renders/${encodeURIComponent(currentJob)}/cancel`, { method: "POST" });
  });
  // list past renders once the panel is first shown (not before: the page may never need them)
  const seen = new IntersectionObserver((entries) => {
    if (entries.some((e) => e.isIntersecting)) { seen.disconnect(); void refreshList(); void matte.refresh(); }
  });
  seen.observe(list);
  return { root, refreshList };
}
