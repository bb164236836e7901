/**
 * The playback clock, as a pure state machine the timeline drives from
 * requestAnimationFrame: it advances the playhead by wall time × rate, snaps it to
 * the document's frames, wraps it in the work range (loop, ping-pong or once) and
 * counts dropped frames (frames the display skipped because a tick came late).
 * Times in seconds.
 */

export type LoopMode = "loop" | "pingpong" | "once";

export interface PlaybackState {
  time: number;       // playhead (s)
  playing: boolean;
  direction: 1 | -1;  // ping-pong runs backwards on the way back
  dropped: number;    // frames skipped since play started
  shown: number;      // frames shown since play started
}

export interface PlaybackSettings {
  fps: number;              // the document's frame rate
  rate: number;             // playback rate: 1 real time, 0.5 half speed, 2 double
  mode: LoopMode;
  range: [number, number];  // work range (s)
}

export function initialState(time = 0): PlaybackState {
  return { time, playing: false, direction: 1, dropped: 0, shown: 0 };
}

/** Frame index of a time at fps (nearest frame, tolerant of rounding). */
export function frameOf(time: number, fps: number): number {
  return Math.round(time * fps + 1e-9);
}

/**
 * Advance by `wall` seconds of real time. The playhead moves by whole frames:
 * when more than one frame passed since the last tick, the extra ones count as
 * dropped. Returns the new state (the input is not changed).
 */
export function advance(state: PlaybackState, settings: PlaybackSettings, wall: number,
  carry = { value: 0 }): PlaybackState {
  if (!state.playing) return state;
  const { fps, rate, mode } = settings;
  const [lo, hi] = settings.range[0] <= settings.range[1] ? settings.range : [settings.range[1], settings.range[0]];
  // frames owed since the last tick, keeping the fraction for the next one
  const owed = carry.value + Math.abs(wall * rate) * fps;
  const whole = Math.floor(owed + 1e-9);
  carry.value = owed - whole;
  if (whole === 0) return state;
  const dropped = state.dropped + Math.max(0, whole - 1);
  const loF = frameOf(lo, fps), hiF = frameOf(hi, fps), span = hiF - loF;
  let f = frameOf(state.time, fps);
  let direction = state.direction;
  const sign = rate < 0 ? -1 : 1;
  let playing: boolean = true;
  if (span <= 0) return { ...state, time: lo, dropped, shown: state.shown + 1 };
  const step = whole * sign;
  if (mode === "loop") {
    f = loF + ((((f + step - loF) % (span + 1)) + (span + 1)) % (span + 1));
  } else if (mode === "once") {
    f = Math.min(hiF, Math.max(loF, f + step));
    if ((f === hiF && step > 0) || (f === loF && step < 0)) playing = false;
  } else {
    // ping-pong: unfold the bounce into one period of 2·span frames
    const period = 2 * span;
    const here = direction === 1 ? f - loF : period - (f - loF);
    const there = (((here + step) % period) + period) % period;
    if (there <= span) { f = loF + there; direction = 1; } else { f = loF + period - there; direction = -1; }
  }
  return { time: f / fps, playing, direction, dropped, shown: state.shown + 1 };
}

/** One frame forwards or backwards, clamped to the work range. */
export function stepFrame(time: number, frames: number, settings: PlaybackSettings): number {
  const [lo, hi] = settings.range;
  const f = frameOf(time, settings.fps) + frames;
  return Math.min(frameOf(hi, settings.fps), Math.max(frameOf(lo, settings.fps), f)) / settings.fps;
}

/** Status text: frame, time and dropped frames. */
export function describe(state: PlaybackState, fps: number): string {
  const f = frameOf(state.time, fps);
  const base = `frame ${f} · ${state.time.toFixed(2)} s`;
  if (!state.playing && state.shown === 0) return base;
  return state.dropped > 0
    ? `${base} · ${state.dropped} dropped frame${state.dropped === 1 ? "" : "s"} of ${state.dropped + state.shown}`
    : `${base} · holding ${fps} fps`;
}
