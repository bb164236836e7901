import { describe, expect, it } from "vitest";
import reference from "./fixtures/animate_reference.json";
import { ChannelCurve, type DocKey } from "../src/animate/channel";
import { PathMotion, tickSpacing, insertControlPoint, deleteControlPoint } from "../src/animate/bspline";
import { poseAt, sequenceBlocks, appendSequence, totalFrames, type DocSequence } from "../src/animate/increments";

// values computed by kinegraph itself (tools/animate_fixture.py writes the file)
const ref = reference as unknown as {
  channels: { name: string; rotation: boolean; keys: DocKey[]; times: number[]; values: number[][] }[];
  paths: { name: string; control_points: number[][]; degree: number; u: number[];
    parametric: number[][]; arc_length: number[][]; length: number }[];
  increments: { sequences: DocSequence[]; frames: number[]; translation: number[][]; rotation: number[][];
    scale: number[][]; euler_degrees: number[][] }[];
};

function close(a: number[], b: number[], tol: number) {
  expect(a.length).toBe(b.length);
  a.forEach((x, i) => expect(Math.abs(x - b[i]!), `component ${i}: ${x} vs ${b[i]}`).toBeLessThan(tol));
}

describe("channel evaluation matches kinegraph's Channel", () => {
  for (const c of ref.channels) {
    it(c.name, () => {
      const curve = new ChannelCurve(c.keys, c.rotation);
      c.times.forEach((t, i) => close(curve.at(t), c.values[i]!, 1e-9));
    });
  }
  it("holds the end values and gives key values exactly", () => {
    const curve = new ChannelCurve([{ time: 1, value: [1, 2, 3] }, { time: 2, value: [3, 2, 1], interpolation: "bezier" }]);
    expect(curve.at(-5)).toEqual([1, 2, 3]);
    expect(curve.at(2)).toEqual([3, 2, 1]);
    expect(curve.at(9)).toEqual([3, 2, 1]);
  });
  it("scales times for frames timing", () => {
    const keys: DocKey[] = [{ time: 0, value: 0 }, { time: 24, value: 2 }];
    expect(new ChannelCurve(keys, false, 1 / 24).at(0.5)[0]).toBeCloseTo(1, 12);
  });
  it("booleans step", () => {
    const c = new ChannelCurve([{ time: 0, value: true, interpolation: "linear" }, { time: 1, value: false }]);
    expect(c.at(0.99)).toEqual([1]);
    expect(c.at(1)).toEqual([0]);
  });
});

describe("paths match kinegraph's FollowPath", () => {
  for (const p of ref.paths) {
    it(`${p.name} parametric and arc length`, () => {
      const par = new PathMotion(p.control_points, p.degree, "parametric");
      const arc = new PathMotion(p.control_points, p.degree, "arc_length");
      p.u.forEach((u, i) => {
        close(par.at(u), p.parametric[i]!, 1e-9);
        close(arc.at(u), p.arc_length[i]!, 1e-7);
      });
    });
  }
  it("ticks crowd where control points cluster (parametric) and are even at constant speed", () => {
    const pts = ref.paths.find((p) => p.name === "crowded")!.control_points;
    const gaps = tickSpacing(new PathMotion(pts, 3, "parametric").ticks(0, 2, 24));
    expect(gaps.length).toBe(48);
    expect(Math.min(...gaps)).toBeLessThan(0.3 * Math.max(...gaps));
    const even = tickSpacing(new PathMotion(pts, 3, "arc_length").ticks(0, 2, 24));
    expect(Math.max(...even) - Math.min(...even)).toBeLessThan(1e-3);
  });
  it("inserts and deletes control points", () => {
    const pts = [[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0]];
    const more = insertControlPoint(pts, 0);
    expect(more.length).toBe(5);
    expect(more[1]).toEqual([1, 0, 0]);
    expect(deleteControlPoint(more, 1, 3)).toEqual(pts);
    expect(() => deleteControlPoint(pts, 0, 3)).toThrow(/at least 4/);
  });
});

describe("increments match kinegraph's Increments", () => {
  const inc = ref.increments[0]!;
  it("accumulates poses", () => {
    inc.frames.forEach((f, i) => {
      const pose = poseAt(inc.sequences, f);
      close(pose.translation, inc.translation[i]!, 1e-12);
      close(pose.scale, inc.scale[i]!, 1e-12);
      close(pose.eulerDegrees, inc.euler_degrees[i]!, 1e-9);
      close(pose.rotation, inc.rotation[i]!, 1e-12);
    });
  });
  it("blocks and appended sequences", () => {
    expect(sequenceBlocks(inc.sequences).map((b) => [b.start, b.frames])).toEqual([[0, 24], [24, 12], [36, 6]]);
    expect(totalFrames(inc.sequences)).toBe(42);
    const two = appendSequence(appendSequence([], { rotation: [0, 0, 2] }), { rotation: [0, 0, 5] });
    expect(poseAt(two, 36).eulerDegrees[2]).toBeCloseTo(24 * 2 + 12 * 5, 12);
    expect(() => appendSequence([], { frames: 0 })).toThrow(/whole number/);
  });
});
