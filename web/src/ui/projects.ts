/** The project list at `/`: open, new from a template, duplicate, delete. */
import { apiJson } from "../api";
import { h } from "./dom";

interface ProjectEntry { id: string; name: string; created: number; updated: number; bytes: number }

const TEMPLATES: [value: string, label: string][] = [["empty", "Empty"], ["vase", "Vase"], ["luxo", "Luxo lamp"]];

export function showProjectList(root: HTMLElement): void {
  document.title = "kinegraph studio — projects";
  const status = h("p", { role: "status", class: "list-status" });
  const list = h("ul", { class: "project-list", "aria-label": "Projects" });
  const name = h("input", { type: "text", "aria-label": "New project name", placeholder: "untitled", maxlength: 200 });
  const template = h("select", { "aria-label": "Template" },
    ...TEMPLATES.map(([value, label]) => h("option", { value, text: label })));
  const create = h("button", { type: "submit", text: "Create project" });
  const form = h("form", { class: "new-project", "aria-label": "New project" }, name, template, create);

  form.addEventListener("submit", async (e) => {
    e.preventDefault();
    try {
      const { id } = await apiJson<{ id: string }>("/api/projects", "POST",
        { name: name.value.trim() || "untitled", template: template.value });
      location.assign(`/p/${id}`);
    } catch (err) {
      status.textContent = (err as Error).message;
    }
  });

  async function refresh() {
    let projects: ProjectEntry[];
    try {
      projects = await apiJson<ProjectEntry[]>("/api/projects");
    } catch (err) {
      status.textContent = `Could not list the projects: ${(err as Error).message}`;
      return;
    }
    list.replaceChildren(...projects.map(row));
    status.textContent = projects.length ? `${projects.length} project(s)` : "No projects yet: create one above.";
  }

  function row(p: ProjectEntry): HTMLElement {
    const when = new Date(p.updated * 1000).toLocaleString();
    const act = (label: string, fn: () => Promise<void>) => h("button", {
      type: "button", "aria-label": `${label} ${p.name}`, text: label,
      onclick: () => { fn().catch((err: Error) => { status.textContent = err.message; }); },
    });
    return h("li", { class: "project" },
      h("a", { href: `/p/${encodeURIComponent(p.id)}`, class: "project-name", text: p.name }),
      h("span", { class: "project-when", text: `edited ${when}` }),
      act("Duplicate", async () => { await apiJson(`/api/projects/${p.id}/duplicate`, "POST", {}); await refresh(); }),
      act("Delete", async () => {
        if (!confirm(`Move “${p.name}” to the trash?`)) return;
        await apiJson(`/api/projects/${p.id}`, "DELETE");
        await refresh();
      }));
  }

  root.replaceChildren(h("main", { class: "projects-page" },
    h("h1", { text: "kinegraph studio" }), form, h("h2", { text: "Projects" }), status, list));
  void refresh();
}
