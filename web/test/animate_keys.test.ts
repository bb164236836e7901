import { describe, expect, it } from "vitest";
import type { DocKey } from "../src/animate/channel";
import { copyKeys, deleteKeys, keysInRange, moveKeys, pasteKeys, rescaleForFps, setHandle,
  setInterpolation, setKey, setTcb, snapToFrame } from "../src/animate/keys";
import { normalizeTiming, offendingSegments, StoryboardGraph } from "../src/animate/storyboard";
import { onionTimes } from "../src/animate/onion";
import { advance, initialState, stepFrame, describe as describePlayback, type PlaybackSettings } from "../src/animate/playback";

const base: DocKey[] = [{ time: 0, value: [0, 0, 0] }, { time: 1, value: [1, 0, 0], interpolation: "bezier" }];

describe("key editing", () => {
  it("inserts in order and updates a key at the same time", () => {
    let k = setKey(base, 0.5, [5, 5, 5]);
    expect(k.map((x) => x.time)).toEqual([0, 0.5, 1]);
    k = setKey(k, 1, [9, 9, 9]);
    expect(k.length).toBe(3);
    expect(k[2]!.value).toEqual([9, 9, 9]);
    expect(k[2]!.interpolation).toBe("bezier");
    expect(setKey(base, 2, [1, 1, 1])[2]!.interpolation).toBe("bezier");
  });
  it("moves keys and refuses collisions", () => {
    expect(moveKeys(base, [1], 0.5)!.map((x) => x.time)).toEqual([0, 1.5]);
    expect(moveKeys(base, [1], -1)).toBeNull();
    expect(moveKeys(base, [0], -0.5)).toBeNull();
    expect(moveKeys(base, [0, 1], 2)!.map((x) => x.time)).toEqual([2, 3]);
  });
  it("copies and pastes relative to the first key", () => {
    const clip = copyKeys(base, [0, 1]);
    const k = pasteKeys(base, clip, 1);
    expect(k.map((x) => x.time)).toEqual([0, 1, 2]);
    expect(k[1]!.value).toEqual([0, 0, 0]);
    expect(deleteKeys(k, [0]).length).toBe(2);
  });
  it("sets interpolation, handles and TCB per key", () => {
    expect(setInterpolation(base, [0], "tcb")[0]!.interpolation).toBe("tcb");
    const h = setHandle(base, 1, "out", [0.2, 1], "aligned");
    expect(h[1]!.out_handle).toEqual([0.2, 1]);
    const inH = h[1]!.in_handle as [number, number];
    expect(inH[0] / inH[1]).toBeCloseTo(0.2, 12);
    expect(setHandle(base, 1, "in", [0.3, 1])[1]!.in_handle).toEqual([0, 1]);
    expect(setTcb(base, 0, { tension: 2, bias: -0.5 })[0]).toMatchObject({ tension: 1, bias: -0.5 });
  });
  it("an fps change keeps times in seconds", () => {
    const frames: DocKey[] = [{ time: 24, value: 1, out_handle: [6, 0] }];
    expect(rescaleForFps(frames, 24, 30, "frames")[0]).toMatchObject({ time: 30, out_handle: [7.5, 0] });
    expect(rescaleForFps(base, 24, 30, "seconds")).toBe(base);
  });
  it("box-selects and snaps", () => {
    expect(keysInRange(base, 0.9, 2)).toEqual([1]);
    expect(snapToFrame(0.51, 24, "seconds")).toBeCloseTo(12 / 24, 12);
    expect(snapToFrame(11.6, 24, "frames")).toBe(12);
  });
});

describe("storyboard graph", () => {
  const g = StoryboardGraph.fromRecord({
    a: { from: 0, to: 1, duration: 3, actor: "luxo" }, b: { from: 1, to: 2, duration: 5, actor: "luxo" },
    c: { from: 1, to: 3, duration: 1 }, d: { from: 3, to: 2, duration: 2 },
  });
  it("refuses cycles and self-arcs", () => {
    expect(g.refusal(2, 0)).toMatch(/cycle/);
    expect(g.refusal(1, 1)).toMatch(/itself/);
    expect(g.refusal(0, 3)).toBeNull();
    expect(() => g.withArc("e", { from: 2, to: 1 })).toThrow(/cycle/);
    expect(g.withArc("e", { from: 0, to: 3, duration: 1 }).segments.size).toBe(5);
    expect(g.withoutArc("a").segments.size).toBe(3);
  });
  it("computes earliest and latest times", () => {
    const el = g.earliestLatest()!;
    expect(el.get("2")).toEqual({ t: 8, T: 8 });
    expect(el.get("3")).toEqual({ t: 4, T: 6 });
    expect(g.ends()).toEqual({ starts: ["0"], finishes: ["2"] });
    expect(g.layout().get("2")!.column).toBe(3);
    expect(g.actors()).toEqual(["luxo"]);
  });
});

describe("playback clock", () => {
  const settings: PlaybackSettings = { fps: 24, rate: 1, mode: "loop", range: [0, 1] };
  const play = { ...initialState(0), playing: true };
  it("advances one frame per 1/24 s and counts dropped frames", () => {
    const carry = { value: 0 };
    let s = advance(play, settings, 1 / 24, carry);
    expect(s.time).toBeCloseTo(1 / 24, 12);
    expect(s.dropped).toBe(0);
    s = advance(s, settings, 3 / 24, carry);
    expect(s.time).toBeCloseTo(4 / 24, 12);
    expect(s.dropped).toBe(2);
    expect(describePlayback(s, 24)).toMatch(/2 dropped frames/);
  });
  it("loops, ping-pongs and stops once", () => {
    const at = (t: number) => ({ ...play, time: t });
    expect(advance(at(1), settings, 1 / 24, { value: 0 }).time).toBe(0);
    const pp = { ...settings, mode: "pingpong" as const };
    let s = advance(at(23 / 24), pp, 3 / 24, { value: 0 });
    expect(s.time).toBeCloseTo(22 / 24, 12);
    expect(s.direction).toBe(-1);
    s = advance(s, pp, 1 / 24, { value: 0 });
    expect(s.time).toBeCloseTo(21 / 24, 12);
    const once = advance(at(23 / 24), { ...settings, mode: "once" }, 5 / 24, { value: 0 });
    expect(once.time).toBe(1);
    expect(once.playing).toBe(false);
  });
  it("plays at any rate and steps frames inside the range", () => {
    const half = { ...settings, rate: 0.5 };
    const carry = { value: 0 };
    let s = advance(play, half, 1 / 24, carry);
    expect(s.time).toBe(0);
    s = advance(s, half, 1 / 24, carry);
    expect(s.time).toBeCloseTo(1 / 24, 12);
    expect(stepFrame(0, -1, settings)).toBe(0);
    expect(stepFrame(0, 2, settings)).toBeCloseTo(2 / 24, 12);
  });
});

describe("storyboard timing and refusals", () => {
  it("reads the server's and the command line's timing into one shape", () => {
    const server = normalizeTiming({ mode: "average", total: 8, critical_path: [0, 1, 2],
      events: [{ id: "0", earliest: 0, latest: 0, average: 0, slack: 0 }, { id: "3", earliest: 4, latest: 6, average: 5, slack: 2 }],
      segments: [{ id: "a", from: 0, to: 1, duration: 3, start: 0, end: 3, slack: 0, critical: true, actor: "luxo" }] });
    const cli = normalizeTiming({ total: 8, critical_path: [0, 1, 2], events: { "3": { t: 4, T: 6, tm: 5 } },
      segments: [{ from: 0, to: 1, duration: 3, slack: 0, critical: true, start: 0, end: 3 }] });
    expect(server.events["3"]).toEqual({ earliest: 4, latest: 6, at: 5, slack: 2 });
    expect(cli.events["3"]).toEqual(server.events["3"]);
    expect(server.segments[0]).toMatchObject({ id: "a", from: "0", to: "1", critical: true, actor: "luxo" });
    expect(cli.critical_path).toEqual(["0", "1", "2"]);
  });
  it("finds the arcs a refusal names", () => {
    const g = StoryboardGraph.fromRecord({ a: { from: 0, to: 1 }, b: { from: 1, to: 2 }, c: { from: 2, to: 1 } });
    expect([...offendingSegments("segments b, c: there is a cycle '1' → '2' → '1'", g)].sort()).toEqual(["b", "c"]);
    expect([...offendingSegments("there is a cycle '1' → '2' → '1'", g)].sort()).toEqual(["b", "c"]);
    expect([...offendingSegments("a cycle somewhere", g)].sort()).toEqual(["b", "c"]);
  });
});

describe("onion skin times", () => {
  const o = { onion: true, mode: "keys" as const, every: 6, count: 2, superimpose: false };
  it("takes keys around the playhead, or every N frames", () => {
    expect(onionTimes([0, 0.5, 1, 1.5, 2], 1, 24, o, 2)).toEqual([0, 0.5, 1.5, 2]);
    expect(onionTimes([0, 0.5, 1, 1.5, 2], 1, 24, { ...o, count: 1 }, 2)).toEqual([0.5, 1.5]);
    const every = onionTimes([], 0.25, 24, { ...o, mode: "every" }, 1);
    expect(every.map((t) => Math.round(t * 24))).toEqual([0, 12, 18]);
  });
});
