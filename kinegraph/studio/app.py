"""The studio's web application (Starlette): HTTP API and the Yjs WebSocket.

Routes (JSON unless said otherwise; errors are ``{"error": "one line"}`` with 4xx):

=======================================  ===============================================
``GET /api/projects``                    ``[{"id", "name", "created", "updated", "bytes"}]``
``POST /api/projects``                   ``{"name", "template": null | "vase" | "luxo" | "arm"}`` → ``{"id"}``
``GET /api/projects/{id}``               one project's entry
``PATCH /api/projects/{id}``             ``{"name"}`` renames (also ``meta.name``)
``POST /api/projects/{id}/duplicate``    ``{"name"?}`` → ``{"id"}``
``DELETE /api/projects/{id}``            moves the project to the trash folder
``GET /api/projects/{id}/scene.glb``     the built scene (binary glTF)
``GET /api/projects/{id}/project.kgproj``  the document as a ``.kgproj`` download
``POST /api/projects/import``            a ``.kgproj`` body (``?name=``) → ``{"id"}``
``WS /yjs/{id}``                         the Yjs sync + awareness protocol
=======================================  ===============================================

Exports, assets, history, storyboard timing and samples are routed by
:mod:`kinegraph.studio.project_routes`, render jobs by
:mod:`kinegraph.studio.render_routes` (see ``docs/studio.md``).

Security: with a token every request must carry it (``Authorization: Bearer T``,
``X-Kinegraph-Token: T``, the ``kinegraph_token`` cookie, or ``?token=T`` on a page
load, which sets that cookie); tokens are compared in constant time. WebSockets and
state-changing requests from a foreign ``Origin`` are refused; messages and uploads
have size limits; project ids are validated before they reach the file system.
"""

from __future__ import annotations

import contextlib
import hmac
import json
import logging
import pathlib
from http.cookies import SimpleCookie
from types import SimpleNamespace
from urllib.parse import parse_qs

import anyio
from starlette.applications import Starlette
from starlette.requests import Request
from starlette.responses import FileResponse, HTMLResponse, JSONResponse, Response
from starlette.routing import Mount, Route, WebSocketRoute
from starlette.staticfiles import StaticFiles
from starlette.websockets import WebSocket, WebSocketDisconnect

from kinegraph.errors import KinegraphError
from kinegraph.studio import project_routes, render_routes
from kinegraph.studio.document import dumps, loads
from kinegraph.studio.services import Services
from kinegraph.studio.store import (
    ProjectError,
    ProjectStore,
    check_name,
    check_project_id,
)
from kinegraph.studio.templates import TEMPLATES, template

log = logging.getLogger("kinegraph.studio")
MAX_JSON_BODY = 64 * 1024            # bytes, for the small JSON requests
MAX_UPLOAD = 32 * 1024 * 1024        # bytes, a .kgproj upload
MAX_MESSAGE = 8 * 1024 * 1024        # bytes, one WebSocket message
COOKIE = "kinegraph_token"


class HTTPError(Exception):
    def __init__(self, status: int, message: str):
        super().__init__(message)
        self.status = status


def _error(status: int, message: str) -> JSONResponse:
    return JSONResponse({"error": " ".join(str(message).split())}, status_code=status)


def _headers(scope) -> dict:
    return {k.decode("latin-1").lower(): v.decode("latin-1") for k, v in scope.get("headers", [])}


def _same_origin(scope, allowed: frozenset) -> bool:
    """True without an Origin header (not a browser) or when the Origin is this
    server's (its Host) or one of ``allowed``."""
    headers = _headers(scope)
    origin = headers.get("origin")
    if origin is None:
        return True
    host = headers.get("host", "")
    return origin in allowed or origin in (f"http://{host}", f"https://{host}")


class TokenGuard:
    """ASGI middleware: every HTTP request and WebSocket must carry the token."""

    def __init__(self, app, token: str):
        self.app = app
        self.token = token.encode()

    def _given(self, scope) -> tuple[str | None, bool]:
        headers = _headers(scope)
        auth = headers.get("authorization", "")
        if auth.lower().startswith("bearer "):
            return auth[7:].strip(), False
        if "x-kinegraph-token" in headers:
            return headers["x-kinegraph-token"], False
        query = parse_qs(scope.get("query_string", b"").decode("latin-1"))
        if "token" in query:
            return query["token"][0], True
        cookie = SimpleCookie()
        with contextlib.suppress(Exception):
            cookie.load(headers.get("cookie", ""))
        return (cookie[COOKIE].value if COOKIE in cookie else None), False

    async def __call__(self, scope, receive, send):
        if scope["type"] not in ("http", "websocket"):
            return await self.app(scope, receive, send)
        given, from_query = self._given(scope)
        if given is None or not hmac.compare_digest(given.encode(), self.token):
            if scope["type"] == "websocket":
                await send({"type": "websocket.close", "code": 4401})
                return
            response = _error(401, "this studio needs its token: open the URL the server "
                                   "printed (…?token=…) or send 'Authorization: Bearer TOKEN'")
            return await response(scope, receive, send)
        if not (from_query and scope["type"] == "http"):
            return await self.app(scope, receive, send)

        async def send_with_cookie(message):
            if message["type"] == "http.response.start":
                value = f"{COOKIE}={given}; HttpOnly; SameSite=Strict; Path=/"
                message = {**message, "headers": [*message.get("headers", []),
                                                  (b"set-cookie", value.encode())]}
            await send(message)

        return await self.app(scope, receive, send_with_cookie)


class _Channel:
    """A Starlette WebSocket as the byte channel pycrdt's rooms serve."""

    def __init__(self, websocket: WebSocket, path: str):
        self._ws = websocket
        self._path = path

    @property
    def path(self) -> str:
        return self._path

    def __aiter__(self):
        return self

    async def __anext__(self) -> bytes:
        try:
            message = await self._ws.receive()
        except (WebSocketDisconnect, RuntimeError):
            raise StopAsyncIteration from None
        if message["type"] == "websocket.disconnect":
            raise StopAsyncIteration
        data = message.get("bytes")
        if data is None or len(data) > MAX_MESSAGE:
            # text frames are not Yjs; oversized frames are refused: drop this client
            with contextlib.suppress(Exception):
                await self._ws.close(1003 if data is None else 1009)
            raise StopAsyncIteration
        return data

    async def send(self, message: bytes) -> None:
        with contextlib.suppress(Exception):  # a client gone: the room removes it
            await self._ws.send_bytes(message)

    async def recv(self) -> bytes:
        return await self.__anext__()

    async def close(self) -> None:
        with contextlib.suppress(Exception):
            await self._ws.close(1012)  # "service restart": the client should reconnect


def create_app(root, token: str | None = None, allowed_origins=(), debounce: float = 0.05,
               render_workers: int = 2, scheduler: str | None = None, build_workers: int = 1):
    """The Starlette application serving the projects under ``root``; render jobs run
    on ``render_workers`` processes (their frames on the Dask cluster at ``scheduler``
    when one is given); rooms rebuild their scenes in ``build_workers`` processes (0:
    in threads of the server's process)."""
    projects = ProjectStore(root)
    services = Services(projects, workers=render_workers, scheduler=scheduler)
    rooms = services.make_rooms(debounce=debounce, build_workers=build_workers)
    allowed = frozenset(allowed_origins)

    async def blocking(fn, *args):
        return await anyio.to_thread.run_sync(fn, *args)

    async def body_json(request: Request, limit: int = MAX_JSON_BODY) -> dict:
        body = await _read_body(request, limit)
        if not body.strip():
            return {}
        try:
            data = json.loads(body)
        except (ValueError, UnicodeDecodeError) as exc:
            raise HTTPError(400, f"request body: not JSON ({exc})") from None
        if not isinstance(data, dict):
            raise HTTPError(400, "request body: expected a JSON object")
        return data

    def project_id(request: Request) -> str:
        pid = check_project_id(request.path_params["pid"])
        if not projects.exists(pid):
            raise HTTPError(404, f"project {pid!r}: no such project")
        return pid

    async def new_project(name: str, doc: dict) -> str:
        pid = await blocking(projects.create, name)
        room = await rooms.get(pid)
        doc = dict(doc)
        doc["meta"] = {**(doc.get("meta") or {}), "name": name}
        room.write(doc)
        return pid

    # ------------------------------------------------------------------ routes
    async def list_projects(request):
        return JSONResponse(await blocking(projects.list))

    async def create_project(request):
        data = await body_json(request)
        name = check_name(data.get("name", "untitled"))
        which = data.get("template")
        if which is not None and which not in TEMPLATES:
            raise HTTPError(400, f"template {str(which)[:40]!r}: expected null or one of "
                                 + ", ".join(sorted(TEMPLATES)))
        pid = await new_project(name, template(which))
        return JSONResponse({"id": pid}, status_code=201)

    async def get_project(request):
        return JSONResponse(await blocking(projects.info, project_id(request)))

    async def rename_project(request):
        pid = project_id(request)
        data = await body_json(request)
        if "name" not in data:
            raise HTTPError(400, "name: missing; send {\"name\": \"new name\"}")
        name = check_name(data["name"])
        await blocking(projects.rename, pid, name)
        room = await rooms.get(pid)
        from pycrdt import Map  # pycrdt on first use: start-up speed

        room.ydoc.get("meta", type=Map)["name"] = name
        return JSONResponse(await blocking(projects.info, pid))

    async def duplicate_project(request):
        pid = project_id(request)
        data = await body_json(request)
        info = await blocking(projects.info, pid)
        name = check_name(data.get("name") or f"{info['name']} copy")
        if pid in rooms.rooms:
            await rooms.rooms[pid].flush()
        new = await blocking(projects.duplicate, pid, name)
        room = await rooms.get(new)
        from pycrdt import Map  # pycrdt on first use: start-up speed

        room.ydoc.get("meta", type=Map)["name"] = name
        return JSONResponse({"id": new}, status_code=201)

    async def delete_project(request):
        pid = project_id(request)
        await rooms.close(pid)
        await blocking(projects.trash, pid)
        return JSONResponse({"id": pid, "trashed": True})

    async def scene(request):
        pid = project_id(request)
        room = await rooms.get(pid)
        with anyio.move_on_after(60):
            await room.built.wait()
        path = projects.scene_path(pid)
        version = str(room.version)
        try:
            # read whole, at once: a rebuild replaces the file, and a response streamed from
            # the path could end with the next build's bytes after this one's length
            data = await blocking(path.read_bytes)
        except FileNotFoundError:
            raise HTTPError(503, f"project {pid!r}: the scene is not built yet; retry") from None
        return Response(data, media_type="model/gltf-binary",
                        headers={"Cache-Control": "no-store", "X-Scene-Version": version})

    async def download(request):
        pid = project_id(request)
        room = await rooms.get(pid)
        info = await blocking(projects.info, pid)
        safe = "".join(c if c.isalnum() or c in "-_" else "_" for c in info["name"])[:60] or pid
        return Response(dumps(room.read()), media_type="application/json",
                        headers={"Content-Disposition": f'attachment; filename="{safe}.kgproj"'})

    async def upload(request):
        body = await _read_body(request, MAX_UPLOAD)
        try:
            doc = loads(body)
        except KinegraphError as exc:
            raise HTTPError(400, exc.one_line()) from None
        name = request.query_params.get("name") or (doc.get("meta") or {}).get("name") or "imported"
        pid = await new_project(check_name(str(name)), doc)
        return JSONResponse({"id": pid}, status_code=201)

    async def index(request):
        return _web_index()

    async def yjs(websocket: WebSocket):
        pid = websocket.path_params["pid"]
        try:
            check_project_id(pid)
            exists = projects.exists(pid)
        except ProjectError:
            exists = False
        if not _same_origin(websocket.scope, allowed):
            await websocket.close(4403)
            return
        if not exists:
            await websocket.close(4404)
            return
        try:
            room = await rooms.get(pid)
        except KinegraphError as exc:   # e.g. a damaged database: refuse this project only
            log.warning("project %s: WebSocket refused: %s", pid, exc.one_line())
            await websocket.close(4500)
            return
        await websocket.accept()
        try:
            await room.room.serve(_Channel(websocket, f"/yjs/{pid}"))
        except Exception:  # a broken client must not take its room down
            log.exception("project %s: a WebSocket client failed", pid)
        finally:
            rooms.release(pid)
        with contextlib.suppress(Exception):
            await websocket.close()

    def handled(endpoint):
        async def wrapper(request):
            try:
                if request.method not in ("GET", "HEAD") and not _same_origin(request.scope, allowed):
                    raise HTTPError(403, "request from a foreign origin refused")
                return await endpoint(request)
            except HTTPError as exc:
                return _error(exc.status, str(exc))
            except ProjectError as exc:
                return _error(404 if "no such project" in str(exc) else 400, exc.one_line())
            except KinegraphError as exc:
                return _error(400, exc.one_line())
        return wrapper

    @contextlib.asynccontextmanager
    async def lifespan(app):
        async with anyio.create_task_group() as tg:
            rooms.attach(tg)
            services.start(tg)
            try:
                yield
            finally:
                with anyio.CancelScope(shield=True):
                    await rooms.close_all()
                services.stop()   # the render processes are terminated, their jobs failed
                tg.cancel_scope.cancel()

    # exports, assets, history, storyboard, samples and render jobs (their own modules)
    helpers = SimpleNamespace(services=services, handled=handled, project_id=project_id,
                              body_json=body_json, read_body=_read_body, blocking=blocking,
                              HTTPError=HTTPError)
    routes = [
        Route("/", handled(index)),
        Route("/api/projects", handled(list_projects), methods=["GET"]),
        Route("/api/projects", handled(create_project), methods=["POST"]),
        Route("/api/projects/import", handled(upload), methods=["POST"]),
        Route("/api/projects/{pid}", handled(get_project), methods=["GET"]),
        Route("/api/projects/{pid}", handled(rename_project), methods=["PATCH"]),
        Route("/api/projects/{pid}", handled(delete_project), methods=["DELETE"]),
        Route("/api/projects/{pid}/duplicate", handled(duplicate_project), methods=["POST"]),
        Route("/api/projects/{pid}/scene.glb", handled(scene), methods=["GET"]),
        Route("/api/projects/{pid}/project.kgproj", handled(download), methods=["GET"]),
        *project_routes.routes(helpers),
        *render_routes.routes(helpers),
        WebSocketRoute("/yjs/{pid}", yjs),
        *_web_routes(handled(index)),
    ]
    async def no_route(request, exc):
        # the API's errors are JSON everywhere, also for a path or method it does not have
        if request.url.path.startswith("/api/"):
            what = "no such route" if exc.status_code == 404 else f"method {request.method} not allowed"
            return _error(exc.status_code, f"{request.method} {request.url.path}: {what}; the routes "
                          "are listed in docs/studio.md")
        return Response(exc.detail, status_code=exc.status_code, media_type="text/plain")

    app = Starlette(routes=routes, lifespan=lifespan,
                    exception_handlers={404: no_route, 405: no_route})
    app.state.projects = projects
    app.state.rooms = rooms
    app.state.services = services
    return TokenGuard(app, token) if token else app


async def _read_body(request: Request, limit: int) -> bytes:
    declared = request.headers.get("content-length")
    if declared is not None and declared.isdigit() and int(declared) > limit:
        raise HTTPError(413, f"request body: {declared} bytes; at most {limit} are accepted")
    chunks, size = [], 0
    async for chunk in request.stream():
        size += len(chunk)
        if size > limit:
            raise HTTPError(413, f"request body: more than {limit} bytes; at most {limit} are "
                                 "accepted")
        chunks.append(chunk)
    return b"".join(chunks)


# ---------------------------------------------------------------- the browser app
# web/ (TypeScript, Vite) is built by `make web` into static/: index.html and assets/.
# The same index.html answers `/` (the project list) and `/p/{id}` (a project); the app
# routes itself. Without a build, `/` says which command makes it.
STATIC = pathlib.Path(__file__).resolve().parent / "static"

_MISSING_BUILD = """<!doctype html><meta charset="utf-8"><title>kinegraph studio</title>
<h1>kinegraph studio</h1><p>The browser interface is not built in this checkout: run
<code>make web</code> in the kinegraph source folder (it runs <code>npm ci</code> and
<code>npm run build</code> in <code>web/</code>), then reload. The HTTP API is at
<a href="/api/projects">/api/projects</a> and the Yjs endpoint at <code>/yjs/{project_id}</code>.</p>
"""


def web_build_missing() -> str | None:
    """Why the browser app cannot be served (a one-line message naming `make web`),
    or None when its build is in place."""
    if (STATIC / "index.html").is_file():
        return None
    return f"the browser interface is not built ({STATIC / 'index.html'} is missing): run `make web`"


def _web_index() -> Response:
    if web_build_missing():
        return HTMLResponse(_MISSING_BUILD, status_code=503)
    return FileResponse(STATIC / "index.html", media_type="text/html",
                        headers={"Cache-Control": "no-cache"})


class _BuiltAssets:
    """``/static/…``: the build's files (StaticFiles refuses paths outside the folder);
    404 with a line naming `make web` when there is no build."""

    def __init__(self):
        self.files = StaticFiles(directory=STATIC, check_dir=False)

    async def __call__(self, scope, receive, send):
        missing = web_build_missing()
        if missing:
            return await _error(404, missing)(scope, receive, send)
        return await self.files(scope, receive, send)


def _web_routes(index) -> list:
    """The page routes of the browser app; ``/`` itself stays in the API's table."""
    if web_build_missing():
        log.warning("kinegraph studio: %s", web_build_missing())
    return [Route("/p/{pid}", index, methods=["GET"]),
            Mount("/static", app=_BuiltAssets(), name="static")]
