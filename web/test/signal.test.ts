import { describe, expect, it } from "vitest";
import { sameList, signal } from "../src/signal";

describe("signal", () => {
  it("notifies on change only, and unsubscribes", () => {
    const s = signal<string[]>([], sameList);
    const seen: string[][] = [];
    const off = s.subscribe((v) => seen.push(v));
    s.set(["a"]);
    s.set(["a"]);
    s.set(["a", "b"]);
    off();
    s.set([]);
    expect(seen).toEqual([["a"], ["a", "b"]]);
    expect(s.get()).toEqual([]);
  });
});
