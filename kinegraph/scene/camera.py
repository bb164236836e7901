"""Cameras. A camera sits at ``position`` looking at ``target`` with ``up`` leaning
its image's vertical; its own frame looks down −z (OpenGL and glTF convention).
Lengths are scene units, angles radians."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from kinegraph import validate
from kinegraph.errors import SceneError
from kinegraph.scene.fields import Record
from kinegraph.scene.transform import look_at_matrix


class _Camera(Record):
    def __post_init__(self):
        kind = type(self).__name__
        object.__setattr__(self, "position", validate.vector(self.position, f"{kind} position", SceneError))
        object.__setattr__(self, "target", validate.vector(self.target, f"{kind} target", SceneError))
        object.__setattr__(self, "up", validate.vector(self.up, f"{kind} up", SceneError, unit=True))
        for key in ("near", "far", "fov", "height"):
            if hasattr(self, key):
                object.__setattr__(self, key, validate.number(getattr(self, key), f"{kind} {key}",
                                                              SceneError))
        # coincident up to rounding, judged by the coordinates' size (np.allclose's
        # relative tolerance would refuse a camera 5 units from a target at x = 10⁶)
        gap = float(np.linalg.norm(np.subtract(self.position, self.target)))
        if gap <= 1e-12 * max(1.0, float(np.abs(self.position).max()),
                              float(np.abs(self.target).max())):
            raise SceneError(f"{type(self).__name__}: position and target are both {self.position}; "
                             "the camera needs a target away from its position")
        if not (0 < self.near < self.far):
            raise SceneError(f"{type(self).__name__}: near = {self.near}, far = {self.far}; "
                             "expected 0 < near < far")

    def look_at(self, position, target=(0.0, 0.0, 0.0), up=(0.0, 0.0, 1.0)):
        """A copy placed at ``position`` looking at ``target``."""
        return replace(self, position=position, target=target, up=up)

    @property
    def world_matrix(self) -> np.ndarray:
        """Camera-to-world 4×4 matrix."""
        return look_at_matrix(self.position, self.target, self.up)

    @property
    def view_matrix(self) -> np.ndarray:
        """World-to-camera 4×4 matrix."""
        return np.linalg.inv(self.world_matrix)


@dataclass(frozen=True)
class PerspectiveCamera(_Camera):
    """A pinhole camera; ``fov`` is the vertical field of view in radians."""

    fov: float = np.radians(40.0)
    position: tuple = (6.0, -8.0, 5.0)
    target: tuple = (0.0, 0.0, 0.0)
    up: tuple = (0.0, 0.0, 1.0)
    near: float = 0.05
    far: float = 1000.0
    name: str = "camera"

    def __post_init__(self):
        super().__post_init__()
        if not (0 < self.fov < np.pi):
            raise SceneError(f"PerspectiveCamera fov = {self.fov}: expected radians in (0, π)")

    def projection_matrix(self, aspect: float) -> np.ndarray:
        """OpenGL clip matrix (camera → clip space, depth to [−1, 1]) for width/height."""
        f = 1.0 / np.tan(self.fov / 2)
        n, far = self.near, self.far
        m = np.zeros((4, 4))
        m[0, 0] = f / aspect
        m[1, 1] = f
        m[2, 2] = (far + n) / (n - far)
        m[2, 3] = 2 * far * n / (n - far)
        m[3, 2] = -1.0
        return m


@dataclass(frozen=True)
class OrthographicCamera(_Camera):
    """A parallel projection; ``height`` is the height of the view in scene units."""

    height: float = 10.0
    position: tuple = (6.0, -8.0, 5.0)
    target: tuple = (0.0, 0.0, 0.0)
    up: tuple = (0.0, 0.0, 1.0)
    near: float = 0.05
    far: float = 1000.0
    name: str = "camera"

    def __post_init__(self):
        super().__post_init__()
        if not self.height > 0:
            raise SceneError(f"OrthographicCamera height = {self.height}: expected > 0")

    def projection_matrix(self, aspect: float) -> np.ndarray:
        """OpenGL clip matrix for an orthographic view of width/height ``aspect``."""
        top = self.height / 2
        right = top * aspect
        n, far = self.near, self.far
        m = np.eye(4)
        m[0, 0] = 1 / right
        m[1, 1] = 1 / top
        m[2, 2] = -2 / (far - n)
        m[2, 3] = -(far + n) / (far - n)
        return m


#: Named views: (direction from the scene towards the camera, the picture's up), Z up
#: and −Y the front, as in Blender's numeric-keypad views.
VIEWS = {
    "front": ((0.0, -1.0, 0.0), (0.0, 0.0, 1.0)),
    "back": ((0.0, 1.0, 0.0), (0.0, 0.0, 1.0)),
    "left": ((-1.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
    "right": ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
    "top": ((0.0, 0.0, 1.0), (0.0, 1.0, 0.0)),      # +Y up the picture, +X to the right
    "bottom": ((0.0, 0.0, -1.0), (0.0, -1.0, 0.0)),  # +X still to the right
    "iso": ((1.0, -1.0, 1.0), (0.0, 0.0, 1.0)),
}


def view_direction(view, what: str = "view", error=SceneError) -> tuple[tuple, tuple]:
    """(direction, up) of a view: a name from :data:`VIEWS`, or a non-zero direction
    from the scene towards the camera (the picture's up then +Z, or +Y when the
    direction is vertical)."""
    if isinstance(view, str):
        if view.strip().lower() not in VIEWS:
            raise error(f"{what} = {view!r} is not a named view; expected one of "
                        f"{', '.join(VIEWS)}, or an (x, y, z) direction towards the camera")
        return VIEWS[view.strip().lower()]
    d = validate.vector(view, what, error, unit=True)
    up = (0.0, 1.0, 0.0) if abs(d[2]) > 1 - 1e-9 else (0.0, 0.0, 1.0)
    return d, up


def framing_camera(points, direction=(1.0, -1.4, 0.9), fov=np.radians(35.0),
                   margin: float = 1.15, aspect: float = 4 / 3,
                   up=(0.0, 0.0, 1.0)) -> PerspectiveCamera:
    """A perspective camera looking from ``direction`` at what ``points`` hold — an
    (N, 3) point cloud, or a (2, 3) bounding box (its eight corners) — just far enough
    for every point to fit the picture (with ``margin`` to spare) at width/height
    ``aspect``, or wider. A single point (or a box of no size) is framed as the
    unit cube around it. ``up`` leans the picture's vertical (when parallel to
    ``direction``, any perpendicular is taken)."""
    if np.ndim(points) == 1:  # one (x, y, z) point
        points = [points]
    pts = validate.points(points, "framing_camera: points", SceneError)
    if len(pts) == 0:
        raise SceneError("framing_camera: no points; expected at least one finite (x, y, z) "
                         "point to frame")
    d = np.array(validate.vector(direction, "framing_camera: direction", SceneError, unit=True))
    up = validate.vector(up, "framing_camera: up", SceneError, nonzero=True)
    if np.ptp(pts, axis=0).max() == 0:  # no extent to measure a distance by
        pts = np.stack([pts[0] - 0.5, pts[0] + 0.5])
    corners = np.array(np.meshgrid(*pts.T)).reshape(3, -1).T if len(pts) == 2 else pts
    b = np.stack([corners.min(axis=0), corners.max(axis=0)])
    centre = b.mean(axis=0)
    radius = max(float(np.linalg.norm(b[1] - b[0])) / 2, 1e-6)
    tan_v = np.tan(fov / 2) / margin
    tan_h = tan_v * aspect

    def fits(distance: float) -> bool:
        cam = PerspectiveCamera(fov=fov, position=tuple(centre + d * distance), up=up,
                                target=tuple(centre), near=1e-3 * distance, far=10 * distance)
        p = corners @ cam.view_matrix[:3, :3].T + cam.view_matrix[:3, 3]
        depth = -p[:, 2]
        return bool(np.all(depth > 0) and np.all(np.abs(p[:, 0]) <= tan_h * depth)
                    and np.all(np.abs(p[:, 1]) <= tan_v * depth))

    lo, hi = 1e-3 * radius, radius / np.sin(fov / 2) * margin * 2
    while not fits(hi):
        hi *= 2
    for _ in range(40):  # bisection on the distance
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if fits(mid) else (mid, hi)
    distance = hi
    return PerspectiveCamera(fov=fov, position=tuple(centre + d * distance), target=tuple(centre), up=up,
                             near=max(distance - 3 * radius, distance * 0.01),
                             far=distance + 3 * radius)
