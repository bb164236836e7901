"""The evaluation plan: which bindings play straight from their keys, packed together.

Thousands of nodes keyed by channels are evaluated as a few
:class:`~kinegraph.motion.channel.ChannelBatch` calls (one per property and value
size) and one batched matrix composition, instead of one Python call per channel.
:func:`packable` is the one rule saying when a binding may leave the general path;
exporters use the same rule to decide which keys can be written as they are.
"""

from __future__ import annotations

import numpy as np

from kinegraph.animation.binding import ChannelMotion
from kinegraph.errors import AnimationError
from kinegraph.motion.channel import Channel, ChannelBatch
from kinegraph.scene.node import Node
from kinegraph.scene.transform import compose

TRS = ("translation", "rotation", "scale")
# properties whose values are composed into the local matrix in one place with the rest
COMPOSED = ("matrix", "increments", "path")
# properties that turn a node after its local matrix is made (its rotation is theirs)
CONSTRAINTS = ("look_at",)


def node_properties(bindings) -> dict[int, set]:
    """id(Node) → every property bound on it (for :func:`packable`)."""
    out: dict[int, set] = {}
    for b in bindings:
        if isinstance(b.target, Node):
            out.setdefault(id(b.target), set()).add(b.prop)
    return out


def packable(group, node_props: dict[int, set]) -> bool:
    """Whether the bindings of one (target, property) — ``group``, in the order they
    were added — drive that property on their own, straight from the source: a single
    binding (several switch between each other), without a time map, of a Node's
    translation, rotation or scale, on a node with no explicit matrix and whose
    transform is not also composed from a ``matrix``, ``increments`` or ``path``
    binding nor turned by a ``look_at``. ``node_props`` is :func:`node_properties` of all the bindings.

    The packed evaluation takes such a binding when its source is a keyframe channel
    played to its natural end; the exporters write its keys as they are when the
    format can hold them."""
    if len(group) != 1:
        return False
    b = group[0]
    return (isinstance(b.target, Node) and b.prop in TRS and b.time_map is None
            and b.target.matrix is None
            and not node_props.get(id(b.target), set()) & {*COMPOSED, *CONSTRAINTS})


class PackedChannels:
    """Many nodes' translation/rotation/scale keyed by Channels, evaluated together;
    local matrices composed in one go.

    ``keys`` are the (id(node), prop) pairs it covers; ``position`` maps a node id to
    its index among the packed nodes."""

    def __init__(self, bindings):
        self.bindings = bindings
        self.keys = {(id(b.target), b.prop) for b in bindings}
        self.position: dict[int, int] = {}

    @classmethod
    def build(cls, groups: dict, rows: dict) -> PackedChannels:
        """The plan for binding ``groups`` ((id, prop) → bindings); ``rows`` maps the
        id of every node outside Models to its instance rows (only those keep their
        rows from frame to frame)."""
        props = node_properties(b for g in groups.values() for b in g)

        def plays_keys(group):
            b = group[0]
            return (packable(group, props) and isinstance(b.motion, ChannelMotion)
                    and isinstance(b.source, Channel)  # what ChannelBatch packs
                    and b.end == b.natural_end())

        candidates = [g[0] for g in groups.values() if plays_keys(g)]
        # A node whose transform is also driven by something evaluated on its own
        # (a curve, a switch between bindings…) is composed in one place, not packed.
        loose_nodes = {id(g[0].target) for g in groups.values()
                       if not plays_keys(g) and isinstance(g[0].target, Node)
                       and g[0].prop in (*TRS, *COMPOSED, *CONSTRAINTS)}
        candidates = [b for b in candidates if id(b.target) not in loose_nodes and id(b.target) in rows]
        plan = cls(candidates)
        if not candidates:
            return plan
        uniq = {id(b.target): b.target for b in candidates}
        plan.node_ids = list(uniq)
        pos = plan.position = {nid: k for k, nid in enumerate(plan.node_ids)}
        trs = [uniq[nid].trs() for nid in plan.node_ids]
        plan.rest = {p: np.array([np.asarray(x[i], dtype=np.float64) for x in trs])
                     for i, p in enumerate(TRS)}
        plan.row_of = np.concatenate([rows[nid] for nid in plan.node_ids]).astype(np.int64)
        plan.node_of_row = np.concatenate([[pos[nid]] * len(rows[nid]) for nid in plan.node_ids])
        plan.batches = []  # (prop, node positions, start times, ChannelBatch)
        for p in TRS:
            want = 4 if p == "rotation" else 3
            by_dim: dict[int, list] = {}
            for b in candidates:
                if b.prop == p:
                    by_dim.setdefault(b.source.dim, []).append(b)
            for dim, group in by_dim.items():
                if dim != want and not (p == "scale" and dim == 1):
                    raise AnimationError(f"node {group[0].target.name!r} {p} channel has values "
                                         f"of size {dim}; expected {want}")
                plan.batches.append((p, np.array([pos[id(b.target)] for b in group]),
                                     np.array([b.start for b in group]),
                                     ChannelBatch([b.source for b in group])))
        return plan

    def apply(self, t: float, local: np.ndarray) -> np.ndarray:
        """Write the packed nodes' local matrices into their rows of ``local``; returns
        the matrices, one per packed node (in ``node_ids`` order)."""
        comps = {p: self.rest[p].copy() for p in TRS}
        for p, idx, starts, batch in self.batches:
            # before its start a binding holds its value at local time 0 (keys at
            # negative times are not played early), as Binding.local does
            values = batch(np.maximum(t - starts, 0.0))
            comps[p][idx] = np.repeat(values, 3, axis=1) if values.shape[1] == 1 else values
        mats = compose(comps["translation"], comps["rotation"], comps["scale"])
        local[self.row_of] = mats[self.node_of_row]
        return mats
