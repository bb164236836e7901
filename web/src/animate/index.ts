/**
 * Animation tools of the studio: the timeline with playback, the curve editor,
 * motion paths, increments, the storyboard graph and rendering. Each is a panel;
 * this module wires them to the Studio context, and keeps a key in step with edits
 * of its property at its time.
 */

import type { Studio } from "../studio";
import { createCurveEditor } from "./curves";
import * as D from "./docmodel";
import { createIncrementsPanel } from "./increments_panel";
import { createOnion } from "./onion";
import { createPathTools } from "./paths";
import { createRenderPanel } from "./render_panel";
import { actorColour } from "./storyboard";
import { createStoryboardPanel } from "./storyboard_panel";
import { createTimeline } from "./timeline";

export function install(studio: Studio): void {
  const timeline = createTimeline(studio);
  studio.panels.register("timeline", "Timeline", (el) => el.append(timeline.root), "bottom");
  const curves = createCurveEditor(studio);
  studio.panels.register("curves", "Curves", (el) => el.append(curves.root), "bottom");
  const story = createStoryboardPanel(studio, (timing, graph) => {
    const u = D.secondsPerUnit(D.meta(studio.doc)), actors = graph.actors();
    const segs = [...graph.segments.entries()];
    timeline.setSegmentBars((timing?.segments ?? []).map((s, i) => {
      const match = segs.find(([id, d]) => id === s.id || (`${d.from}` === s.from && `${d.to}` === s.to)) ?? segs[i];
      return { label: match?.[0] ?? `${s.from}→${s.to}`, start: s.start * u, end: s.end * u,
        colour: actorColour(actors, match?.[1].actor), critical: s.critical };
    }));
  });
  studio.panels.register("storyboard", "Storyboard", (el) => el.append(story.root), "bottom");
  const paths = createPathTools(studio);
  studio.panels.register("path", "Path", (el) => el.append(paths.root), "right");
  const inc = createIncrementsPanel(studio);
  studio.panels.register("increments", "Increments", (el) => el.append(inc.root), "right");
  const render = createRenderPanel(studio);
  studio.panels.register("render", "Render", (el) => el.append(render.root), "right");

  const onion = createOnion(studio, () => {
    // the server's timing is in seconds already
    const timing = story.timing();
    return timing ? [...new Set(timing.segments.map((s) => s.end))].sort((a, b) => a - b) : [];
  });
  studio.panels.register("onion", "Onion skin", (el) => el.append(onion.root), "right");

  studio.menus.add("View", "Play / pause", () => timeline.play(!timeline.playing()), "Space");
  studio.menus.add("Edit", "Insert key", () => timeline.insertKeys(), "I");
  studio.menus.add("View", "Timeline", () => studio.panels.show("timeline"));
  studio.menus.add("View", "Curves", () => studio.panels.show("curves"));
  studio.menus.add("View", "Storyboard", () => studio.panels.show("storyboard"));
  studio.menus.add("View", "Render", () => studio.panels.show("render"));

  // publishing our time and following another user's (camera and time) is the
  // workspace's presence (collab/follow.ts): scrubbing sets studio.time, which it sends

  // the film is posed by the playhead as a non-repeating action that holds its last
  // pose at the end (viewport/film.ts), so the playhead's time is the pose's

  // editing a keyed property at one of its keys' times updates that key
  studio.doc.getMap("nodes").observeDeep((events, txn) => {
    if (txn.origin !== studio.origin) return;
    const changed = new Set<string>();
    for (const ev of events) {
      const id = ev.path.length ? String(ev.path[0]) : null;
      if (!id) continue;
      for (const k of ev.changes.keys.keys()) if (D.TRANSFORM_PROPERTIES.includes(k as never)) changed.add(`${id}\u0000${k}`);
    }
    if (!changed.size) return;
    queueMicrotask(() => {
      for (const c of changed) {
        const [node, prop] = c.split("\u0000") as [string, string];
        D.updateKeyAtTime(studio.doc, node, prop, studio.time.get(), studio.origin);
      }
    });
  });
}
