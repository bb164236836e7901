"""HTTP routes of render jobs: submit, list, status, progress events, cancel, result,
delete.

See :mod:`kinegraph.studio.jobs` for the job lifecycle and ``docs/studio.md`` for the
contract. Progress is pushed as Server-Sent Events: one ``data: {status JSON}``
event per change, until the job reaches a final state (then the stream ends).
"""

from __future__ import annotations

import json

from starlette.responses import FileResponse, JSONResponse, StreamingResponse
from starlette.routing import Route

from kinegraph.studio.jobs import JobBusy, check_settings
from kinegraph.studio.project_routes import not_found_as_404


def routes(ctx) -> list[Route]:
    services = ctx.services
    jobs = services.jobs

    async def submit(request):
        pid = ctx.project_id(request)
        settings = check_settings(await ctx.body_json(request))
        if settings["matte"] is not None:   # a picture or video this project uploaded
            await ctx.blocking(services.assets.matte_file, services.projects.require(pid),
                               settings["matte"])
        doc = await services.document(pid)
        status = jobs.submit(pid, doc, settings)   # on the loop, like the runner
        return JSONResponse({"job": status["job"]}, status_code=201)

    async def of_project(request):
        pid = ctx.project_id(request)
        return JSONResponse(jobs.of_project(pid))

    async def status(request):
        return JSONResponse(jobs.get(request.path_params["job"]))

    async def events(request):
        job = request.path_params["job"]
        jobs.get(job)   # a missing job is a 404 before the stream starts

        async def stream():
            # ``retry``: a browser's EventSource reconnects after 1 s when the stream
            # ends early (the server stopping); it ends for good at a final state
            yield "retry: 1000\n\n"
            async for state in jobs.watch(job, services.stopping):
                yield ": keep-alive\n\n" if state is None else f"data: {json.dumps(state)}\n\n"

        return StreamingResponse(stream(), media_type="text/event-stream",
                                 headers={"Cache-Control": "no-store", "X-Accel-Buffering": "no"})

    async def cancel(request):
        return JSONResponse(jobs.cancel(request.path_params["job"]))  # on the loop, like the runner

    async def delete(request):
        try:
            return JSONResponse({"deleted": jobs.delete(request.path_params["job"])["job"]})
        except JobBusy as exc:   # queued or running: a conflict with its state
            raise ctx.HTTPError(409, exc.one_line()) from None

    async def result(request):
        job = request.path_params["job"]
        path, media = jobs.result(job)
        name = f"{job}{path.suffix}"
        return FileResponse(path, media_type=media,
                            headers={"Content-Disposition": f'attachment; filename="{name}"'})

    h = not_found_as_404(ctx)
    return [
        Route("/api/projects/{pid}/renders", h(submit), methods=["POST"]),
        Route("/api/projects/{pid}/renders", h(of_project), methods=["GET"]),
        Route("/api/renders/{job}", h(status), methods=["GET"]),
        Route("/api/renders/{job}", h(delete), methods=["DELETE"]),
        Route("/api/renders/{job}/events", h(events), methods=["GET"]),
        Route("/api/renders/{job}/cancel", h(cancel), methods=["POST"]),
        Route("/api/renders/{job}/result", h(result), methods=["GET"]),
    ]
