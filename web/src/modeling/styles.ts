/** The modeling panels' look, added once to the page (the workspace's own
 * stylesheet belongs to the shell; these rules only touch kg-* classes). */

const CSS = `
.kg-lathe canvas { width: 100%; max-width: 320px; aspect-ratio: 1; display: block; touch-action: none; }
.kg-lathe-others { min-height: 1.2em; margin: 0.2em 0; font-size: 12px; color: #555; }
.kg-lathe-title { margin: 0.2em 0 0.4em; font-weight: 600; }
.kg-lathe-fields { display: grid; gap: 0.25em; margin: 0.5em 0; }
.kg-field { display: flex; justify-content: space-between; align-items: center; gap: 0.5em; }
.kg-field input { width: 6em; }
.kg-lathe-message { min-height: 1.2em; margin: 0.3em 0; }
.kg-error, .kg-polygons-errors { color: #b3261e; }
.kg-polygons table { border-collapse: collapse; margin: 0.3em 0; font-size: 12px; }
.kg-polygons caption { text-align: left; font-weight: 600; }
.kg-polygons input[type="number"] { width: 4.4em; }
.kg-polygons input[type="text"] { width: 6.5em; }
.kg-polygons input[type="color"] { width: 2.4em; padding: 0; }
.kg-polygons tr.kg-invalid td { background: #ffe1df; }
.kg-polygons tr.kg-invalid input { border-color: #d1242f; }
.kg-polygons-errors p { margin: 0.2em 0; }
.kg-hint { font-size: 12px; color: #555; }
.kg-history ul { list-style: none; padding: 0; margin: 0.4em 0; }
.kg-history li { display: flex; flex-wrap: wrap; gap: 0.4em; align-items: center; padding: 0.2em 0; border-bottom: 1px solid #e3e3e3; }
.kg-history li span { flex: 1 1 100%; font-size: 12px; }
`;

let added = false;

export function addStyles(): void {
  if (added) return;
  added = true;
  const style = document.createElement("style");
  style.dataset.owner = "kinegraph-modeling";
  style.textContent = CSS;
  document.head.append(style);
}
