/** Modal dialogs: the one-time "who are you" question and a simple information box. */
import { PALETTE, randomColor, storeUser, type UserInfo } from "../collab/presence";
import { h } from "./dom";

/** Asks for a name and colour once; remembers them in localStorage. */
export function askUser(done: (user: UserInfo) => void): void {
  const name = h("input", { type: "text", "aria-label": "Your name", maxlength: 60, required: true, placeholder: "e.g. Ada" });
  const color = h("input", { type: "color", "aria-label": "Your colour", value: randomColor() });
  const ok = h("button", { type: "submit", text: "Start" });
  const form = h("form", { method: "dialog" }, h("h2", { text: "Who is working here?" }),
    h("p", { text: "Others in this project see your name and colour." }),
    h("label", {}, "Name ", name), h("label", {}, " Colour ", color), h("p", {}, ok));
  const dialog = h("dialog", { "aria-label": "Who is working here?" }, form);
  form.addEventListener("submit", (e) => {
    e.preventDefault();
    const user = { name: name.value.trim() || "Guest", color: /^#[0-9a-f]{6}$/i.test(color.value) ? color.value : PALETTE[0] };
    storeUser(user);
    dialog.close();
    dialog.remove();
    done(user);
  });
  document.body.append(dialog);
  dialog.showModal();
  name.focus();
}

/** An information box with a title and lines of text. */
export function showInfo(title: string, lines: string[]): void {
  const close = h("button", { type: "submit", text: "Close" });
  const dialog = h("dialog", { "aria-label": title },
    h("form", { method: "dialog" }, h("h2", { text: title }), ...lines.map((l) => h("p", { text: l })), close));
  dialog.addEventListener("close", () => dialog.remove());
  document.body.append(dialog);
  dialog.showModal();
}
