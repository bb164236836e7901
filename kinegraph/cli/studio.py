"""``kinegraph studio [DIR]``: the collaborative studio server (Starlette on uvicorn).

Projects live in DIR (default ``./kinegraph-projects``) as SQLite databases. The
server listens on loopback by default; any other address needs ``--token``, and then
every request must carry it (the printed URL carries it once and sets a cookie).
Ctrl-C or SIGTERM stops it cleanly: rooms are flushed and databases closed.
"""

from __future__ import annotations

import ipaddress
import re
import sys


def add_arguments(parser) -> None:
    parser.add_argument("dir", nargs="?", default="kinegraph-projects", metavar="DIR",
                        help="folder of the projects (default ./kinegraph-projects)")
    parser.add_argument("--host", default="127.0.0.1",
                        help="address to listen on (default 127.0.0.1; others need --token)")
    parser.add_argument("--port", type=int, default=8600, help="port (default 8600)")
    parser.add_argument("--token", default=None,
                        help="a secret every request must carry (required off loopback)")
    parser.add_argument("--open", action="store_true", help="open the studio in a browser")
    parser.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                        help="render jobs' frames on this Dask cluster (see docs/farm.md)")


def is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def _cannot_listen(host: str, port: int) -> str | None:
    """Why ``host:port`` cannot be bound (None when it can): a one-line reason beats
    the server's traceback."""
    import socket

    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
        family, kind, proto, _, address = infos[0]
        with socket.socket(family, kind, proto) as probe:
            probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            probe.bind(address)
    except OSError as exc:
        return exc.strerror or str(exc)
    return None


def summary(projects: list[dict], unreadable: list[str], root) -> str:
    """One line about the projects found: how many, the newest, the unreadable ones."""
    count = f"{len(projects)} project{'' if len(projects) == 1 else 's'} in {root}"
    if projects:
        count += f", newest {projects[0]['name']!r}"
    if unreadable:
        count += (f"; {len(unreadable)} unreadable file{'' if len(unreadable) == 1 else 's'} "
                  f"left alone ({', '.join(unreadable[:3])}{', …' if len(unreadable) > 3 else ''})")
    return count


def run(args) -> int:
    if not is_loopback(args.host) and not args.token:
        print(f"kinegraph: error: --host {args.host} is not a loopback address; give --token "
              "TOKEN so that only people with the token can connect", file=sys.stderr)
        return 2
    if args.scheduler is not None and not re.fullmatch(r"(tcp|tls|ws|wss)://[^\s/]+(:\d+)?/?", args.scheduler):
        print(f"kinegraph: error: --scheduler {args.scheduler!r}: give a Dask scheduler address "
              "such as tcp://10.0.0.5:8786", file=sys.stderr)
        return 2
    if not 0 < args.port < 65536:
        print(f"kinegraph: error: --port {args.port}: expected 1–65535", file=sys.stderr)
        return 2
    problem = _cannot_listen(args.host, args.port)
    if problem:
        print(f"kinegraph: error: cannot listen on {args.host} port {args.port} ({problem}); "
              "choose another --port", file=sys.stderr)
        return 2
    import logging

    import uvicorn

    from kinegraph.studio.app import MAX_MESSAGE, create_app
    from kinegraph.studio.store import ProjectStore

    store = ProjectStore(args.dir)
    projects, unreadable = store.scan()
    host = f"[{args.host}]" if ":" in args.host else args.host
    url = f"http://{host}:{args.port}/" + (f"?token={args.token}" if args.token else "")
    print(f"kinegraph studio: {url}", flush=True)
    print(f"kinegraph studio: {summary(projects, unreadable, store.root)}", flush=True)
    logging.basicConfig(level=logging.WARNING)

    class Server(uvicorn.Server):
        def handle_exit(self, sig, frame):
            super().handle_exit(sig, frame)
            # stop cleanly with exit status 0 instead of re-raising the signal afterwards
            self._captured_signals.clear()

        async def startup(self, sockets=None):
            await super().startup(sockets=sockets)
            if args.open and self.started:   # the page is served now: open it
                import threading
                import webbrowser

                threading.Thread(target=webbrowser.open, args=[url], daemon=True).start()

    config = uvicorn.Config(create_app(store.root, token=args.token, scheduler=args.scheduler), host=args.host,
                            port=args.port, log_level="warning", ws_max_size=MAX_MESSAGE,
                            lifespan="on")
    server = Server(config)
    server.run()
    print("kinegraph studio: stopped", flush=True)
    return 0 if server.started else 1
