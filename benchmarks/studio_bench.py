"""The studio server under measurement: rebuild latency, collaboration latency under
load, memory per idle room, and start-up time.

(a) rebuild: the ``luxo`` template (23 nodes, 26 tracks, 11 segments); each round edits
    one key of one track and times the path a room takes after an edit (the document
    read back, its version hash, the build and the glTF export written atomically),
    with the room's warm builder (meshes cached by recipe) and with a new builder
    (a cold build, every mesh made again). Also end to end: a Yjs client's edit of a
    key until its ``status.scene_version`` changes (includes the 50 ms debounce).
(b) load: ``--clients`` Yjs clients (over ``--processes`` client processes) edit one
    luxo project for ``--duration`` seconds, each setting its own node's ``tag``
    (``<client:seq:send time>``) ``--rate`` times a second. ``--verifiers`` of them
    are full clients (a pycrdt Provider applies every update to a Y.Doc; at the end
    their documents must hold every client's last edit); the others are raw-frame
    clients: they make their edits with a Y.Doc of their own and send them as Yjs
    sync updates, but only search the frames the server relays for tags, without
    applying them — so the measurement is not limited by 50 Y.Docs decoding every
    update on two cores. Every (receiver, sender, seq) delivery is counted; for every
    update, the time from its send to its arrival at every other client (wall clock,
    one machine), p50/p99; the server's own wait from taking an update to its commit
    (logged at room close with KINEGRAPH_RELAY_STATS=1); the updates per second; the
    CPU time of the server and of its build worker.
(c) memory: the server's resident set with 100 rooms open and idle (luxo projects,
    or ``--room-template``, each built once), against the server with none.
(d) start-up: ``kinegraph studio DIR`` until ``GET /`` answers 200, with an empty
    folder and with the 100 projects of (c); bytecode compiled beforehand (as in an
    installed package).

Run:  .venv/bin/python benchmarks/studio_bench.py [--duration 30] [--clients 50]
      [--rate 2] [--processes 3] [--verifiers 2] [--rooms 100] [--room-template luxo]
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
import re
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
            env={**os.environ, "PYTHONPATH": str(ROOT), "KINEGRAPH_RELAY_STATS": "1"},
            stdout=self.log, stderr=subprocess.STDOUT)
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

    def worker_rss_mb(self) -> float:
        """The resident set of the server's scene build workers."""
        from kinegraph.studio.build_pool import PROCESS_NAME

        total = 0.0
        pid = self.proc.pid
        with contextlib.suppress(OSError):
            for child in Path(f"/proc/{pid}/task/{pid}/children").read_text().split():
                with contextlib.suppress(OSError):
                    if Path(f"/proc/{child}/comm").read_text().strip() != PROCESS_NAME:
                        continue
                    for line in Path(f"/proc/{child}/status").read_text().splitlines():
                        if line.startswith("VmRSS:"):
                            total += int(line.split()[1]) / 1024
        return total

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
TAG = re.compile(rb"<(\d+):(\d+):(\d+\.\d+)>")


def _tag(i: int, seq: int) -> str:
    """What client ``i`` writes as its ``seq``-th edit: its id, the edit's number and
    the send time, readable in the raw bytes of any update that carries it."""
    return f"<{i}:{seq}:{time.time():.6f}>"


async def _verifier(port, pid, i, total, t_end, rate, out):
    """A full client: a pycrdt Provider applies every update to its Y.Doc; an arrival
    is an observed change of another client's ``tag``."""
    from pycrdt import Map

    async with yclient(port, pid) as doc:
        nodes = doc.get("nodes", type=Map)
        nodes[f"bench-{i}"] = Map({"kind": "group", "tag": ""})

        def on_change(events):
            now = time.time()
            for event in events:
                if "tag" not in getattr(event, "keys", {}):
                    continue
                m = TAG.fullmatch(str(event.target.get("tag", "")).encode())
                if m and int(m[1]) != i:
                    out["full_latencies"].append(now - float(m[3]))
                    out["got"].add((i, int(m[1]), int(m[2])))
        sub = nodes.observe_deep(on_change)
        await _edits(doc, nodes[f"bench-{i}"], i, total, t_end, rate, out, None)
        await asyncio.sleep(3.0)   # let the last updates arrive
        nodes.unobserve(sub)
        # the document it ends with holds every client's last edit
        out["final"][i] = {k: str(v.get("tag", "")) for k, v in nodes.items() if k.startswith("bench-")}


async def _raw(port, pid, i, total, t_end, rate, out):
    """A cheap client: it makes its own edits with a small Y.Doc of its own, sends
    them as Yjs sync updates, and reads what the server relays as raw WebSocket frames
    without applying them: an arrival is another client's tag found in a frame."""
    import websockets
    from pycrdt import Doc, Map, create_update_message
    from websockets.asyncio.client import connect

    async with connect(f"ws://127.0.0.1:{port}/yjs/{pid}", max_size=None) as ws:
        doc = Doc()
        pending = []
        doc.observe(lambda event: pending.append(event.update))
        nodes = doc.get("nodes", type=Map)
        nodes[f"bench-{i}"] = Map({"kind": "group", "tag": ""})

        async def flush():
            while pending:
                await ws.send(create_update_message(pending.pop(0)))

        async def receive():
            with contextlib.suppress(websockets.ConnectionClosed):
                async for frame in ws:
                    now = time.time()
                    for m in TAG.finditer(bytes(frame)):
                        if int(m[1]) != i and (i, int(m[1]), int(m[2])) not in out["got"]:
                            out["got"].add((i, int(m[1]), int(m[2])))
                            out["latencies"].append(now - float(m[3]))
        reader = asyncio.create_task(receive())
        await flush()
        await _edits(doc, nodes[f"bench-{i}"], i, total, t_end, rate, out, flush)
        await asyncio.sleep(3.0)   # let the last updates arrive
        reader.cancel()


async def _edits(doc, node, i, total, t_end, rate, out, flush):
    period = 1.0 / rate
    seq = 0
    await asyncio.sleep(max(0.0, out["start_at"] - time.time()) + period * (i / total))  # spread out
    while time.time() < t_end:
        with doc.transaction():
            node["tag"] = _tag(i, seq)
        if flush is not None:
            await flush()
        out["sent"][i] = seq + 1
        seq += 1
        await asyncio.sleep(period)


def _load_worker(port, pid, ids, verifiers, total, duration, rate, start_at, queue):
    """Client process: clients ``ids`` (those in ``verifiers`` full ones, the others
    raw); puts what they measured."""
    async def main():
        out = {"latencies": [], "full_latencies": [], "got": set(), "sent": {}, "final": {},
               "start_at": start_at}
        t_end = start_at + duration
        await asyncio.gather(*((_verifier if i in verifiers else _raw)(port, pid, i, total, t_end, rate, out)
                               for i in ids))
        del out["start_at"]
        return out

    queue.put(asyncio.run(main()))


def bench_load(clients: int, duration: float, rate: float, processes: int, verifiers: int) -> dict:
    folder = Path(tempfile.mkdtemp()) / "projects"
    server = Server(folder)
    try:
        pid = new_project(server, "load")
        ctx = mp.get_context("spawn")
        queue = ctx.Queue()
        start_at = time.time() + 10 + clients * 0.1   # every client connected by then
        full = set(range(min(verifiers, clients)))
        # the verifiers in a process of their own (they cost the most), the rest spread
        groups = [sorted(full)] if full and processes > 1 else []
        rest = [i for i in range(clients) if i not in full or not groups]
        k = processes - len(groups)
        groups += [rest[j::k] for j in range(k) if rest[j::k]]
        workers = [ctx.Process(target=_load_worker, args=(server.port, pid, g, full, clients, duration,
                                                          rate, start_at, queue)) for g in groups]
        for w in workers:
            w.start()
        time.sleep(max(0.0, start_at - time.time()))
        cpu0, wcpu0 = _cpu_seconds(server.proc.pid), _worker_cpu_seconds(server.proc.pid)
        results = [queue.get(timeout=duration + 300) for _ in workers]
        cpu1, wcpu1 = _cpu_seconds(server.proc.pid), _worker_cpu_seconds(server.proc.pid)
        for w in workers:
            w.join()
    finally:
        server.stop()
    log_text = Path(server.log.name).read_text(errors="replace")
    relay = [line.split(": ", 2)[-1] for line in log_text.splitlines() if "taken → committed" in line]
    latencies = sorted(x for r in results for x in r["latencies"])          # raw clients
    full_latencies = sorted(x for r in results for x in r["full_latencies"])
    got = set().union(*(r["got"] for r in results))
    sent = {}
    final = {}
    for r in results:
        sent.update(r["sent"])
        final.update(r["final"])
    total_sent = sum(sent.values())
    # every client should see every edit of every other client (raw clients: every
    # relayed frame; verifiers: Yjs may coalesce two values of a field that arrive
    # together into one change, so their count is a lower bound)
    expected = {(r, who, seq) for r in range(clients) for who, n in sent.items() if who != r for seq in range(n)}
    raw_expected = {e for e in expected if e[0] not in full}
    missing_raw = raw_expected - got
    last = {f"bench-{who}": n - 1 for who, n in sent.items()}
    stale = [(v, node) for v, nodes_ in final.items() for node, n in last.items()
             if not (m := TAG.fullmatch(nodes_.get(node, "").encode())) or int(m[2]) != n]
    print(f"(b) {clients} clients ({len(full)} full pycrdt clients, {clients - len(full)} raw-frame clients) "
          f"editing one luxo project for {duration:.0f} s at {rate:g} updates/s each "
          f"({len(groups)} client processes):")
    print(f"    updates sent {total_sent} ({total_sent / duration:.0f}/s), relayed to {clients - 1} others: "
          f"{len(got)} arrivals of {len(expected)} ({100 * len(got) / max(len(expected), 1):.1f} %), "
          f"{len(got) / duration:.0f} deliveries/s; raw clients missed {len(missing_raw)} of "
          f"{len(raw_expected)}; verifiers ended with every client's last edit: {not stale}")
    if latencies:
        print(f"    send → arrival at a raw client (frame received): p50 {ms(percentile(latencies, 50))}  "
              f"p99 {ms(percentile(latencies, 99))}  max {ms(max(latencies))}  ({len(latencies)} arrivals)")
    if full_latencies:
        print(f"    send → applied in a full client's Y.Doc: p50 {ms(percentile(full_latencies, 50))}  "
              f"p99 {ms(percentile(full_latencies, 99))}  max {ms(max(full_latencies))}  "
              f"({len(full_latencies)} arrivals)")
    for line in relay:
        print(f"    server relay (its own count): {line}")
    print(f"    server CPU time during the run: {cpu1 - cpu0:.1f} s ({100 * (cpu1 - cpu0) / duration:.0f} % "
          f"of one core); its build worker {wcpu1 - wcpu0:.1f} s; load average {os.getloadavg()[0]:.1f}")
    return {"latencies": latencies, "full_latencies": full_latencies, "sent": total_sent}


def _worker_cpu_seconds(pid: int) -> float:
    """CPU time of the server's scene build workers (its children that name
    themselves so)."""
    from kinegraph.studio.build_pool import PROCESS_NAME

    total = 0.0
    with contextlib.suppress(OSError):
        for child in Path(f"/proc/{pid}/task/{pid}/children").read_text().split():
            with contextlib.suppress(OSError):
                if Path(f"/proc/{child}/comm").read_text().strip() == PROCESS_NAME:
                    total += _cpu_seconds(int(child))
    return total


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
        base, base_worker = server.rss_mb(), server.worker_rss_mb()
        pids = [new_project(server, f"room {i}", room_template) for i in range(rooms)]
        with httpx.Client(base_url=server.base, timeout=120) as http:
            for pid in pids:   # each room built once, then idle
                http.get(f"/api/projects/{pid}/scene.glb").raise_for_status()
        time.sleep(1.0)
        full, full_worker = server.rss_mb(), server.worker_rss_mb()
    finally:
        server.stop()
    print(f"(c) memory: server alone {base:.0f} MB; with {rooms} idle {room_template} rooms {full:.0f} MB "
          f"({(full - base) / rooms:.2f} MB per room); its build worker {base_worker:.0f} → "
          f"{full_worker:.0f} MB ({(full_worker - base_worker) / rooms:.2f} MB per room: builders, meshes)")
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
    parser.add_argument("--processes", type=int, default=3, help="client processes for the load test")
    parser.add_argument("--verifiers", type=int, default=2,
                        help="load-test clients that apply every update to a Y.Doc (the others read raw "
                             "frames; --verifiers 50 makes them all full clients)")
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
        bench_load(args.clients, args.duration, args.rate, args.processes, args.verifiers)
    if "memory" in args.only or "startup" in args.only:
        bench_memory_and_startup(args.rooms, args.starts, args.room_template)


if __name__ == "__main__":
    main()
