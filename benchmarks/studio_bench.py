"""The studio server under measurement: rebuild latency, collaboration latency under
load, memory per idle room, and start-up time.

(a) rebuild: the ``luxo`` template (23 nodes, 26 tracks, 11 segments); each round edits
    one key of one track and times the path a room takes after an edit (the document
    read back, its version hash, the build and the glTF export written atomically),
    with the room's warm builder (meshes cached by recipe) and with a new builder
    (a cold build, every mesh made again). Also end to end: a Yjs client's edit of a
    key until its ``status.scene_version`` changes (includes the 50 ms debounce).
(b) load: ``--clients`` real Yjs clients (pycrdt Provider over ``websockets``, spread
    over ``--processes`` client processes) edit one luxo project for ``--duration``
    seconds, each setting its own node's fields ``--rate`` times a second. For every
    update, the time from its send to its arrival at every other client (wall clock,
    one machine), p50/p99, and the updates per second the server relayed.
(c) memory: the server's resident set with 100 rooms open and idle (luxo projects,
    or ``--room-template``, each built once), against the server with none.
(d) start-up: ``kinegraph studio DIR`` until ``GET /`` answers 200, with an empty
    folder and with the 100 projects of (c); bytecode compiled beforehand (as in an
    installed package).

Run:  .venv/bin/python benchmarks/studio_bench.py [--duration 30] [--clients 50]
      [--rate 2] [--processes 4] [--rooms 100] [--room-template luxo]
      [--only rebuild load memory startup]
"""

from __future__ import annotations

import argparse
import asyncio
import compileall
import contextlib
import multiprocessing as mp
import os
import platform
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def percentile(values, q: float) -> float:
    ordered = sorted(values)
    if not ordered:
        return float("nan")
    return ordered[min(len(ordered) - 1, round(q / 100 * (len(ordered) - 1)))]


def ms(x: float) -> str:
    return f"{1000 * x:.1f} ms"


# ---------------------------------------------------------------------------- servers
def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Server:
    """A ``kinegraph studio`` subprocess (its output to a log file)."""

    def __init__(self, folder: Path):
        self.port = free_port()
        self.base = f"http://127.0.0.1:{self.port}"
        self.log = open(folder.parent / f"studio-{self.port}.log", "wb")  # noqa: SIM115 (closed in stop)
        self.started = time.perf_counter()
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "kinegraph", "studio", str(folder), "--port", str(self.port)],
            env={**os.environ, "PYTHONPATH": str(ROOT)}, stdout=self.log, stderr=subprocess.STDOUT)
        self.served = self._wait_served()
        self.served_cpu = _cpu_seconds(self.proc.pid)   # the server's CPU time until then

    def _wait_served(self) -> float:
        import httpx

        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError("the studio exited at start-up")
            with contextlib.suppress(httpx.HTTPError):
                if httpx.get(self.base + "/", timeout=2).status_code == 200:
                    return time.perf_counter() - self.started
            time.sleep(0.005)
        raise RuntimeError("the studio did not start")

    def rss_mb(self) -> float:
        for line in Path(f"/proc/{self.proc.pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
        return float("nan")

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(60)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.log.close()


def new_project(server: Server, name: str, template="luxo") -> str:
    import httpx

    r = httpx.post(server.base + "/api/projects", json={"name": name, "template": template}, timeout=120)
    r.raise_for_status()
    return r.json()["id"]


class _Channel:
    def __init__(self, ws, path):
        self.ws, self.path = ws, path

    def __aiter__(self):
        return self

    async def __anext__(self):
        import websockets

        try:
            return bytes(await self.ws.recv())
        except websockets.ConnectionClosed:
            raise StopAsyncIteration from None

    async def send(self, message):
        import websockets

        with contextlib.suppress(websockets.ConnectionClosed):
            await self.ws.send(message)

    async def recv(self):
        return await self.__anext__()


@contextlib.asynccontextmanager
async def yclient(port: int, pid: str):
    from pycrdt import Doc, Provider
    from websockets.asyncio.client import connect

    path = f"/yjs/{pid}"
    async with connect(f"ws://127.0.0.1:{port}{path}", max_size=None) as ws:
        doc = Doc()
        async with Provider(doc, _Channel(ws, path)) as provider:
            await asyncio.wait_for(provider.synced.wait(), 60)
            yield doc


# ---------------------------------------------------------------------------- (a) rebuild
def bench_rebuild(rounds: int) -> dict:
    from kinegraph.studio.builder import Builder
    from kinegraph.studio.rooms import CONTENT, document_version, export_scene
    from kinegraph.studio.templates import template

    doc = {k: v for k, v in template("luxo").items() if k in CONTENT}
    track = sorted(doc["tracks"])[0]
    out = Path(tempfile.mkdtemp()) / "scene.glb"
    warm = Builder()
    export_scene(warm, doc, out)   # the room's first build
    results = {}
    for label, builder_of in (("cached meshes", lambda: warm), ("cold build", Builder)):
        times, cpu = [], []
        for i in range(rounds):
            doc["tracks"][track]["keys"][1]["value"] = [-13.0 + 0.001 * i, 0.0, 2.43]
            builder = builder_of()
            t0, c0 = time.perf_counter(), time.process_time()
            document_version(doc)
            errors = export_scene(builder, doc, out)
            times.append(time.perf_counter() - t0)
            cpu.append(time.process_time() - c0)
            assert not errors, errors
        results[label] = times
        results[label + " CPU"] = cpu
    nodes = len(doc["nodes"])
    print(f"(a) rebuild after one key edit, luxo ({nodes} nodes, {len(doc['tracks'])} tracks, "
          f"{len(doc['storyboard']['segments'])} segments), {rounds} rounds, glb written:")
    for label, times in results.items():
        print(f"    {label:14s} p50 {ms(percentile(times, 50))}  p95 {ms(percentile(times, 95))}  "
              f"max {ms(max(times))}")
    return results


async def _end_to_end(port: int, pid: str, rounds: int) -> list[float]:
    from pycrdt import Map

    times = []
    async with yclient(port, pid) as doc:
        status = doc.get("status", type=Map)
        tracks = doc.get("tracks", type=Map)
        while not status.to_py().get("scene_version"):
            await asyncio.sleep(0.01)
        track = sorted(tracks.to_py())[0]
        for i in range(rounds):
            before = status.to_py().get("scene_version")
            keys = tracks[track]["keys"]
            keys[1] = {**keys[1], "value": [-12.0 + 0.001 * i, 0.0, 2.43]}
            t0 = time.perf_counter()
            tracks[track]["keys"] = keys
            while status.to_py().get("scene_version") == before:
                await asyncio.sleep(0.001)
            times.append(time.perf_counter() - t0)
            await asyncio.sleep(0.1)
    return times


def bench_end_to_end(rounds: int) -> list[float]:
    folder = Path(tempfile.mkdtemp()) / "projects"
    server = Server(folder)
    try:
        pid = new_project(server, "luxo")
        times = asyncio.run(_end_to_end(server.port, pid, rounds))
    finally:
        server.stop()
    print(f"    end to end (client edit → new status.scene_version, 50 ms debounce included): "
          f"p50 {ms(percentile(times, 50))}  p95 {ms(percentile(times, 95))}")
    return times


# ---------------------------------------------------------------------------- (b) load
def _load_worker(port, pid, ids, total, duration, rate, start_at, queue):
    """Client process: ``ids`` of the ``total`` clients; puts (latencies, sent, got)."""
    async def main():
        from pycrdt import Map

        latencies, sent = [], [0]
        got = {}
        async with contextlib.AsyncExitStack() as stack:
            docs = {}
            for i in ids:
                docs[i] = await stack.enter_async_context(yclient(port, pid))
                docs[i].get("nodes", type=Map)[f"bench-{i}"] = Map({"kind": "group", "sent": 0.0, "seq": -1})

            def observer(me):
                def on_change(events):
                    now = time.time()
                    for event in events:
                        keys = getattr(event, "keys", {})
                        if "sent" not in keys:
                            continue
                        node = event.target
                        who = node.get("who")
                        if who is None or who == me:
                            continue
                        latencies.append(now - node["sent"])
                        got[(who, int(node["seq"]))] = got.get((who, int(node["seq"])), 0) + 1
                return on_change

            maps = {i: docs[i].get("nodes", type=Map) for i in ids}
            subs = [maps[i].observe_deep(observer(i)) for i in ids]
            await asyncio.sleep(max(0.0, start_at - time.time()))
            t_end = time.time() + duration
            period = 1.0 / rate

            async def edit(i):
                node = docs[i].get("nodes", type=Map)[f"bench-{i}"]
                seq = 0
                await asyncio.sleep(period * (i / total))   # spread the clients over a period
                while time.time() < t_end:
                    with docs[i].transaction():
                        node["who"] = i
                        node["seq"] = seq
                        node["sent"] = time.time()
                    sent[0] += 1
                    seq += 1
                    await asyncio.sleep(period)
            await asyncio.gather(*(edit(i) for i in ids))
            await asyncio.sleep(3.0)   # let the last updates arrive
            for i, sub in zip(ids, subs, strict=True):
                maps[i].unobserve(sub)
        return latencies, sent[0], got

    queue.put(asyncio.run(main()))


def bench_load(clients: int, duration: float, rate: float, processes: int) -> dict:
    folder = Path(tempfile.mkdtemp()) / "projects"
    server = Server(folder)
    try:
        pid = new_project(server, "load")
        ctx = mp.get_context("spawn")
        queue = ctx.Queue()
        start_at = time.time() + 10 + clients * 0.1   # every client connected by then
        groups = [list(range(clients))[k::processes] for k in range(processes)]
        workers = [ctx.Process(target=_load_worker, args=(server.port, pid, g, clients, duration, rate,
                                                          start_at, queue)) for g in groups]
        for w in workers:
            w.start()
        cpu0 = _cpu_seconds(server.proc.pid)
        results = [queue.get(timeout=duration + 300) for _ in workers]
        cpu1 = _cpu_seconds(server.proc.pid)
        for w in workers:
            w.join()
    finally:
        server.stop()
    latencies = [x for r in results for x in r[0]]
    sent = sum(r[1] for r in results)
    got = {}
    for r in results:
        for k, v in r[2].items():
            got[k] = got.get(k, 0) + v
    # an arrival that Yjs coalesced (a newer value of the same field arrived first) counts
    # as not seen; report how many of the expected arrivals were observed
    expected = sent * (clients - 1)
    print(f"(b) {clients} clients editing one luxo project for {duration:.0f} s at {rate:g} updates/s "
          f"each ({processes} client processes):")
    print(f"    updates sent {sent} ({sent / duration:.0f}/s), relayed to {clients - 1} others: "
          f"{len(latencies)} arrivals of {expected} ({100 * len(latencies) / max(expected, 1):.1f} %), "
          f"{len(latencies) / duration:.0f} deliveries/s")
    print(f"    send → arrival at another client: p50 {ms(percentile(latencies, 50))}  "
          f"p99 {ms(percentile(latencies, 99))}  max {ms(max(latencies, default=float('nan')))}")
    print(f"    server CPU time during the run: {cpu1 - cpu0:.1f} s ({100 * (cpu1 - cpu0) / duration:.0f} % "
          "of one core, start-up of the clients included)")
    return {"latencies": latencies, "sent": sent}


def _cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


# ---------------------------------------------------------------------------- (c) memory, (d) start-up
def bench_memory_and_startup(rooms: int, starts: int, room_template: str = "luxo") -> None:
    import httpx

    compileall.compile_dir(str(ROOT / "kinegraph"), quiet=1)
    empty = Path(tempfile.mkdtemp()) / "projects"
    times, cpu = [], []
    for _ in range(starts):
        server = Server(empty)
        times.append(server.served)
        cpu.append(server.served_cpu)
        server.stop()
    folder = Path(tempfile.mkdtemp()) / "projects"
    server = Server(folder)
    try:
        time.sleep(1.0)
        base = server.rss_mb()
        pids = [new_project(server, f"room {i}", room_template) for i in range(rooms)]
        with httpx.Client(base_url=server.base, timeout=120) as http:
            for pid in pids:   # each room built once, then idle
                http.get(f"/api/projects/{pid}/scene.glb").raise_for_status()
        time.sleep(1.0)
        full = server.rss_mb()
    finally:
        server.stop()
    print(f"(c) memory: server alone {base:.0f} MB; with {rooms} idle {room_template} rooms {full:.0f} MB "
          f"({(full - base) / rooms:.2f} MB per room)")
    loaded = []
    for _ in range(starts):
        server = Server(folder)
        loaded.append(server.served)
        server.stop()
    print(f"(d) start-up to a served page (GET / → 200), {starts} starts: empty folder "
          f"median {statistics.median(times):.2f} s (min {min(times):.2f}); with {rooms} projects "
          f"median {statistics.median(loaded):.2f} s (min {min(loaded):.2f}); server CPU time until "
          f"served (empty folder) median {statistics.median(cpu):.2f} s")


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=30.0, help="load test length, s (default 30)")
    parser.add_argument("--clients", type=int, default=50)
    parser.add_argument("--rate", type=float, default=2.0, help="updates per second per client")
    parser.add_argument("--processes", type=int, default=4, help="client processes for the load test")
    parser.add_argument("--rounds", type=int, default=40, help="rebuild rounds")
    parser.add_argument("--rooms", type=int, default=100)
    parser.add_argument("--starts", type=int, default=5)
    parser.add_argument("--room-template", default="luxo", help="template of the idle rooms (default luxo)")
    parser.add_argument("--only", nargs="*", default=["rebuild", "load", "memory", "startup"])
    args = parser.parse_args(argv)
    sys.stdout.reconfigure(line_buffering=True)   # progress shows when piped to a file
    print(f"studio benchmark: Python {platform.python_version()}, {os.cpu_count()} cores, "
          f"load average {os.getloadavg()[0]:.1f}")
    if "rebuild" in args.only:
        bench_rebuild(args.rounds)
        bench_end_to_end(max(10, args.rounds // 2))
    if "load" in args.only:
        bench_load(args.clients, args.duration, args.rate, args.processes)
    if "memory" in args.only or "startup" in args.only:
        bench_memory_and_startup(args.rooms, args.starts, args.room_template)


if __name__ == "__main__":
    main()
