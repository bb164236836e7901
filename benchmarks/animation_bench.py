"""Animation evaluation speed: 10,000 animated nodes, one frame at a time.

Target: under 10 ms per frame. Side by side, the same motion evaluated the
way a straightforward engine does it — one channel call and one matrix product per
node in Python — to show what the packed, level-by-level evaluation buys.

    .venv/bin/python benchmarks/animation_bench.py
"""

from __future__ import annotations

import time

import numpy as np

from kinegraph.animation import Animation
from kinegraph.geometry import cuboid
from kinegraph.motion import Channel
from kinegraph.scene import Node, trs_matrix


def build(n: int, keys: int = 8, depth: int = 3, seed: int = 1, interpolation: str = "linear"):
    """n animated nodes (translation + rotation channels) in groups `depth` deep."""
    rng = np.random.default_rng(seed)
    box = cuboid(0.1, center=True)
    root = Node("root")
    anim = Animation(root, duration=4.0)
    nodes, chans = [], []
    parent = root
    for i in range(n):
        node = Node(f"n{i}", mesh=box)
        (root if i % depth == 0 else parent).add(node)
        parent = node
        times = np.sort(rng.uniform(0, 4, keys))
        times[0] = 0.0
        tr = Channel(times, rng.normal(size=(keys, 3)), interpolation)
        q = rng.normal(size=(keys, 4))
        rot = Channel(times, q / np.linalg.norm(q, axis=1, keepdims=True), interpolation,
                      rotation=True)
        anim.bind(node, "translation", tr)
        anim.bind(node, "rotation", rot)
        nodes.append(node)
        chans.append((tr, rot))
    return anim, nodes, chans


def naive_frame(root, chans_by_node, t):
    """One Python call per channel and one matrix product per node."""
    out = {}

    def visit(node, parent):
        tr_rot = chans_by_node.get(id(node))
        if tr_rot is None:
            local = node.local_matrix
        else:
            tr, rot = tr_rot
            local = trs_matrix(tr(np.array([t]))[0], rot(np.array([t]))[0], node.scale)
        world = parent @ local
        out[node.name] = world
        for c in node.children:
            visit(c, world)

    visit(root, np.eye(4))
    return out


def timed(fn, repeat):
    best = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best.append(time.perf_counter() - t0)
    return float(np.median(best))


def main():
    print(f"{'keys':>7} {'nodes':>8} {'kinegraph ms/frame':>20} {'naive ms/frame':>16} {'speed-up':>9}")
    for interpolation, n in [("linear", 1_000), ("linear", 10_000), ("linear", 50_000),
                             ("bezier", 10_000), ("tcb", 10_000)]:
        anim, nodes, chans = build(n, interpolation=interpolation)
        anim.evaluate(0.0)  # builds the packed plan once
        times = iter(np.linspace(0.1, 3.9, 1000))
        k = timed(lambda: anim.evaluate(next(times)), 21)
        by_node = {id(nd): c for nd, c in zip(nodes, chans)}
        naive = timed(lambda: naive_frame(anim.scene, by_node, 1.7), 3)
        # the two agree
        frame = anim.evaluate(1.7)
        ref = naive_frame(anim.scene, by_node, 1.7)
        assert np.allclose(frame.world(nodes[-1].name), ref[nodes[-1].name], atol=1e-9)
        print(f"{interpolation:>7} {n:>8} {k * 1e3:>20.2f} {naive * 1e3:>16.1f} {naive / k:>8.0f}×")


if __name__ == "__main__":
    main()
