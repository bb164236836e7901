/**
 * The render panel's "Background (matte)": a picture or video the film's frames are
 * composited over where nothing is drawn (the render job's `matte`, an asset's
 * SHA-256). The user uploads one (`POST /api/projects/{id}/assets?name=FILE`: PNG, JPEG,
 * MP4, WebM, QuickTime), picks one of the project's pictures and videos, or none; a
 * small thumbnail (`GET …/assets/{asset}/thumbnail.png`) shows the one chosen.
 */

import type { Studio } from "../studio";
import { el } from "./dom";

export interface AssetEntry { asset: string; name: string; kind?: string; format?: string; width?: number; height?: number }

export const MATTE_EXTENSIONS = [".png", ".jpg", ".jpeg", ".mp4", ".webm", ".mov"];

/** Can a file of this name be a matte (by its extension)? */
export function isMatteFile(name: string): boolean {
  const dot = name.lastIndexOf(".");
  return dot > 0 && MATTE_EXTENSIONS.includes(name.slice(dot).toLowerCase());
}

/** The project's pictures and videos, in the listing's order (newest first). */
export function matteAssets(assets: AssetEntry[]): AssetEntry[] {
  return assets.filter((a) => a.kind === "image" || a.kind === "video");
}

/** How the chooser names an asset: "sky.png (picture, 640×360)". */
export function matteLabel(a: AssetEntry): string {
  const size = a.width && a.height ? `, ${a.width}×${a.height}` : "";
  return `${a.name} (${a.kind === "video" ? "video" : "picture"}${size})`;
}

export interface MatteChooser { root: HTMLElement; value(): string | null; refresh(): Promise<void> }

export function createMatteChooser(studio: Studio): MatteChooser {
  const pid = encodeURIComponent(studio.projectId);
  const select = el("select", { "aria-label": "Matte" }, el("option", { value: "", text: "none" }));
  const file = el("input", { type: "file", accept: MATTE_EXTENSIONS.join(","), "aria-label": "Upload matte picture or video" });
  const thumb = el("img", { alt: "Matte thumbnail", width: 48, height: 36, hidden: true, class: "kg-matte-thumb" });
  const root = el("fieldset", { class: "kg-panel-row", role: "group", "aria-label": "Background (matte)" },
    el("legend", { text: "Background (matte)" }), select, file, thumb);
  let thumbUrl: string | null = null;

  async function showThumb(): Promise<void> {
    const asset = select.value;
    if (thumbUrl) { URL.revokeObjectURL(thumbUrl); thumbUrl = null; }
    if (!asset) { thumb.hidden = true; thumb.removeAttribute("src"); thumb.removeAttribute("data-asset"); return; }
    const r = await studio.api(`/api/projects/${pid}/assets/${asset}/thumbnail.png`);
    if (!r.ok || select.value !== asset) return;
    thumbUrl = URL.createObjectURL(await r.blob());
    thumb.src = thumbUrl;
    thumb.setAttribute("data-asset", asset);
    thumb.hidden = false;
  }

  async function refresh(keep: string | null = select.value || null): Promise<void> {
    const r = await studio.api(`/api/projects/${pid}/assets`);
    if (!r.ok) return;
    const found = matteAssets((await r.json()) as AssetEntry[]);
    select.replaceChildren(el("option", { value: "", text: "none" }),
      ...found.map((a) => el("option", { value: a.asset, text: matteLabel(a), selected: a.asset === keep })));
    if (!found.some((a) => a.asset === keep)) select.value = "";
    await showThumb();
  }

  file.addEventListener("change", () => void (async () => {
    const f = file.files?.[0];
    if (!f) return;
    if (!isMatteFile(f.name)) { studio.notify(`${f.name}: a matte is a picture (.png, .jpg) or a video (.mp4, .webm, .mov)`, "error"); return; }
    const r = await studio.api(`/api/projects/${pid}/assets?name=${encodeURIComponent(f.name)}`, { method: "POST", body: f });
    const body = (await r.json().catch(() => ({}))) as { asset?: string; error?: string };
    file.value = "";
    if (!r.ok || !body.asset) { studio.notify(`matte refused: ${body.error ?? `HTTP ${r.status}`}`, "error"); return; }
    await refresh(body.asset);
  })());
  select.addEventListener("change", () => void showThumb());
  return { root, value: () => select.value || null, refresh: () => refresh() };
}
