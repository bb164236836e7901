/**
 * The glb's film on a three.js mixer, posed by the playhead: the film is one
 * non-repeating action (`LoopOnce`, `clampWhenFinished`), so any time at or past its
 * end shows its last pose and a time before 0 its first, instead of a repeating
 * action's wrap to frame 0 at exactly the end. The playhead drives it (`setTime`),
 * never the mixer's own clock. Times in seconds.
 */

import * as THREE from "three";

export class FilmMixer extends THREE.AnimationMixer {
  private readonly films: THREE.AnimationAction[] = [];

  /** Play `clip` as the film: once, holding its last pose. */
  playFilm(clip: THREE.AnimationClip): THREE.AnimationAction {
    const action = this.clipAction(clip);
    action.setLoop(THREE.LoopOnce, 1);
    action.clampWhenFinished = true;
    action.play();
    this.films.push(action);
    return action;
  }

  /** Pose the film at `seconds` (clamped to [0, duration]). A finished once-action is
   * paused by three.js and would ignore later times: it is resumed first. */
  override setTime(seconds: number): this {
    for (const a of this.films) { a.paused = false; a.enabled = true; }
    super.setTime(Math.max(0, seconds));
    return this;
  }
}
