"""Films of a surface being generated, shaded.

:func:`animate_generation` builds an :class:`~kinegraph.animation.Animation` in the
blank frame: the cutter moves along its relative motion M21(t), the generated
surface grows frame by frame (time-varying geometry: the sheets up to the current
instant with the trimming surfaces at the start and at that instant), and the blank
is a translucent block around the cut. :func:`animate_cam` does the same for the
cam case studies in the fixed frame: the cam turns carrying its growing profile,
the follower or roller translates. :func:`animate_cutting` films the blank being
machined: at each frame the blank minus the volume swept so far. Film time τ ∈ [0, duration] (seconds) maps
linearly onto the problem's time range.
"""

from __future__ import annotations

import warnings

import numpy as np

from kinegraph import validate
from kinegraph.animation import Animation
from kinegraph.conjugate.cutter import GenericCutter
from kinegraph.conjugate.envelope import EnvelopeResult
from kinegraph.conjugate.machining import machine
from kinegraph.conjugate.meshing import box
from kinegraph.errors import ConjugateError
from kinegraph.geometry.mesh import Mesh, merge
from kinegraph.geometry.surface_grid import grid_triangles
from kinegraph.render.film import render_film
from kinegraph.scene import Material, Node

SURFACE_COLOR = (0.9, 0.55, 0.2)
CUTTER_COLOR = (0.55, 0.6, 0.68)
BLANK_COLOR = (0.6, 0.75, 0.95)


class _GrowingSurface:
    """Mesh of the surface generated up to film time τ, memoized per frame time
    (pure: the same τ always gives the same mesh)."""

    def __init__(self, results: list[EnvelopeResult], duration: float):
        self.results = results
        self.duration = duration
        t0 = results[0].times[0]
        t1 = results[-1].times[-1]
        self.span = (float(t0), float(t1))
        self._memo: dict[float, Mesh] = {}

    def problem_time(self, tau: float) -> float:
        t0, t1 = self.span
        return t0 + (t1 - t0) * float(np.clip(tau / self.duration, 0.0, 1.0))

    def __call__(self, tau: float) -> Mesh:
        key = round(float(tau), 9)
        hit = self._memo.get(key)
        if hit is None:
            t = self.problem_time(tau)
            parts = []
            for r in self.results:
                a, b = float(r.times[0]), float(r.times[-1])
                if t >= b:
                    parts.append(r.mesh)
                elif t > a or r is self.results[0]:
                    parts.append(r.partial_mesh((t - a) / (b - a)))
                    break
                else:
                    break
            hit = merge([m for m in parts if m.triangle_count], name="generated surface")
            if hit.triangle_count == 0:   # nothing generated yet: a speck, not an empty mesh
                hit = _speck()
            hit = hit.with_color(SURFACE_COLOR)
            if len(self._memo) < 2048:
                self._memo[key] = hit
        return hit


def _check_duration(duration, op: str, fps=24.0) -> None:
    """A film length in seconds > 0 and a frame rate, refused before any work. Text is
    refused too: this is the library's API, not a command line."""
    kind = "film length in seconds"
    if isinstance(duration, str):
        raise ConjugateError(f"{op}: duration = {duration!r} is text; expected a finite {kind} > 0")
    validate.positive(duration, f"{op}: duration", ConjugateError, kind=kind)
    validate.fps(fps, f"{op}: fps", ConjugateError)


def _speck() -> Mesh:
    return Mesh(np.array([[0, 0, 0], [1e-6, 0, 0], [0, 1e-6, 0]], float), np.array([[0, 1, 2]]))


def _block_around(mesh: Mesh, margin: float) -> Mesh:
    lo, hi = mesh.bounds
    lo, hi = lo - margin, hi + margin
    return box(hi - lo, (lo + hi) / 2, name="blank")


def animate_generation(result: EnvelopeResult, cutter_mesh: Mesh, duration: float = 4.0,
                       fps: float = 24.0, blank: bool = True, name: str = "generation"):
    """A film of ``result`` being generated, in the blank frame.

    ``cutter_mesh`` is the tool in its own frame (e.g. ``GenericCutter.to_mesh()``);
    it is placed by M21(t) of the solution's derivation. ``blank`` adds a
    translucent block around the cut."""

    if not result.patches:
        raise ConjugateError("animate_generation: the result has no patches to animate")
    _check_duration(duration, "animate_generation", fps)
    growing = _GrowingSurface([result], float(duration))

    def cutter_matrix(tau: float) -> np.ndarray:
        return result.transform(growing.problem_time(tau))

    surface = Node("surface", mesh=growing(duration),
                   material=Material(color=SURFACE_COLOR, specular=0.4, name="surface"))
    # The envelope touches the tool along the contact curve; a tool grown by a hair
    # about its centre hides the just-generated strip instead of flickering with it.
    tool = Node("cutter", mesh=cutter_mesh.transformed(_grow_about_centre(cutter_mesh, 1.004)),
                material=Material(color=CUTTER_COLOR, specular=0.6, shininess=64, name="tool"))
    children = [surface, tool]
    if blank and result.mesh.triangle_count:
        size = float(np.linalg.norm(result.mesh.extents))
        children.append(Node("blank", mesh=_block_around(result.mesh, 0.05 * size),
                             material=Material(color=BLANK_COLOR, opacity=0.25, name="blank")))
    anim = Animation(Node("conjugate", children=children), duration=float(duration),
                     fps=fps, name=name)
    anim.bind("surface", "mesh", growing)
    anim.bind("cutter", "matrix", cutter_matrix)
    return anim


class _CutSoFar:
    """The blank with the cut made up to film time τ, memoized per frame time."""

    def __init__(self, blank: Mesh, result: EnvelopeResult, duration: float,
                 max_poses: int):
        self.blank, self.result, self.duration = blank, result, duration
        self.max_poses = max_poses
        self.warned = False
        self._memo: dict[float, Mesh] = {}

    def __call__(self, tau: float) -> Mesh:
        key = round(float(tau), 9)
        hit = self._memo.get(key)
        if hit is None:
            fraction = float(np.clip(tau / self.duration, 0.0, 1.0))
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                hit = machine(self.blank, self.result, fraction, max_poses=self.max_poses).mesh
            if caught and not self.warned:   # once per film, not once per frame
                self.warned = True
                warnings.warn(f"{caught[0].message} (in some frames of the film)",
                              RuntimeWarning, stacklevel=2)
            if len(self._memo) < 2048:
                self._memo[key] = hit
        return hit


def animate_cutting(result: EnvelopeResult, blank: Mesh, cutter_mesh: Mesh,
                    duration: float = 4.0, fps: float = 24.0, max_poses: int = 40,
                    view=(0.6, -1.0, 1.1), name: str = "cutting"):
    """A film of ``blank`` being machined, in the blank frame: at each frame the
    blank minus the volume swept so far (:func:`~kinegraph.conjugate.machining.machine`
    up to that fraction of the motion), with the tool placed by M21(t)."""
    if not result.patches:
        raise ConjugateError("animate_cutting: the result has no patches to animate")
    _check_duration(duration, "animate_cutting", fps)
    growing = _GrowingSurface([result], float(duration))
    part = _CutSoFar(blank, result, float(duration), max_poses)

    def cutter_matrix(tau: float) -> np.ndarray:
        return result.transform(growing.problem_time(tau))

    work = Node("part", mesh=part(0.0), material=Material(color=(1, 1, 1), specular=0.3,
                                                          name="part"))
    tool = Node("cutter", mesh=cutter_mesh.transformed(_grow_about_centre(cutter_mesh, 1.004)),
                material=Material(color=CUTTER_COLOR, specular=0.6, shininess=64, name="tool"))
    anim = Animation(Node("cutting", children=[work, tool]), duration=float(duration),
                     fps=fps, name=name, view=view)
    anim.bind("part", "mesh", part)
    anim.bind("cutter", "matrix", cutter_matrix)
    return anim


def _grow_about_centre(mesh: Mesh, factor: float) -> np.ndarray:
    m = np.eye(4) * factor
    m[3, 3] = 1.0
    m[:3, 3] = (1.0 - factor) * mesh.centroid
    return m


def animate_cam(cam, duration: float = 4.0, fps: float = 24.0, name: str | None = None,
                solid: bool = False, view=(0.5, -1.0, 1.6)):
    """A film of a cam case study (:mod:`kinegraph.conjugate.cams`) in the fixed
    frame: the cam turns carrying its growing generated surface; the follower or
    roller moves with the lift. For the eccentric cam the roles swap: the
    generated flat face rides on the follower. ``solid`` draws the cam as an opaque
    part (drawn a hair smaller, so the generated surface shows on its faces)
    instead of a translucent one; ``view`` is the direction towards the camera."""

    _check_duration(duration, "animate_cam", fps)
    frames = cam.params["frames"]
    grown = _GrowingSurface(cam.results, float(duration))
    at = grown.problem_time  # film time → cam angle, shared with the growing surface
    growing = grown if cam.kind != "eccentric cam" else (lambda tau: cam.surface)
    carrier = "cam" if cam.kind != "eccentric cam" else "follower"
    nodes = []
    for part, mesh in cam.parts.items():
        opacity = 0.35 if part == carrier and cam.kind != "eccentric cam" else 1.0
        if part == carrier and solid and cam.kind != "eccentric cam":
            opacity = 1.0
            mesh = mesh.transformed(np.diag([0.997, 0.997, 0.997, 1.0]))
        kids = []
        if part == carrier:
            kids.append(Node(f"{part}_surface", mesh=growing(duration),
                             material=Material(color=SURFACE_COLOR, name="generated")))
        nodes.append(Node(part, mesh=mesh, children=kids,
                          material=Material(color=(0.75, 0.75, 0.8), opacity=opacity, name=part)))
    # seen from high up: a cam's profile reads best from above
    anim = Animation(Node(cam.kind.replace(" ", "_"), children=nodes), duration=float(duration),
                     fps=fps, name=name or cam.kind, view=view)
    for part in cam.parts:
        fn = frames.get(part)
        if fn is not None:
            anim.bind(part, "matrix", (lambda f: lambda tau: f(at(tau)))(fn))
    if cam.kind != "eccentric cam":
        anim.bind(f"{carrier}/{carrier}_surface", "mesh", growing)
    return anim


def render_generation(problem, result: EnvelopeResult, path, size=(480, 360),
                      duration: float = 4.0, fps: float = 24.0, cut: bool = False,
                      client=None) -> None:
    """Render a problem's generation film to a video file (``--video``); with ``cut``
    (and the problem's ``[blank]``), the blank being machined instead; with a Dask
    ``client``, its frames on the cluster's workers (:mod:`kinegraph.farm`)."""
    cutter = problem.cutter
    if isinstance(cutter, GenericCutter):
        tool = cutter.to_mesh(48, 12)
    else:
        tool = _surface_mesh(result)
    if cut and getattr(problem, "blank", None) is not None:
        anim = animate_cutting(result, problem.blank, tool, duration=duration, fps=fps)
    else:
        anim = animate_generation(result, tool, duration=duration, fps=fps)
    render_film(anim, path, size=size, fps=fps, progress=False, client=client)


def _surface_mesh(result: EnvelopeResult) -> Mesh:
    """A general cutter surface as a mesh in its own frame (for the film)."""
    parts = []
    for p in result.patches:
        s = p.surface
        uu, vv = np.meshgrid(np.linspace(*s.u_range, 24), np.linspace(*s.v_range, 24),
                             indexing="ij")
        pts = np.moveaxis(p.derivation.surface(uu, vv, ("r1",))["r1"], 0, -1)
        ids = np.arange(24 * 24).reshape(24, 24)
        tris = grid_triangles(ids, paired=False)
        parts.append(Mesh(pts.reshape(-1, 3), np.concatenate([tris, tris[:, ::-1]]),
                          name=s.name))
    return merge(parts, name="cutter")
