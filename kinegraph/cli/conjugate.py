"""``kinegraph conjugate PROBLEM.toml``: solve a conjugate-surface problem.

Prints the diagnostics (roots found, sliding and singular regions, max residual),
or one JSON object with ``--json``; writes the generated surface (blank frame) as
STL, OBJ or PLY with ``-o``; with ``--cut PART`` writes the machined part (the
problem's ``[blank]`` minus the swept volume), and ``--video`` then films the blank
being cut. A progress bar goes to stderr while solving.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("problem", help="problem file (TOML): [cutter], [motion.*], [time], [grid]")
    parser.add_argument("-o", "--output", help="write the surface to this .stl, .obj or .ply file")
    parser.add_argument("--video", help="render the generation to this video file (needs the renderer)")
    parser.add_argument("--size", default="480x360", help="--video's image size WxH (default 480x360)")
    parser.add_argument("--fps", default=None, help="--video's frames per second (default 24)")
    parser.add_argument("--duration", default="4", help="--video's length in seconds (default 4)")
    parser.add_argument("--grid", nargs=2, type=int, metavar=("NU", "NT"),
                        help="samples of the surface parameter and of time (overrides [grid])")
    parser.add_argument("--json", action="store_true",
                        help="print the diagnostics as one JSON object (null: not measured)")
    parser.add_argument("--cut", metavar="PART",
                        help="write the machined part ([blank] minus the swept volume) to this "
                             ".stl, .obj or .ply file; --video then films the cutting")
    parser.add_argument("--no-trim", action="store_true",
                        help="the envelope sheets alone, without the trimming surfaces")
    from kinegraph.cli.common import add_budget, add_farm

    add_budget(parser, "grid")
    add_farm(parser)   # --video's frames on a Dask cluster


def run(args: argparse.Namespace) -> int:
    from kinegraph.cli.common import budget_limits

    with budget_limits(args, "grid"):
        return _run(args)


def _run(args: argparse.Namespace) -> int:
    from kinegraph import validate
    from kinegraph.cli.common import check_pixels, parse_fps, parse_size, prepare_output
    from kinegraph.conjugate.envelope.options import EnvelopeOptions
    from kinegraph.conjugate.problem import load_problem
    from kinegraph.errors import ConjugateError, KinegraphError
    from kinegraph.geometry.meshio import mesh_format
    from kinegraph.io.atomic import AtomicFile
    from kinegraph.io.video import output_kind

    problem = load_problem(args.problem)
    grid = tuple(args.grid) if args.grid else None
    EnvelopeOptions(grid=grid or problem.grid, scan=problem.scan)  # budgets, before any output
    out = Path(args.output) if args.output else None
    # every output is checked before the solve, so a bad path fails at once, not after it
    if out is not None:
        mesh_format(out)
        prepare_output(out)
        AtomicFile(out).discard()   # a probe: the folder takes new files
    cut_out = Path(args.cut) if args.cut else None
    if cut_out is not None:
        if problem.blank is None:
            raise ConjugateError(f"{args.problem}: --cut needs a [blank] table in the problem "
                                 "file (type = 'cuboid', 'cylinder' or 'mesh')")
        mesh_format(cut_out)
        prepare_output(cut_out)
        AtomicFile(cut_out).discard()
    from kinegraph.cli.common import farm_client, farm_options

    farm = farm_options(args)
    if farm is not None and not args.video:
        raise KinegraphError("--workers / --scheduler render the --video film on a Dask cluster; "
                             "give --video FILM.mp4 too")
    if args.video:
        film = {"size": parse_size(args.size), "fps": parse_fps(args.fps) or 24.0,
                "duration": validate.positive(args.duration, "--duration", KinegraphError,
                                              kind="number of seconds")}
        check_pixels(film["size"], 1)
        output_kind(args.video)
        prepare_output(args.video)
    bar = _progress()
    try:
        result = problem.solve(grid=grid,
                               trim=False if args.no_trim else None,
                               progress=bar.step)
    finally:
        bar.close()
    diag = result.diagnostics()
    diag["problem"] = problem.name
    if out is not None:
        if result.mesh.triangle_count == 0:
            raise ConjugateError(f"{args.problem}: the cutter generates no surface (every contact "
                                 "is sliding or missing); nothing to write")
        _save(result.mesh, out)
        diag["output"] = str(out)
    if cut_out is not None:
        import warnings

        from kinegraph.conjugate.machining import machine

        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            part = machine(problem.blank, result)
        for w in caught:
            print(f"warning: {w.message}", file=sys.stderr)
        _save(part.mesh, cut_out)
        diag["cut"] = {"output": str(cut_out), "method": part.method, "poses": part.poses,
                       "removed_volume": part.removed_volume,
                       "part_volume": part.mesh.volume,
                       "watertight": bool(part.mesh.is_watertight)}
    if args.video:
        from kinegraph.conjugate.animate import render_generation

        with farm_client(farm) as client:
            render_generation(problem, result, args.video, cut=cut_out is not None, client=client,
                              **film)
        diag["video"] = args.video
    if args.json:
        from kinegraph.cli.common import json_text

        # null: a number not measured (a residual with no contact point to measure)
        print(json_text(diag, f"{args.problem}: diagnostics", null_for_nonfinite=True))
    else:
        _print(diag)
    return 0


def _save(mesh, path: Path) -> None:
    from kinegraph.geometry import save_mesh

    save_mesh(mesh, path)   # atomic; its own errors are FormatErrors naming the path


class _progress:
    """A three-stage tqdm bar on stderr (derive, solve, mesh); silent off a terminal."""

    def __init__(self):
        from tqdm import tqdm

        self.bar = tqdm(total=3, desc="conjugate", file=sys.stderr, disable=None, leave=False,
                        bar_format="{desc}: {n}/{total} {postfix}")

    def step(self, message: str) -> None:
        self.bar.set_postfix_str(message)
        self.bar.update(1)

    def close(self) -> None:
        self.bar.close()


def _print(d: dict) -> None:
    print(f"problem          {d['problem']}")
    print(f"grid             {d['grid'][0]} × {d['grid'][1]} over {d['patches']} patch(es)")
    print(f"roots found      {d['roots_found']}")
    print(f"sliding contact  {d['sliding_points']} points ({d['sliding_filled']} filled from "
          f"neighbours) in {len(d['sliding_regions'])} region(s)")
    for r in d["sliding_regions"]:
        print(f"  {r['patch']}: {_span(r)}")
    print(f"singular points  {d['singular_points']} in {len(d['singular_regions'])} region(s)"
          " (the mesh is split there)")
    for r in d["singular_regions"]:
        print(f"  {r['patch']}: {_span(r)}")
    print(f"no contact       {d['no_contact_points']} points")
    print(f"max residual     {d['max_residual']:.3e}  (|n2·v2| / (|n2||v2|))")
    print(f"mesh             {d['vertices']} vertices, {d['triangles']} triangles, "
          f"{'watertight' if d['watertight'] else 'open'}"
          f"{'' if d['trimmed'] else ' (untrimmed)'}")
    t = d["timings"]
    print(f"time             derive {t.get('derive', 0):.3f} s, solve {t.get('solve', 0):.3f} s, "
          f"mesh {t.get('mesh', 0):.3f} s")
    if "output" in d:
        print(f"written          {d['output']}")
    if "cut" in d:
        c = d["cut"]
        how = "envelope solid" if c["method"] == "envelope" else f"{c['poses']} tool poses"
        print(f"cut              {c['removed_volume']:.6g} removed ({how}), part "
              f"{c['part_volume']:.6g}, written {c['output']}")


def _span(r: dict) -> str:
    key = "u" if "u" in r else "v"
    return (f"{key} ∈ [{r[key][0]:.4g}, {r[key][1]:.4g}], t ∈ [{r['t'][0]:.4g}, {r['t'][1]:.4g}]"
            f", {r['points']} points")
