import type { Studio } from "../studio";

/** Modeling tools (lathe, typed polygons, import, kinegraph shading): filled by web-modeling. */
export function install(_s: Studio): void {}
