/**
 * The properties panel of the selected node: name, build error (from `status.errors`),
 * transform (translation, rotation as XYZ Euler degrees, scale), material (colour,
 * specular, opacity), the recipe's parameters, camera and light fields, then the
 * sections feature modules add. A field writes the document when it changes (Enter or
 * leaving it); a re-render (a remote edit, a new build error) keeps the focused field
 * and what was typed into it.
 */
import * as THREE from "three";
import { nodesMap, readNode, setFields, type Material, type NodeData, type Vec3 } from "../doc/nodes";
import { RECIPE_FIELDS, type Recipe } from "../doc/recipes";
import { errors, statusMap } from "../doc/status";
import { eulerDegreesToQuat, quatToEulerDegrees, round } from "../doc/transform";
import type { Workspace } from "../workspace";
import { h } from "./dom";

type Section = { title: string; render: (id: string, el: HTMLElement) => void };

function numberInput(label: string, value: number, commit: (v: number) => void, opts: { min?: number; max?: number; step?: number } = {}): HTMLInputElement {
  const input = h("input", { type: "number", "aria-label": label, value: String(round(value)), step: opts.step ?? "any", min: opts.min, max: opts.max });
  input.addEventListener("change", () => {
    const v = input.valueAsNumber;
    if (Number.isFinite(v)) commit(v);
  });
  return input;
}

function field(label: string, control: HTMLElement): HTMLElement {
  return h("label", {}, h("span", { text: label }), control);
}

function vector(label: string, values: number[], commit: (v: Vec3) => void, step = 0.1): HTMLElement {
  const axes = ["X", "Y", "Z"];
  const current = [...values] as Vec3;
  const inputs = axes.map((axis, i) => numberInput(`${label} ${axis}`, values[i], (v) => {
    current[i] = v;
    commit([...current] as Vec3);
  }, { step }));
  return h("div", { class: "field-row" }, h("span", { text: label }), h("div", { class: "vec", role: "group", "aria-label": label }, ...inputs));
}

const toHex = (c: number[] | undefined) => `#${new THREE.Color().setRGB(...((c ?? [0.8, 0.8, 0.8]) as Vec3), THREE.SRGBColorSpace).getHexString()}`;
function fromHex(hex: string): Vec3 {
  const c = new THREE.Color(hex);
  const srgb = c.getRGB(new THREE.Color(), THREE.SRGBColorSpace);
  return [srgb.r, srgb.g, srgb.b].map((x) => Math.round(x * 1000) / 1000) as Vec3;
}

export function installProperties(ws: Workspace, sections: Section[]): void {
  const { studio } = ws;
  const { doc } = studio;
  let body: HTMLElement | null = null;

  const write = (id: string, fields: Parameters<typeof setFields>[2]) => setFields(doc, id, fields, studio.origin);

  function transformSection(n: NodeData): HTMLElement {
    return h("fieldset", {}, h("legend", { text: "Transform" }),
      vector("Translation", n.translation, (v) => write(n.id, { translation: v })),
      vector("Rotation (°)", quatToEulerDegrees(n.rotation), (v) => write(n.id, { rotation: eulerDegreesToQuat(v) }), 5),
      vector("Scale", n.scale, (v) => write(n.id, { scale: v })));
  }

  function materialSection(n: NodeData): HTMLElement {
    const m: Material = n.material ?? {};
    const set = (patch: Material) => write(n.id, { material: { ...m, ...patch } });
    const color = h("input", { type: "color", "aria-label": "Colour", value: toHex(m.color) });
    color.addEventListener("change", () => set({ color: fromHex(color.value) }));
    return h("fieldset", {}, h("legend", { text: "Material" }),
      field("Colour", color),
      field("Specular", numberInput("Specular", m.specular ?? 0.5, (v) => set({ specular: v }), { min: 0, max: 10, step: 0.1 })),
      field("Opacity", numberInput("Opacity", m.opacity ?? 1, (v) => set({ opacity: v }), { min: 0, max: 1, step: 0.05 })),
      n.material ? h("button", { type: "button", text: "Inherit material", onclick: () => write(n.id, { material: null }) }) : null);
  }

  function recipeSection(n: NodeData, recipe: Recipe): HTMLElement {
    const set = (key: string, value: unknown) => write(n.id, { recipe: { ...recipe, [key]: value } });
    const rows = (RECIPE_FIELDS[recipe.type] ?? []).map((f) => {
      const value = recipe[f.key] ?? f.default;
      if (f.kind === "vector3") return vector(f.label, value as number[], (v) => set(f.key, v), f.step);
      if (f.kind === "boolean") {
        const box = h("input", { type: "checkbox", "aria-label": f.label, checked: Boolean(value) });
        box.addEventListener("change", () => set(f.key, box.checked));
        return field(f.label, box);
      }
      return field(f.label, numberInput(f.label, Number(value), (v) => set(f.key, f.kind === "integer" ? Math.round(v) : v), f));
    });
    return h("fieldset", {}, h("legend", { text: `Recipe: ${recipe.type}` }), ...rows);
  }

  function cameraSection(n: NodeData): HTMLElement {
    const cam = n.camera;
    return h("fieldset", {}, h("legend", { text: "Camera" }),
      field("Field of view (°)", numberInput("Field of view", Number(cam.fov ?? 40), (v) => write(n.id, { camera: { ...cam, fov: v } }), { min: 1, max: 179, step: 1 })),
      vector("Target", (cam.target as number[]) ?? [0, 0, 0], (v) => write(n.id, { camera: { ...cam, target: v } })));
  }

  function lightSection(n: NodeData): HTMLElement {
    const light = n.light;
    const type = h("select", { "aria-label": "Light type" },
      ...["ambient", "directional", "point", "spot"].map((t) => h("option", { value: t, text: t, selected: (light.type ?? "directional") === t })));
    type.addEventListener("change", () => write(n.id, { light: { ...light, type: type.value } }));
    const color = h("input", { type: "color", "aria-label": "Light colour", value: toHex(light.color as number[] | undefined ?? [1, 1, 1]) });
    color.addEventListener("change", () => write(n.id, { light: { ...light, color: fromHex(color.value) } }));
    return h("fieldset", {}, h("legend", { text: "Light" }), field("Type", type), field("Colour", color),
      field("Intensity", numberInput("Intensity", Number(light.intensity ?? 1), (v) => write(n.id, { light: { ...light, intensity: v } }), { min: 0, step: 0.1 })));
  }

  function render() {
    if (!body) return;
    // the field being edited keeps its focus and what the user typed across a re-render
    const active = document.activeElement as HTMLInputElement | null;
    const focused = active && body.contains(active) && active !== body && active.getAttribute("aria-label")
      ? { label: active.getAttribute("aria-label") as string, value: active.value, typed: active.dataset.typed === "1" } : null;
    build();
    if (focused) {
      const again = body.querySelector<HTMLInputElement>(`[aria-label="${CSS.escape(focused.label)}"]`);
      if (again) {
        if (focused.typed) { again.value = focused.value; again.dataset.typed = "1"; }
        again.focus();
      }
    }
  }

  function build() {
    if (!body) return;
    const ids = studio.selection.get();
    const n = ids.length ? readNode(doc, ids[0]) : undefined;
    if (!n) {
      body.replaceChildren(h("p", { class: "hint", text: ids.length ? "" : "Select a node to see its properties." }));
      return;
    }
    const error = errors(doc)[n.id];
    const name = h("input", { type: "text", "aria-label": "Name", value: n.name, maxlength: 200 });
    name.addEventListener("change", () => { if (name.value.trim()) write(n.id, { name: name.value.trim() }); });
    const parts: (HTMLElement | null)[] = [
      field("Name", name),
      h("p", { class: "kind", text: ids.length > 1 ? `${n.kind} (and ${ids.length - 1} more selected)` : n.kind }),
      error ? h("p", { class: "node-error", role: "alert", "aria-label": `Build error: ${error}`, text: `⚠ ${error}` }) : null,
      transformSection(n),
      n.kind === "mesh" || n.kind === "group" || n.kind === "instance" ? materialSection(n) : null,
      n.recipe ? recipeSection(n, n.recipe) : null,
      n.kind === "camera" ? cameraSection(n) : null,
      n.kind === "light" ? lightSection(n) : null,
    ];
    for (const s of sections) {
      const el = h("fieldset", { "aria-label": s.title }, h("legend", { text: s.title }));
      try {
        s.render(n.id, el);
      } catch (err) {
        el.append(h("p", { class: "node-error", text: `${s.title}: ${(err as Error).message}` }));
      }
      parts.push(el);
    }
    body.replaceChildren(...parts.filter((p): p is HTMLElement => p !== null));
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

  studio.panels.register("properties", "Properties", (el) => {
    body = h("div", { class: "props" });
    // typed but not yet committed (Enter or leaving the field commits and clears it)
    body.addEventListener("input", (e) => { (e.target as HTMLElement).dataset.typed = "1"; });
    body.addEventListener("change", (e) => { delete (e.target as HTMLElement).dataset.typed; });
    el.append(body);
    render();
  }, "right");
}
