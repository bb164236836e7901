import { describe, expect, it } from "vitest";
import * as THREE from "three";
import { FilmMixer } from "../src/viewport/film";

describe("the film mixer", () => {
  it("holds the last pose at and past the end, and poses earlier times after finishing", () => {
    const node = new THREE.Object3D();
    node.name = "n";
    const clip = new THREE.AnimationClip("film", 1, [new THREE.VectorKeyframeTrack("n.position", [0, 1], [0, 0, 0, 4, 0, 0])]);
    const mixer = new FilmMixer(node);
    mixer.playFilm(clip);
    mixer.setTime(1);            // exactly the end: the last pose, not a wrap to frame 0
    expect(node.position.x).toBeCloseTo(4, 12);
    mixer.setTime(0.25);         // back from a finished (paused) action
    expect(node.position.x).toBeCloseTo(1, 12);
    mixer.setTime(3);
    expect(node.position.x).toBeCloseTo(4, 12);
    mixer.setTime(-1);
    expect(node.position.x).toBeCloseTo(0, 12);
    mixer.setTime(0.5);
    expect(node.position.x).toBeCloseTo(2, 12);
  });
});
