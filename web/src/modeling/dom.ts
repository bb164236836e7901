/** Small DOM helpers of the modeling panels: every control gets an accessible name. */

export function button(label: string, action: () => void, title?: string): HTMLButtonElement {
  const b = document.createElement("button");
  b.type = "button";
  b.textContent = label;
  if (title) b.title = title;
  b.addEventListener("click", () => action());
  return b;
}

export function field(type: string, attrs: Record<string, string> = {}): HTMLInputElement {
  const input = document.createElement("input");
  input.type = type;
  for (const [k, v] of Object.entries(attrs)) input.setAttribute(k, v);
  return input;
}

/** A label element wrapping `control`, so the control's accessible name is `text`. */
export function labelled(text: string, control: HTMLElement): HTMLLabelElement {
  const label = document.createElement("label");
  label.className = "kg-field";
  const span = document.createElement("span");
  span.textContent = text;
  label.append(span, control);
  return label;
}

export function element<K extends keyof HTMLElementTagNameMap>(tag: K, text?: string, className?: string): HTMLElementTagNameMap[K] {
  const el = document.createElement(tag);
  if (text !== undefined) el.textContent = text;
  if (className) el.className = className;
  return el;
}
