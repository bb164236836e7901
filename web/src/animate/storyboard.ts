/**
 * The storyboard graph as the editor models it: events are nodes, segments are arcs
 * (`storyboard.segments` of the document: from, to, duration, actor, subtiming,
 * tracks). Adding an arc that would close a cycle is refused here at once, before
 * the server says so; the critical-path timing itself is the server's
 * (`GET /api/projects/{id}/storyboard`), with `earliestLatest` below as a quick
 * local estimate for drawing while that answer is on its way. Durations in the
 * document's time unit.
 */

import type { DocSegment } from "../doc/boards";

export type EventId = string | number;
export type { DocSegment } from "../doc/boards";

/** Storyboard timing, in seconds: the server's answer (`GET
 * /api/projects/{id}/storyboard`: events a list of {id, earliest, latest, average,
 * slack}) or `kinegraph storyboard --json` (events a map id → {t, T, tm}), read into
 * one shape by {@link normalizeTiming}. */
export interface StoryboardTiming {
  mode: string;
  total: number;
  critical_path: string[];
  events: Record<string, { earliest: number; latest: number; at: number; slack: number }>;
  segments: { id: string | null; from: string; to: string; duration: number; slack: number; critical: boolean;
    start: number; end: number; actor: string | null }[];
}

type Raw = Record<string, unknown>;

export function normalizeTiming(raw: Raw): StoryboardTiming {
  const events: StoryboardTiming["events"] = {};
  if (Array.isArray(raw.events)) {
    for (const e of raw.events as Raw[]) {
      events[String(e.id)] = { earliest: Number(e.earliest), latest: Number(e.latest), at: Number(e.average ?? e.at),
        slack: Number(e.slack ?? Number(e.latest) - Number(e.earliest)) };
    }
  } else if (raw.events && typeof raw.events === "object") {
    for (const [id, e] of Object.entries(raw.events as Record<string, Raw>)) {
      events[id] = { earliest: Number(e.t), latest: Number(e.T), at: Number(e.tm), slack: Number(e.T) - Number(e.t) };
    }
  }
  const segments = (Array.isArray(raw.segments) ? (raw.segments as Raw[]) : []).map((s) => ({
    id: typeof s.id === "string" ? s.id : typeof s.name === "string" ? s.name : null,
    from: String(s.from), to: String(s.to), duration: Number(s.duration ?? 0), slack: Number(s.slack ?? 0),
    critical: !!s.critical, start: Number(s.start ?? 0), end: Number(s.end ?? 0),
    actor: typeof s.actor === "string" ? s.actor : null }));
  return { mode: typeof raw.mode === "string" ? raw.mode : "average", total: Number(raw.total ?? 0),
    critical_path: (Array.isArray(raw.critical_path) ? raw.critical_path : []).map(String), events, segments };
}

/** Segment ids a refusal names: the server prefixes "segments a, b: …"; ids quoted
 * in the message count too; failing both, the arcs on a cycle of the graph. */
export function offendingSegments(message: string, graph: StoryboardGraph): Set<string> {
  const out = new Set<string>();
  const head = /^segments? ([^:]+):/.exec(message);
  if (head) for (const id of head[1]!.split(/,\s*/)) if (graph.segments.has(id.trim())) out.add(id.trim());
  const quoted = [...message.matchAll(/'([^']*)'/g)].map((m) => m[1]!);
  for (const [id, s] of graph.segments) {
    if (quoted.includes(id)) out.add(id);
    for (let i = 0; i + 1 < quoted.length; i++) if (String(s.from) === quoted[i] && String(s.to) === quoted[i + 1]) out.add(id);
  }
  if (!out.size && /cycle/.test(message)) {
    for (const [id, s] of graph.segments) if (graph.reaches(s.to, s.from)) out.add(id);
  }
  return out;
}

export const MODES = ["earliest", "latest", "fluid", "average"] as const;

const key = (e: EventId) => String(e);

export class StoryboardGraph {
  constructor(readonly segments: Map<string, DocSegment>) {}

  static fromRecord(rec: Record<string, DocSegment>): StoryboardGraph {
    return new StoryboardGraph(new Map(Object.entries(rec)));
  }

  /** Event ids named by the segments, in first-seen order. */
  events(): string[] {
    const seen = new Set<string>();
    for (const s of this.segments.values()) { seen.add(key(s.from)); seen.add(key(s.to)); }
    return [...seen];
  }

  private successors(): Map<string, string[]> {
    const out = new Map<string, string[]>(this.events().map((e) => [e, []]));
    for (const s of this.segments.values()) out.get(key(s.from))!.push(key(s.to));
    return out;
  }

  /** Is `to` reachable from `from` along the arcs? */
  reaches(from: EventId, to: EventId): boolean {
    const succ = this.successors(), goal = key(to), stack = [key(from)], seen = new Set<string>();
    while (stack.length) {
      const e = stack.pop()!;
      if (e === goal) return true;
      if (seen.has(e)) continue;
      seen.add(e);
      stack.push(...(succ.get(e) ?? []));
    }
    return false;
  }

  /** Why an arc from → to cannot be added, or null when it can. */
  refusal(from: EventId, to: EventId): string | null {
    if (key(from) === key(to)) return `an arc from event ${from} to itself would be a cycle`;
    if (this.reaches(to, from)) return `an arc ${from} → ${to} closes a cycle (${to} already leads to ${from})`;
    return null;
  }

  /** A copy with one more segment; throws the refusal for a cycle. */
  withArc(id: string, seg: DocSegment): StoryboardGraph {
    const why = this.refusal(seg.from, seg.to);
    if (why) throw new Error(why);
    const m = new Map(this.segments);
    m.set(id, { duration: 0, actor: null, subtiming: null, tracks: [], ...seg });
    return new StoryboardGraph(m);
  }

  withoutArc(id: string): StoryboardGraph {
    const m = new Map(this.segments);
    m.delete(id);
    return new StoryboardGraph(m);
  }

  /** Events with no incoming / no outgoing arc. One of each is a valid storyboard. */
  ends(): { starts: string[]; finishes: string[] } {
    const inc = new Set<string>(), out = new Set<string>();
    for (const s of this.segments.values()) { out.add(key(s.from)); inc.add(key(s.to)); }
    const ev = this.events();
    return { starts: ev.filter((e) => !inc.has(e)), finishes: ev.filter((e) => !out.has(e)) };
  }

  /** Events in topological order, or null when there is a cycle. */
  order(): string[] | null {
    const succ = this.successors(), indeg = new Map<string, number>();
    for (const e of this.events()) indeg.set(e, 0);
    for (const list of succ.values()) for (const e of list) indeg.set(e, indeg.get(e)! + 1);
    const ready = [...indeg].filter(([, d]) => d === 0).map(([e]) => e), out: string[] = [];
    while (ready.length) {
      const e = ready.shift()!;
      out.push(e);
      for (const n of succ.get(e)!) { indeg.set(n, indeg.get(n)! - 1); if (indeg.get(n) === 0) ready.push(n); }
    }
    return out.length === indeg.size ? out : null;
  }

  /** Earliest (t) and latest (T) event times by the critical path method. */
  earliestLatest(): Map<string, { t: number; T: number }> | null {
    const order = this.order();
    if (!order) return null;
    const t = new Map(order.map((e) => [e, 0])), segs = [...this.segments.values()];
    for (const e of order) for (const s of segs) if (key(s.from) === e) {
      t.set(key(s.to), Math.max(t.get(key(s.to))!, t.get(e)! + (s.duration ?? 0)));
    }
    const total = Math.max(0, ...t.values());
    const T = new Map(order.map((e) => [e, total]));
    for (const e of [...order].reverse()) for (const s of segs) if (key(s.to) === e) {
      T.set(key(s.from), Math.min(T.get(key(s.from))!, T.get(e)! - (s.duration ?? 0)));
    }
    return new Map(order.map((e) => [e, { t: t.get(e)!, T: T.get(e)! }]));
  }

  /** Layers for drawing: each event's column is its longest arc-count from a start. */
  layout(): Map<string, { column: number; row: number }> {
    const order = this.order() ?? this.events();
    const col = new Map(order.map((e) => [e, 0]));
    for (const e of order) for (const s of this.segments.values()) if (key(s.from) === e) {
      col.set(key(s.to), Math.max(col.get(key(s.to)) ?? 0, col.get(e)! + 1));
    }
    const rows = new Map<number, number>(), out = new Map<string, { column: number; row: number }>();
    for (const e of order) {
      const c = col.get(e)!, r = rows.get(c) ?? 0;
      rows.set(c, r + 1);
      out.set(e, { column: c, row: r });
    }
    return out;
  }

  /** Actors in first-seen order (each gets a colour). */
  actors(): string[] {
    return [...new Set([...this.segments.values()].flatMap((s) => (s.actor ? [s.actor] : [])))];
  }
}

const PALETTE = ["#d1495b", "#00798c", "#edae49", "#66a182", "#8d5a97", "#30638e", "#e07a5f", "#3d405b"];

export function actorColour(actors: string[], actor: string | null | undefined): string {
  if (!actor) return "#888888";
  const i = actors.indexOf(actor);
  return PALETTE[(i < 0 ? 0 : i) % PALETTE.length]!;
}

/** The segment id an error line of `status.errors` (or a 400 answer) names, if any. */
export function segmentNamedIn(message: string, ids: Iterable<string>): string | null {
  for (const id of ids) if (message.includes(`'${id}'`) || message.includes(`"${id}"`)) return id;
  return null;
}
