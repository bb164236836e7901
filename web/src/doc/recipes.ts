/** The primitive recipes the Add menu makes, and the editable fields of each recipe
 * type (docs/studio.md, "Recipes"): what the properties panel shows. */

export type Recipe = { type: string; [field: string]: unknown };

export type FieldKind = "number" | "integer" | "boolean" | "vector3";
export interface RecipeField {
  key: string;
  label: string;
  kind: FieldKind;
  default: number | boolean | number[];
  min?: number;
  max?: number;
  step?: number;
}

const seg = (key = "segments", label = "Segments", def = 32): RecipeField =>
  ({ key, label, kind: "integer", default: def, min: 3, max: 512, step: 1 });
const len = (key: string, label: string, def: number): RecipeField =>
  ({ key, label, kind: "number", default: def, min: 0.001, step: 0.1 });

export const RECIPE_FIELDS: Record<string, RecipeField[]> = {
  cuboid: [{ key: "size", label: "Size", kind: "vector3", default: [1, 1, 1], min: 0.001, step: 0.1 },
    { key: "center", label: "Centred", kind: "boolean", default: false }],
  sphere: [len("radius", "Radius", 1), seg(), { key: "rings", label: "Rings", kind: "integer", default: 16, min: 2, max: 512, step: 1 }],
  cylinder: [len("radius", "Radius", 1), len("height", "Height", 1), seg(),
    { key: "caps", label: "Caps", kind: "boolean", default: true }],
  cone: [len("radius", "Radius", 1), len("height", "Height", 1),
    { key: "top_radius", label: "Top radius", kind: "number", default: 0, min: 0, step: 0.1 }, seg()],
  torus: [len("major", "Major radius", 1), len("minor", "Minor radius", 0.25), seg(),
    seg("tube_segments", "Tube segments", 16)],
  disc: [len("radius", "Radius", 1), seg(),
    { key: "inner_radius", label: "Inner radius", kind: "number", default: 0, min: 0, step: 0.1 }],
  grid: [len("size_x", "Size X", 1), len("size_y", "Size Y", 1),
    { key: "nx", label: "Cells X", kind: "integer", default: 1, min: 1, max: 512, step: 1 },
    { key: "ny", label: "Cells Y", kind: "integer", default: 1, min: 1, max: 512, step: 1 }],
  revolve: [seg("segments", "Steps", 24),
    { key: "angle", label: "Angle (°)", kind: "number", default: 360, min: 0.1, max: 360, step: 1 },
    { key: "caps", label: "Caps", kind: "boolean", default: false }],
  extrude: [len("height", "Height", 1)],
};

/** The primitives of the Add menu, in menu order, with their display names. */
export const PRIMITIVES: [type: string, name: string][] = [
  ["cuboid", "Cuboid"], ["sphere", "Sphere"], ["cylinder", "Cylinder"], ["cone", "Cone"], ["torus", "Torus"],
];

/** A new recipe of `type` with every field at its default. */
export function defaultRecipe(type: string): Recipe {
  const recipe: Recipe = { type };
  for (const f of RECIPE_FIELDS[type] ?? []) {
    recipe[f.key] = Array.isArray(f.default) ? [...f.default] : f.default;
  }
  return recipe;
}
