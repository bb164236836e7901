/**
 * Modeling tools: kinegraph's shading in the viewport (with the document's
 * background), the lathe (Add → Lathe), typed polygons (Add → Polygons), mesh import
 * (File → Import mesh…, drag and drop), the properties' Texture section. (The history
 * panel is the workspace's.)
 */
import type * as THREE from "three";
import type { Studio } from "../studio";
import { readNode } from "../doc/nodes";
import { backgroundQuad, setBackground } from "./background";
import { capture } from "./capture";
import { installImport } from "./importer";
import { installLathe, zUpNode } from "./lathe";
import { installPolygons } from "./polygons-panel";
import { lightsOfScene, materialFactory, setLights, sharedUniforms } from "./shading";
import { button } from "./dom";
import { installTexture } from "./texture";
import { addStyles } from "./styles";

declare global {
  interface Window {
    /** the viewport drawn as `kinegraph still` draws the project (tests, screenshots) */
    kinegraphCapture?: (time: number, width: number, height: number, factor?: number) => string;
  }
}

export function install(studio: Studio): void {
  addStyles();
  const shared = sharedUniforms();
  const factory = materialFactory(shared);

  // the document's background behind everything, and the glb's lights in every
  // kinegraph material (looked up again whenever a new glb is in the scene)
  const quad = backgroundQuad();
  studio.viewport.overlay.add(quad);
  const meta = studio.doc.getMap("meta");
  const background = () => { setBackground(quad, meta.get("background")); studio.viewport.requestRender(); };
  meta.observe(background);
  background();
  let lightsOf: THREE.Object3D | undefined;
  quad.onBeforeRender = () => {
    const zUp = zUpNode(studio.viewport.scene);
    if (zUp !== lightsOf) {
      lightsOf = zUp;
      setLights(shared, zUp ? lightsOfScene(zUp.parent ?? zUp) : []);
    }
  };
  studio.viewport.setMaterialFactory(factory);

  const lathe = installLathe(studio, shared);
  const polygons = installPolygons(studio, shared);
  const importer = installImport(studio);
  for (const id of ["lathe", "polygons"]) collapse(id);

  studio.menus.add("Add", "Lathe…", () => lathe.open());
  studio.menus.add("Add", "Polygons…", () => polygons.open());
  studio.menus.add("File", "Import mesh…", () => importer.choose());

  studio.properties.addSection("Modeling", (nodeId, el) => {
    const recipe = readNode(studio.doc, nodeId)?.recipe;
    if (recipe?.type === "revolve") el.append(button("Edit profile", () => lathe.open(nodeId)));
    else if (recipe?.type === "polyhedron") el.append(button("Edit polygons", () => polygons.open(nodeId)));
    else if (recipe?.type === "mesh_asset") el.append(document.createTextNode(`Imported mesh ${String(recipe.asset).slice(0, 12)}…`));
    else el.hidden = true; // nothing to offer for this node
  });

  installTexture(studio);

  window.kinegraphCapture = (time, width, height, factor = 1) => capture(studio, time, width, height, factor);
}

/** Registered panels start folded (their title button opens them). */
function collapse(id: string) {
  const body = document.getElementById(`panel-${id}`);
  if (!body) return;
  body.hidden = true;
  body.parentElement?.querySelector("[aria-controls]")?.setAttribute("aria-expanded", "false");
}
