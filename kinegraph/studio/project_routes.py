"""HTTP routes of a project beyond its document: exports, assets, history, storyboard
timing and transform samples (see ``docs/studio.md`` for the contract).

:func:`routes` takes the application's helpers (``ctx``: ``services``, ``handled``,
``project_id``, ``body_json``, ``read_body``, ``blocking``, ``HTTPError``) and returns
Starlette routes; the handlers raise ``HTTPError`` or a KinegraphError, which
``handled`` turns into ``{"error": …}`` answers.
"""

from __future__ import annotations

import json

from starlette.responses import JSONResponse, Response
from starlette.routing import Route

from kinegraph.errors import KinegraphError
from kinegraph.studio import evaluate, exports, history
from kinegraph.studio.assets import MAX_ASSET_BYTES, asset_format, check_hash, kind_of, nodes_using


def safe_filename(name: str, fallback: str) -> str:
    """A project name as a download's file name (letters, digits, - and _ only)."""
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in name)[:60] or fallback


def not_found_as_404(ctx):
    """``ctx.handled``, answering 404 for an item (snapshot, job, asset) that does not
    exist."""
    def wrap(endpoint):
        async def inner(request):
            try:
                return await endpoint(request)
            except KinegraphError as exc:
                if "no such" in str(exc):
                    raise ctx.HTTPError(404, exc.one_line()) from None
                raise
        return ctx.handled(inner)
    return wrap


def routes(ctx) -> list[Route]:
    services = ctx.services
    projects = services.projects

    async def export(request):
        pid = ctx.project_id(request)
        fmt = exports.check_format(request.path_params["fmt"])
        doc = await services.document(pid)
        scratch = projects.root / "exports"
        data = await ctx.blocking(services.build, pid, doc,
                                  lambda b, d: exports.export_document(d, fmt, b, scratch))
        info = await ctx.blocking(projects.info, pid)
        name = f"{safe_filename(info['name'], pid)}.{fmt}"
        return Response(data, media_type=exports.MEDIA_TYPES[fmt],
                        headers={"Content-Disposition": f'attachment; filename="{name}"',
                                 "Cache-Control": "no-store"})

    # ------------------------------------------------------------ assets
    async def upload_asset(request):
        pid = ctx.project_id(request)
        name = request.query_params.get("name")
        if name is None:
            raise ctx.HTTPError(400, "name: missing; give ?name=FILE.obj (or .stl, .ply, .glb, "
                                     ".gltf; a picture .png, .jpg; a video .mp4, .webm, .mov)")
        asset_format(name)   # a bad name is refused before the body is read
        body = await ctx.read_body(request, MAX_ASSET_BYTES)
        if not body:
            raise ctx.HTTPError(400, "request body: empty; send the file's bytes")
        info = await ctx.blocking(services.assets.add, name, body)
        await ctx.blocking(services.assets.link, projects.require(pid), info)
        kind = kind_of(info)
        keys = ("asset", "name", "format") + (
            ("vertices", "faces") if kind == "mesh" else ("width", "height", "frames", "fps"))
        return JSONResponse({"kind": kind, **{k: info[k] for k in keys if k in info}},
                            status_code=201)

    async def asset_thumbnail(request):
        # a picture's or video's small PNG (the render panel's matte chooser)
        pid = ctx.project_id(request)
        asset = check_hash(request.path_params["asset"])
        listed = await ctx.blocking(services.assets.of_project, projects.require(pid))
        if not any(a["asset"] == asset for a in listed):
            raise ctx.HTTPError(404, f"asset {asset!r}: no such asset in this project")
        data = await ctx.blocking(services.assets.thumbnail, asset)
        return Response(data, media_type="image/png", headers={"Cache-Control": "max-age=86400"})

    async def delete_asset(request):
        pid = ctx.project_id(request)
        asset = check_hash(request.path_params["sha"])
        doc = await services.document(pid)
        users = nodes_using(doc, asset)
        if users:
            shown = ", ".join(repr(u) for u in users[:20]) + (" …" if len(users) > 20 else "")
            raise ctx.HTTPError(409, f"asset {asset[:12]}…: still used by node(s) {shown}; give them "
                                     "another recipe or texture (or delete them) first")
        others = [projects.db_path(p["id"]) for p in await ctx.blocking(projects.list)]
        removed = await ctx.blocking(services.assets.unlink, projects.require(pid), asset, others)
        return JSONResponse({"deleted": asset, "file_removed": removed})

    async def list_assets(request):
        pid = ctx.project_id(request)
        return JSONResponse(await ctx.blocking(services.assets.of_project, projects.require(pid)))

    # ------------------------------------------------------------ history
    async def list_history(request):
        pid = ctx.project_id(request)
        return JSONResponse(await ctx.blocking(history.listing, projects.require(pid)))

    async def take_snapshot(request):
        pid = ctx.project_id(request)
        data = await ctx.body_json(request)
        author = history.check_author(data.get("author"))
        return JSONResponse({"id": await services.snapshot(pid, author)}, status_code=201)

    async def snapshot_document(request):
        pid = ctx.project_id(request)
        sid = history.check_snapshot_id(request.path_params["sid"])
        doc = await ctx.blocking(history.load, projects.require(pid), sid)
        info = await ctx.blocking(projects.info, pid)
        name = f"{safe_filename(info['name'], pid)}-{sid}.kgproj"
        return Response(exports.export_document(doc, "kgproj"), media_type="application/json",
                        headers={"Content-Disposition": f'attachment; filename="{name}"'})

    async def snapshot_scene(request):
        pid = ctx.project_id(request)
        sid = history.check_snapshot_id(request.path_params["sid"])
        doc = await ctx.blocking(history.load, projects.require(pid), sid)
        scratch = projects.root / "exports"
        data = await ctx.blocking(services.build, pid, doc,
                                  lambda b, d: exports.export_document(d, "glb", b, scratch))
        return Response(data, media_type="model/gltf-binary",
                        headers={"Cache-Control": "no-store"})

    async def restore(request):
        pid = ctx.project_id(request)
        sid = history.check_snapshot_id(request.path_params["sid"])
        data = await ctx.body_json(request)
        author = history.check_author(data.get("author"))
        before = await services.restore(pid, sid, author)
        return JSONResponse({"ok": True, "before": before})

    # ------------------------------------------------------------ evaluation
    async def storyboard(request):
        pid = ctx.project_id(request)
        doc = await services.document(pid)
        try:
            timing = await ctx.blocking(services.build, pid, doc, lambda b, d:
                                        evaluate.storyboard_timing(d, b))
        except evaluate.EvaluationError as exc:
            raise ctx.HTTPError(400, exc.one_line()) from None
        return Response(json.dumps(timing, allow_nan=False, default=str),
                        media_type="application/json")

    async def samples(request):
        pid = ctx.project_id(request)
        target = request.query_params.get("target")
        if not target:
            raise ctx.HTTPError(400, "target: missing; give ?target=NODE_ID&times=0,0.5,1")
        times = evaluate.parse_times(request.query_params.get("times"))
        doc = await services.document(pid)
        out = await ctx.blocking(services.build, pid, doc, lambda b, d:
                                 evaluate.node_samples(b.build(d), target, times))
        return JSONResponse(out)

    h = not_found_as_404(ctx)
    base = "/api/projects/{pid}"
    return [
        Route(base + "/export.{fmt}", h(export), methods=["GET"]),
        Route(base + "/assets", h(upload_asset), methods=["POST"]),
        Route(base + "/assets", h(list_assets), methods=["GET"]),
        Route(base + "/assets/{asset}/thumbnail.png", h(asset_thumbnail), methods=["GET"]),

        Route(base + "/assets/{sha}", h(delete_asset), methods=["DELETE"]),
        Route(base + "/history", h(list_history), methods=["GET"]),
        Route(base + "/history", h(take_snapshot), methods=["POST"]),
        Route(base + "/history/{sid}", h(snapshot_document), methods=["GET"]),
        Route(base + "/history/{sid}/scene.glb", h(snapshot_scene), methods=["GET"]),
        Route(base + "/history/{sid}/restore", h(restore), methods=["POST"]),
        Route(base + "/storyboard", h(storyboard), methods=["GET"]),
        Route(base + "/samples", h(samples), methods=["GET"]),
    ]
