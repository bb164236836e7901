/**
 * The properties panel's "Texture" section of a mesh node: a picture (one of the
 * project's PNG/JPEG assets, shown as a thumbnail, or one uploaded here, or none)
 * mapped onto the mesh by its natural texture coordinates, with wrap, filter and
 * scale (repeats across the mesh). It writes the node's `material.texture`:
 * `{asset, wrap, filter, scale}` (docs/studio.md); the server builds the mesh with
 * texture coordinates and the glb carries the image. The surface's colour is the
 * texture's × the material colour, so the first texture a material gets sets its
 * colour to white (the picture as it is); the Colour field tints it after.
 */
import type { Studio } from "../studio";
import { readNode, setFields, type Material } from "../doc/nodes";
import { labelled } from "./dom";

export const TEXTURE_EXTENSIONS = [".png", ".jpg", ".jpeg"];
export const WRAPS = ["repeat", "clamp"] as const;
export const FILTERS = ["mipmap", "linear", "nearest"] as const;

export interface TextureField {
  asset: string;
  wrap?: (typeof WRAPS)[number];
  filter?: (typeof FILTERS)[number];
  scale?: [number, number];
}
export type TexturedMaterial = Material & { texture?: TextureField | null };

/** A picture asset of the project (GET /api/projects/{id}/assets). */
export interface PictureAsset { asset: string; name: string; kind?: string; width?: number; height?: number }

/** Can a file of this name be a texture (by its extension)? */
export function isTextureFile(name: string): boolean {
  const dot = name.lastIndexOf(".");
  return dot > 0 && TEXTURE_EXTENSIONS.includes(name.slice(dot).toLowerCase());
}

/** The project's pictures (videos and meshes are not textures), in the listing's order. */
export function pictureAssets(assets: PictureAsset[]): PictureAsset[] {
  return assets.filter((a) => a.kind === "image");
}

/** The texture of a material with every field filled (defaults: repeat, mipmap, 1 × 1), or null. */
export function textureOf(material: TexturedMaterial | null | undefined): Required<TextureField> | null {
  const t = material?.texture;
  if (!t || typeof t !== "object" || typeof t.asset !== "string") return null;
  const scale = Array.isArray(t.scale) && t.scale.length === 2 && t.scale.every((x) => typeof x === "number" && Number.isFinite(x))
    ? [t.scale[0], t.scale[1]] as [number, number] : [1, 1] as [number, number];
  return {
    asset: t.asset,
    wrap: WRAPS.includes(t.wrap as never) ? t.wrap as TextureField["wrap"] & string : "repeat",
    filter: FILTERS.includes(t.filter as never) ? t.filter as TextureField["filter"] & string : "mipmap",
    scale,
  };
}

/** The material with its texture changed (`patch` null: removed). The first texture
 * of a material makes its colour white, so the picture shows as it is. */
export function withTexture(material: TexturedMaterial | null, patch: Partial<TextureField> | null): TexturedMaterial | null {
  const m: TexturedMaterial = { ...(material ?? {}) };
  if (patch === null) {
    delete m.texture;
    return Object.keys(m).length ? m : null;
  }
  const old = textureOf(m);
  const asset = patch.asset ?? old?.asset;
  if (!asset) return material;
  if (!old) m.color = [1, 1, 1];
  m.texture = { ...(old ?? { wrap: "repeat", filter: "mipmap", scale: [1, 1] }), ...patch, asset };
  return m;
}

export function installTexture(studio: Studio): void {
  const pid = encodeURIComponent(studio.projectId);
  let pictures: PictureAsset[] = [];
  let listed = 0;            // when the listing was last fetched (ms), 0: never
  let listing: Promise<void> | null = null;
  const thumbs = new Map<string, Promise<string | null>>();

  const write = (nodeId: string, patch: Partial<TextureField> | null) => {
    const material = (readNode(studio.doc, nodeId)?.material ?? null) as TexturedMaterial | null;
    setFields(studio.doc, nodeId, { material: withTexture(material, patch) as Material | null }, studio.origin);
  };

  function refresh(force = false): Promise<void> {
    if (listing) return listing;
    if (!force && listed && Date.now() - listed < 10_000) return Promise.resolve();
    listing = (async () => {
      try {
        const r = await studio.api(`/api/projects/${pid}/assets`);
        if (r.ok) pictures = pictureAssets((await r.json()) as PictureAsset[]);
        listed = Date.now();
      } catch {
        // offline: the choices stay as they were, asked again on the next render
      } finally {
        listing = null;
      }
    })();
    return listing;
  }

  function thumbnail(asset: string): Promise<string | null> {
    let url = thumbs.get(asset);
    if (!url) {
      url = studio.api(`/api/projects/${pid}/assets/${asset}/thumbnail.png`)
        .then(async (r) => (r.ok ? URL.createObjectURL(await r.blob()) : null))
        .catch(() => { thumbs.delete(asset); return null; });
      thumbs.set(asset, url);
    }
    return url;
  }

  async function upload(nodeId: string, file: File) {
    if (!isTextureFile(file.name)) {
      studio.notify(`${file.name}: a texture is a picture (${TEXTURE_EXTENSIONS.join(", ")})`, "error");
      return;
    }
    let r: Response;
    try {
      r = await studio.api(`/api/projects/${pid}/assets?name=${encodeURIComponent(file.name)}`, { method: "POST", body: file });
    } catch {
      studio.notify(`${file.name}: the upload failed (no connection to the server)`, "error");
      return;
    }
    const body = (await r.json().catch(() => ({}))) as { asset?: string; kind?: string; error?: string };
    if (!r.ok || !body.asset) {
      studio.notify(`texture refused: ${body.error ?? `HTTP ${r.status}`}`, "error");
      return;
    }
    await refresh(true);
    write(nodeId, { asset: body.asset });
    studio.notify(`Texture ${file.name} on ${readNode(studio.doc, nodeId)?.name ?? nodeId}`);
  }

  studio.properties.addSection("Texture", (nodeId, el) => {
    const node = readNode(studio.doc, nodeId);
    if (!node || node.kind !== "mesh") { el.hidden = true; return; }
    el.setAttribute("role", "group");
    const current = textureOf(node.material as TexturedMaterial | null);

    const picture = document.createElement("select");
    picture.setAttribute("aria-label", "Texture picture");
    const fill = () => {
      const options = [new Option("none", "", false, !current)];
      for (const p of pictures) {
        const size = p.width && p.height ? ` (${p.width}×${p.height})` : "";
        options.push(new Option(`${p.name}${size}`, p.asset, false, p.asset === current?.asset));
      }
      if (current && !pictures.some((p) => p.asset === current.asset)) {
        options.push(new Option(`picture ${current.asset.slice(0, 12)}…`, current.asset, false, true));
      }
      picture.replaceChildren(...options);
      picture.value = current?.asset ?? "";
    };
    fill();
    picture.addEventListener("change", () => write(nodeId, picture.value ? { asset: picture.value } : null));

    const file = document.createElement("input");
    file.type = "file";
    file.accept = TEXTURE_EXTENSIONS.join(",");
    file.setAttribute("aria-label", "Upload texture picture");
    file.addEventListener("change", () => {
      const f = file.files?.[0];
      file.value = "";
      if (f) void upload(nodeId, f);
    });

    const thumb = document.createElement("img");
    thumb.alt = "Texture thumbnail";
    thumb.width = 48;
    thumb.height = 48;
    thumb.hidden = true;
    if (current) {
      void thumbnail(current.asset).then((url) => {
        if (url) { thumb.src = url; thumb.hidden = false; thumb.dataset.asset = current.asset; }
      });
    }
    el.append(labelled("Picture", picture), thumb, labelled("Upload", file));

    if (current) {
      const choice = <T extends string>(label: string, options: readonly T[], value: T, set: (v: T) => void) => {
        const select = document.createElement("select");
        select.setAttribute("aria-label", label);
        select.replaceChildren(...options.map((o) => new Option(o, o, false, o === value)));
        select.value = value;
        select.addEventListener("change", () => set(select.value as T));
        return select;
      };
      const scale = (axis: 0 | 1) => {
        const input = document.createElement("input");
        input.type = "number";
        input.step = "0.5";
        input.min = "-1000";
        input.max = "1000";
        input.value = String(current.scale[axis]);
        input.setAttribute("aria-label", `Texture scale ${axis ? "V" : "U"}`);
        input.addEventListener("change", () => {
          const v = input.valueAsNumber;
          if (!Number.isFinite(v)) return;
          const next: [number, number] = [...current.scale];
          next[axis] = v;
          write(nodeId, { scale: next });
        });
        return input;
      };
      el.append(
        labelled("Wrap", choice("Texture wrap", WRAPS, current.wrap, (wrap) => write(nodeId, { wrap }))),
        labelled("Filter", choice("Texture filter", FILTERS, current.filter, (filter) => write(nodeId, { filter }))),
        labelled("Scale U", scale(0)), labelled("Scale V", scale(1)));
    }
    // the listing may be stale: fetched again now and then, the choices refilled in place
    void refresh().then(() => { if (picture.isConnected) fill(); });
  });
}
