"""Look-at: a node, or the camera, that keeps facing another node (a track-to constraint).

``animation.bind(node, "look_at", other)`` turns ``node`` at every evaluation so that
its **local −Y axis** — the front of a kinegraph model, which faces −Y like the
``"front"`` view looks at it — points at the world position of ``other`` (its origin,
after ``other``'s own motion at the same time). Its **+Z axis leans towards world +Z**
(kinegraph's up); when the target is straight above or below, +Z leans towards world
+Y looking up and world −Y looking down, as if the node had tipped forwards from
facing the front. ``bind("camera", "look_at", node)`` keeps the camera's ``target`` on
the node's world position (a camera looks along its target; its position and up stay
its own).

The constraint replaces the node's rotation — a bound ``rotation`` or a path's heading
is overridden — and keeps its translation and scale, so ``translation``, ``path`` and
``increments`` still move it. When the target sits exactly at the node's origin the
node keeps the rotation it had. Under a parent that scales unevenly the −Y axis still
points at the target exactly; the other axes are then only as square as the parent
allows.

A node's own position does not depend on its own rotation, so two nodes may look at
each other. What cannot be resolved is a node looking at something it carries (a
descendant, through any chain of look-ats): that is refused naming the nodes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kinegraph.errors import AnimationError
from kinegraph.scene.node import Node

# Below this length (scene units) the direction to the target is taken as none.
COINCIDENT = 1e-12


@dataclass(frozen=True)
class LookAt:
    """The value of a ``look_at`` binding: the target node, and the instance paths it
    was named by (empty when given as a Node: every instance of it, which must be one)."""

    node: Node
    paths: tuple = ()

    def __repr__(self):
        return f"LookAt({self.node.name!r})"


def target_row(look: LookAt, inst, rows: dict, who: str) -> int:
    """The instance row of the target of ``look`` in ``inst``: an error when it is not in
    the scene or stands at several places (then one must be named by its path)."""
    found = rows.get(id(look.node))
    if look.paths or not found:
        found = [r for p in look.paths for r in rows.get(("path", p), ())] or found
    if not found:
        raise AnimationError(f"{who} looks at node {look.node.name!r}, which is not in the "
                             "scene; add it to the scene, or name a node that is")
    if len(set(found)) > 1:
        where = ", ".join(repr(inst.paths[r]) for r in found[:4])
        raise AnimationError(f"{who} looks at node {look.node.name!r}, which stands at "
                             f"{len(set(found))} places ({where}); look at one of them by its path")
    return found[0]


def apply(inst, local: np.ndarray, world: np.ndarray, nodes: list, camera: list):
    """Resolve the look-ats of one pose.

    ``nodes``: (looker rows, target row, looker name) triples; ``camera``: target rows
    of camera look-ats. ``local`` is updated in place; returns the world matrices and
    the camera target (a world point, or None). Look-ats whose target is carried by
    another looker are resolved after it."""
    parents = inst.parents
    pending = list(nodes)
    while pending:
        moving = {r for rows, _, _ in pending for r in rows}
        ready = [c for c in pending if not _carried_by(c[1], moving, parents)]
        if not ready:
            names = ", ".join(repr(name) for _, _, name in pending)
            raise AnimationError(f"look-at cycle: {names} each look at something that one of "
                                 "them carries (a child, or a child of a looker); a node cannot "
                                 "face a point that turns with it")
        for rows, target, _ in ready:
            point = world[target, :3, 3]
            for r in rows:
                local[r] = _facing(local[r], world[parents[r]] if parents[r] >= 0 else None, point)
        pending = [c for c in pending if c not in ready]
        world = inst.world_matrices(local)
    aim = None
    for target in camera:
        aim = tuple(float(x) for x in world[target, :3, 3])
    return world, aim


def _carried_by(row: int, moving: set, parents) -> bool:
    """Whether ``row``'s world position depends on the rotation of a row in ``moving``
    (a proper ancestor of it)."""
    p = parents[row]
    while p >= 0:
        if p in moving:
            return True
        p = parents[p]
    return False


def _facing(m: np.ndarray, parent: np.ndarray | None, point: np.ndarray) -> np.ndarray:
    """Local matrix ``m`` turned so that its −Y axis points at world ``point`` (see the
    module docstring), keeping its translation and scale."""
    lin = m[:3, :3]
    scale = np.linalg.norm(lin, axis=0)
    if np.linalg.det(lin) < 0:
        scale[0] = -scale[0]
    origin = m[:3, 3]
    if parent is None:
        to_parent = np.eye(3)
        target = point
    else:
        to_parent = np.linalg.inv(parent[:3, :3])  # world directions → the parent's
        target = np.linalg.solve(parent, np.append(point, 1.0))[:3]
    d = target - origin
    if np.linalg.norm(d) < COINCIDENT:
        return m
    front = d / np.linalg.norm(d)
    world_front = front if parent is None else parent[:3, :3] @ front
    world_front = world_front / np.linalg.norm(world_front)
    up = to_parent @ np.array([0.0, 0.0, 1.0])
    z = up - np.dot(up, front) * front
    if np.linalg.norm(z) < 1e-9 * np.linalg.norm(up):  # straight up or down
        fallback = to_parent @ np.array([0.0, np.copysign(1.0, world_front[2]), 0.0])
        z = fallback - np.dot(fallback, front) * front
    z /= np.linalg.norm(z)
    y = -front
    x = np.cross(y, z)
    out = m.copy()
    out[:3, :3] = np.stack([x, y, z], axis=1) * scale
    return out
