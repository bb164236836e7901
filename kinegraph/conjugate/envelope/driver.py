"""The envelope solver's driver: options in, the cutter's patches solved, the
mesh assembled, an :class:`EnvelopeResult` out.

Stages, each a module of this package: :mod:`.scan` (roots of con on the whole
grid), :mod:`.sliding` (circles in sliding contact), :mod:`.evaluate` (points,
normals, singular points, folds), :mod:`.assemble` (the mesh). Lengths in scene
units, angles in radians, time in seconds.
"""

from __future__ import annotations

import time as _time
from collections.abc import Callable, Sequence
from dataclasses import replace

import numpy as np

from kinegraph.conjugate.curves import PiecewiseMotion
from kinegraph.conjugate.cutter import GenericCutter
from kinegraph.conjugate.derivation import Derivation, derive
from kinegraph.conjugate.envelope.assemble import assemble
from kinegraph.conjugate.envelope.contact import circle_con
from kinegraph.conjugate.envelope.evaluate import evaluate_patch, locate_folds
from kinegraph.conjugate.envelope.options import EnvelopeOptions
from kinegraph.conjugate.envelope.results import CompositeEnvelopeResult, EnvelopeResult
from kinegraph.conjugate.envelope.scan import scan_patch
from kinegraph.conjugate.envelope.sliding import extend_across, extend_within
from kinegraph.conjugate.roots import recover_close_roots
from kinegraph.conjugate.symbolic import Motion, Surface
from kinegraph.errors import ConjugateError


def solve_envelope(cutter, motion, grid=(128, 128), t_range=(0.0, 1.0), solve: str = "v",
                   scan: int = 32, trim: bool = True, kinds: Sequence[str] | None = None,
                   slide_tol: float = 1e-9, singular_tol: float = 1e-6,
                   trim_samples: int = 16, progress: Callable[[str], None] | None = None,
                   use_disk_cache: bool = True) -> EnvelopeResult:
    """The surface ``cutter`` generates in the blank frame under ``motion``.

    Parameters
    ----------
    cutter : a :class:`~kinegraph.conjugate.cutter.GenericCutter` (one patch per
        profile segment, connected), a :class:`Surface`, or a list of Surfaces.
    motion : a :class:`Motion` (or a dict ``{"cutter": {...}, "blank": {...}}``), or
        a :class:`~kinegraph.conjugate.curves.PiecewiseMotion` (its own time range
        is used).
    progress : called with a short message after each stage.

    The other parameters are the fields of :class:`EnvelopeOptions` (grid,
    t_range in seconds, solve, scan, trim, kinds, slide_tol, singular_tol,
    trim_samples, use_disk_cache), checked there.
    """
    options = EnvelopeOptions(grid=grid, t_range=t_range, solve=solve, scan=scan, trim=trim,
                              kinds=kinds, slide_tol=slide_tol, singular_tol=singular_tol,
                              trim_samples=trim_samples, use_disk_cache=use_disk_cache)
    return solve_with(cutter, motion, options, progress)


def solve_with(cutter, motion, options: EnvelopeOptions,
               progress: Callable[[str], None] | None = None) -> EnvelopeResult:
    """:func:`solve_envelope` with its options already made."""
    if not isinstance(options, EnvelopeOptions):
        raise ConjugateError(f"options must be EnvelopeOptions, not {type(options).__name__}")
    if isinstance(motion, PiecewiseMotion):
        if len(motion.pieces) == 1:
            ta, tb, motion = motion.pieces[0]
            options = replace(options, t_range=(ta, tb))
        else:
            result = _solve_pieces(cutter, motion, options, progress)
            result.cutter = cutter
            return result
    result = _solve_one(cutter, motion, options, progress)
    result.cutter = cutter
    return result


def _solve_one(cutter, motion, options: EnvelopeOptions,
               progress: Callable[[str], None] | None) -> EnvelopeResult:
    started = _time.perf_counter()
    if isinstance(motion, dict):
        motion = Motion.of(motion.get("cutter"), motion.get("blank"))
    if not isinstance(motion, Motion):
        raise ConjugateError(f"motion must be a Motion or a dict of cutter/blank parameters, "
                             f"not {type(motion).__name__}")
    nt = options.grid[1]
    surfaces, grids, connected = _patches(cutter, options)
    times = np.linspace(*options.t_range, nt)
    timings = {}

    tick = _time.perf_counter()
    derivations = [derive(s, motion, use_disk=options.use_disk_cache) for s in surfaces]
    timings["derive"] = _time.perf_counter() - tick
    timings["derive_symbolic"] = sum(d.seconds for d in derivations)
    _check_finite_motion(derivations[0], motion, times)
    if progress:
        progress("derived")

    tick = _time.perf_counter()
    patches = [scan_patch(d, s, options.solve, g, times, options.scan, options.slide_tol)
               for d, s, g in zip(derivations, surfaces, grids)]
    for p in patches:
        if p.solve == "v" and p.periodic:
            recover_close_roots(p, circle_con(p))
        extend_within(p)
    if connected:
        extend_across(patches)
    for p in patches:
        evaluate_patch(p, options.singular_tol)
        locate_folds(p)
    timings["solve"] = _time.perf_counter() - tick
    if progress:
        progress("solved")

    tick = _time.perf_counter()
    mesh = assemble(patches, nt - 1, options.trim, connected, options.trim_samples,
                    options.trim_ends)
    timings["mesh"] = _time.perf_counter() - tick
    timings["total"] = _time.perf_counter() - started
    if progress:
        progress("meshed")
    return EnvelopeResult(mesh, patches, times, options.trim, connected, timings,
                          options.trim_samples, options.trim_ends)


def _patches(cutter, options: EnvelopeOptions) -> tuple[list[Surface], list[np.ndarray], bool]:
    """The cutter's surfaces, the grid-parameter samples of each, and whether they
    form one connected profile (consecutive segments of a generic cutter)."""
    ng = options.grid[0]
    kinds = options.kinds
    if isinstance(cutter, GenericCutter):
        if options.solve != "v":
            raise ConjugateError("a generic cutter is a surface of revolution: its contact "
                                 "condition is solved for v (the angle); use solve = 'v'")
        segs = [s for s in cutter.segments if kinds is None or s.kind in kinds]
        if not segs:
            raise ConjugateError(f"cutter {cutter.name!r} has no segment of kind(s) {kinds}; "
                                 f"it has {[s.kind for s in cutter.segments]}")
        # connected only if the chosen segments are consecutive
        all_kinds = [s.kind for s in cutter.segments]
        pos = [all_kinds.index(s.kind) for s in segs]
        connected = pos == list(range(pos[0], pos[0] + len(pos)))
        surfaces = [s.surface(cutter.name) for s in segs]
        lengths = np.array([s.length for s in segs])
        counts = np.maximum(3, np.round(ng * lengths / lengths.sum()).astype(int))
        grids = [np.linspace(s.u0, s.u1, c) for s, c in zip(segs, counts)]
        return surfaces, grids, connected
    surfaces = [cutter] if isinstance(cutter, Surface) else list(cutter)
    if not surfaces or not all(isinstance(s, Surface) for s in surfaces):
        raise ConjugateError("cutter must be a GenericCutter, a Surface or a list of Surfaces")
    grids = []
    for s in surfaces:
        s.validate()
        lo, hi = s.u_range if options.solve == "v" else s.v_range
        grids.append(np.linspace(lo, hi, ng))
    return surfaces, grids, False


def _check_finite_motion(d: Derivation, motion: Motion, times: np.ndarray) -> None:
    """Raise where the motion, its velocity or its acceleration is not finite at a
    time sample (e.g. sqrt(t) at t = 0): the contact condition is undefined there.
    The time parts are the same for every patch, so one derivation suffices."""
    with np.errstate(all="ignore"):
        parts = (("position", d.transform(times)[:, :3, :]), ("velocity", d.twist(times)),
                 ("acceleration", d.twist_rate(times)))
        for what, values in parts:
            bad = ~np.isfinite(values).reshape(len(times), -1).all(axis=1)
            if bad.any():
                k = int(np.flatnonzero(bad)[0])
                moving = {f"{frame}.{name}": text for frame, params in motion.describe().items()
                          for name, text in params.items() if text != "0"}
                raise ConjugateError(
                    f"the motion's {what} is not finite at t = {times[k]:g} (time sample "
                    f"{k}; motion {moving}); the condition of contact needs a motion that is "
                    "twice differentiable over the whole time range: move the time range off "
                    "that instant or use a smooth expression")


def _solve_pieces(cutter, motion: PiecewiseMotion, options: EnvelopeOptions,
                  progress: Callable[[str], None] | None) -> CompositeEnvelopeResult:
    """A piecewise motion: each smooth piece solved on its own time samples (in
    proportion to its duration), trimmed only at the very start and end."""
    ng, nt = options.grid
    t0, t1 = motion.t_range
    parts = []
    n = len(motion.pieces)
    for k, (ta, tb, m) in enumerate(motion.pieces):
        nt_k = max(3, int(round(nt * (tb - ta) / (t1 - t0))) + 1)
        piece = replace(options, grid=(ng, nt_k), t_range=(ta, tb),
                        trim_ends=(k == 0, k == n - 1))
        parts.append(_solve_one(cutter, m, piece, None))
    if progress:
        for stage in ("derived", "solved", "meshed"):
            progress(stage)
    return CompositeEnvelopeResult.join(parts)
