import { describe, expect, it } from "vitest";
import {
  ProfileError, appendPoint, deletePoint, insertPoint, movePoint, nearestPoint, nearestSegment,
  profileBounds, profileIssues, profileLength, profileOfRecipe, resample, revolveRecipe, validateProfile,
  type ProfilePoint,
} from "../src/modeling/profile";

const vase: ProfilePoint[] = [[0, 0], [1, 0], [1.5, 1], [0.8, 2], [1.2, 3]];

describe("profile editing", () => {
  it("appends, inserts, moves and deletes without changing its argument", () => {
    const before = JSON.stringify(vase);
    const more = appendPoint(vase, [0.5, 4]);
    expect(more).toHaveLength(6);
    expect(more[5]).toEqual([0.5, 4]);
    const ins = insertPoint(vase, 1, [1.25, 0.5]);
    expect(ins[2]).toEqual([1.25, 0.5]);
    expect(ins).toHaveLength(6);
    const moved = movePoint(vase, 2, [-3, 7]);
    expect(moved[2]).toEqual([0, 7]); // clamped onto the axis
    const del = deletePoint(vase, 0);
    expect(del[0]).toEqual([1, 0]);
    expect(JSON.stringify(vase)).toBe(before);
  });

  it("keeps at least two points and names bad indices", () => {
    expect(() => deletePoint([[0, 0], [1, 1]], 0)).toThrow(/at least 2/);
    expect(() => movePoint(vase, 9, [0, 0])).toThrow(/point 10 does not exist/);
    expect(() => insertPoint(vase, 4, [0, 0])).toThrow(ProfileError);
  });

  it("finds the nearest point and segment", () => {
    expect(nearestPoint(vase, [1.45, 1.02], 0.1)).toBe(2);
    expect(nearestPoint(vase, [5, 5], 0.1)).toBe(-1);
    const s = nearestSegment(vase, [0.5, 0.1]);
    expect(s?.segment).toBe(0);
    expect(s?.t).toBeCloseTo(0.5);
    expect(s?.distance).toBeCloseTo(0.1);
    expect(nearestSegment([[0, 0]], [1, 1])).toBeNull();
  });

  it("validates: r ≥ 0 and at least two points", () => {
    expect(profileIssues(vase)).toEqual([]);
    expect(profileIssues([[0, 0]])[0].message).toMatch(/at least 2/);
    const bad = profileIssues([[0, 0], [-1, 1], [1, NaN]]);
    expect(bad.map((i) => i.index)).toEqual([1, 2]);
    expect(bad[0].message).toMatch(/point 2 has r = -1/);
    expect(() => validateProfile([[0, 0], [-1, 1]])).toThrow(/point 2/);
  });
});

describe("resampling by arc length", () => {
  it("keeps the ends and spaces points evenly", () => {
    const line: ProfilePoint[] = [[0, 0], [0, 1], [0, 3]];
    const r = resample(line, 4);
    expect(r).toHaveLength(4);
    expect(r.map((p) => p[1])).toEqual([0, 1, 2, 3]);
    const v = resample(vase, 9);
    expect(v[0]).toEqual(vase[0]);
    expect(v[8]).toEqual(vase[4]);
    const steps = v.slice(1).map((p, i) => Math.hypot(p[0] - v[i][0], p[1] - v[i][1]));
    // on a polyline chords are at most the arc step; all but corner-cutting ones equal it
    const arc = profileLength(vase) / 8;
    for (const s of steps) expect(s).toBeLessThanOrEqual(arc + 1e-9);
    expect(steps.filter((s) => Math.abs(s - arc) < 1e-9).length).toBeGreaterThanOrEqual(4);
  });

  it("refuses bad counts and zero length", () => {
    expect(() => resample(vase, 1)).toThrow(/whole number from 2/);
    expect(() => resample(vase, 2.5)).toThrow(ProfileError);
    expect(() => resample([[1, 1], [1, 1]], 3)).toThrow(/one place/);
  });
});

describe("recipes", () => {
  it("writes and reads a revolve recipe", () => {
    const r = revolveRecipe(vase, 32, 360);
    expect(r).toEqual({ type: "revolve", profile: vase, segments: 32, angle: 360 });
    expect(profileOfRecipe(r)).toEqual({ points: vase, segments: 32, angle: 360 });
    expect(profileOfRecipe({ type: "sphere" })).toBeNull();
    expect(profileOfRecipe({ type: "revolve", profile: [[0, "a"]] })).toBeNull();
    expect(() => revolveRecipe(vase, 2, 360)).toThrow(/rotation steps = 2/);
    expect(() => revolveRecipe(vase, 24, 0)).toThrow(/sweep angle/);
    expect(profileBounds(vase)).toEqual([0, 1.5, 0, 3]);
  });
});
