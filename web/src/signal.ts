/** A value with subscribers: the studio's shared state (selection, time, scene version). */
export type Signal<T> = { get(): T; set(v: T): void; subscribe(fn: (v: T) => void): () => void };

/** A signal holding `initial`; `set` notifies subscribers only when the value changes
 * (by `equal`, default `Object.is`), so echoing a value back is cheap and loop-free. */
export function signal<T>(initial: T, equal: (a: T, b: T) => boolean = Object.is): Signal<T> {
  let value = initial;
  const subscribers = new Set<(v: T) => void>();
  return {
    get: () => value,
    set(v: T) {
      if (equal(value, v)) return;
      value = v;
      for (const fn of [...subscribers]) fn(v);
    },
    subscribe(fn) {
      subscribers.add(fn);
      return () => subscribers.delete(fn);
    },
  };
}

/** Equality of two string lists, element by element (for selections). */
export function sameList(a: readonly string[], b: readonly string[]): boolean {
  return a.length === b.length && a.every((x, i) => x === b[i]);
}
