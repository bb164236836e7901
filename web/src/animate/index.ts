import type { Studio } from "../studio";

/** Animation tools (timeline, curves, storyboard, playback, render): filled by web-animate. */
export function install(_s: Studio): void {}
