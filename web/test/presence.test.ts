import { describe, expect, it } from "vitest";
import { Awareness } from "y-protocols/awareness";
import * as Y from "yjs";
import { peers, storedUser, storeUser } from "../src/collab/presence";

function memoryStorage(): Storage {
  const data = new Map<string, string>();
  return {
    get length() { return data.size; },
    clear: () => data.clear(),
    getItem: (k) => data.get(k) ?? null,
    key: (i) => [...data.keys()][i] ?? null,
    removeItem: (k) => { data.delete(k); },
    setItem: (k, v) => { data.set(k, String(v)); },
  };
}

describe("presence", () => {
  it("remembers the user, refusing a corrupt entry", () => {
    const storage = memoryStorage();
    expect(storedUser(storage)).toBeNull();
    storeUser({ name: "Ada", color: "#e6194b" }, storage);
    expect(storedUser(storage)).toEqual({ name: "Ada", color: "#e6194b" });
    storage.setItem("kinegraph.user", "{not json");
    expect(storedUser(storage)).toBeNull();
    storage.setItem("kinegraph.user", JSON.stringify({ name: "Bob", color: "red" }));
    expect(storedUser(storage)).toBeNull();
  });

  it("lists the other clients with a user, with their fields", () => {
    const local = new Awareness(new Y.Doc());
    const remote = new Awareness(new Y.Doc());
    remote.setLocalState({ user: { name: "Bob", color: "#4363d8" }, selection: ["n1", 7], time: 1.5, following: null });
    const anonymous = new Awareness(new Y.Doc());
    anonymous.setLocalState({ selection: ["n2"] });
    for (const other of [remote, anonymous]) {
      const state = other.getLocalState();
      local.getStates().set(other.clientID, state as Record<string, unknown>);
    }
    local.setLocalState({ user: { name: "Ada", color: "#e6194b" } });
    const list = peers(local);
    expect(list).toHaveLength(1);
    expect(list[0]).toMatchObject({ clientId: remote.clientID, user: { name: "Bob" }, selection: ["n1"], time: 1.5 });
    for (const a of [local, remote, anonymous]) a.destroy();
  });
});
