/** Small DOM helpers of the animation panels (element creation, styles once). */

type Attrs = Record<string, string | number | boolean | null | undefined>;

export function el<K extends keyof HTMLElementTagNameMap>(tag: K, attrs: Attrs = {},
  ...children: (Node | string | null | undefined)[]): HTMLElementTagNameMap[K] {
  const node = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (v === null || v === undefined || v === false) continue;
    if (k === "text") node.textContent = String(v);
    else node.setAttribute(k, v === true ? "" : String(v));
  }
  for (const c of children) if (c !== null && c !== undefined) node.append(c);
  return node;
}

export const SVG_NS = "http://www.w3.org/2000/svg";

export function svg<K extends keyof SVGElementTagNameMap>(tag: K, attrs: Attrs = {}): SVGElementTagNameMap[K] {
  const node = document.createElementNS(SVG_NS, tag);
  for (const [k, v] of Object.entries(attrs)) if (v !== null && v !== undefined && v !== false) node.setAttribute(k, String(v));
  return node;
}

/** True when keys typed go to a text field (the timeline's shortcuts stay off then). */
export function typing(target: EventTarget | null): boolean {
  const t = target as HTMLElement | null;
  return !!t && (t.isContentEditable || ["INPUT", "TEXTAREA", "SELECT"].includes(t.tagName));
}

const injected = new Set<string>();

/** Add a stylesheet once per id. */
export function style(id: string, css: string): void {
  if (injected.has(id)) return;
  injected.add(id);
  document.head.append(el("style", { "data-kg": id }, css));
}

/** A labelled number field. */
export function numberField(label: string, value: number, onChange: (v: number) => void,
  opts: { step?: number; min?: number; max?: number } = {}): HTMLLabelElement {
  const input = el("input", { type: "number", "aria-label": label, value: String(value),
    step: opts.step ?? "any", min: opts.min, max: opts.max });
  input.addEventListener("change", () => {
    const v = Number(input.value);
    if (Number.isFinite(v)) onChange(v);
  });
  return el("label", { class: "kg-field" }, el("span", { text: label }), input);
}
