"""A Yjs room that commits every document update to its store before relaying it.

``pycrdt-websocket``'s YRoom sends an update to the other clients and writes it to its
YStore as two independent tasks, so a server killed between the two has told clients
about edits it never stored. :class:`CommitFirstRoom` changes only that order, and
leaves merging to Yjs (pycrdt):

- the updates the document takes (from clients, or from the server itself) queue up;
  the relay task takes every update waiting, merges them with ``pycrdt.merge_updates``
  into one, writes that in one SQLite transaction (a group commit: under load one
  commit carries many updates), and only then sends it to the clients;
- a sync step 2 reply (the document state a joining client asks for) is held until
  every update the document had taken when the reply was queued is committed.

A store write that fails is retried (with a growing pause, logged) and nothing is
relayed meanwhile: clients may see edits late, never edits that are not stored.

Incoming messages are screened: anything but a Yjs sync (0) or awareness (1) message,
awareness messages over :data:`MAX_AWARENESS` bytes or that do not decode, are dropped
(logged) before the room forwards them; a sync message that pycrdt cannot apply is
dropped and logged too. The connection stays open in both cases.
"""

from __future__ import annotations

import json
import logging
import time
from collections import deque

import anyio
from pycrdt import Decoder, YMessageType, create_update_message, merge_updates, read_message
from pycrdt.websocket import YRoom, exception_logger

log = logging.getLogger("kinegraph.studio")
MAX_AWARENESS = 256 * 1024   # bytes: presence (name, colour, selection, camera) is small
MAX_BATCH = 512              # updates merged into one commit at most
SYNC_STEP2 = b"\x00\x01"     # message prefix: sync (0), step 2 (1)


def _awareness_ok(message: bytes) -> bool:
    """True when ``message`` (an awareness message, type byte included) decodes as the
    awareness protocol: a count, then per client an id, a clock and a JSON state."""
    decoder = Decoder(read_message(message[1:]))
    for _ in range(decoder.read_var_uint()):
        decoder.read_var_uint()
        decoder.read_var_uint()
        state = decoder.read_var_string()
        if state:
            json.loads(state)
    return True


class _AfterCommit:
    """A client channel whose sync step 2 replies wait for the room's store to catch up
    (the room's broadcast sends updates only after their commit already)."""

    def __init__(self, channel, room: CommitFirstRoom):
        self.channel = channel
        self.room = room

    @property
    def path(self) -> str:
        return self.channel.path

    def __aiter__(self):
        return self

    async def __anext__(self) -> bytes:
        return await self.channel.__anext__()

    async def recv(self) -> bytes:
        return await self.channel.recv()

    async def send(self, message: bytes) -> None:
        if message[:2] == SYNC_STEP2:
            await self.room.committed_up_to(self.room.applied)
        await self.channel.send(message)

    async def close(self) -> None:
        closer = getattr(self.channel, "close", None)
        if closer is not None:
            await closer()


class CommitFirstRoom(YRoom):
    """A YRoom (``ready=False`` at first) whose updates reach clients only after they
    are committed to ``ystore``; ``name`` labels its log lines."""

    def __init__(self, ystore, name: str):
        super().__init__(ready=False, ystore=ystore, exception_handler=exception_logger, log=log)
        self.name = name
        self.applied = 0     # updates the document has taken and queued for commit
        self.committed = 0   # of those, committed to the store (then relayed)
        self.dropped = 0     # incoming messages dropped as malformed
        # diagnosis: when each queued update was taken, and the last waits from that
        # to its commit (seconds) with the size of the batch it was committed in
        self._taken: deque = deque()
        self.waits: deque = deque(maxlen=100_000)
        self.writes: deque = deque(maxlen=100_000)   # seconds each commit itself took
        self.batches = 0
        self._commit = anyio.Event()
        self.on_message = self._screen
        self.on_message_error = self._message_error

    # ---------------------------------------------------------------- incoming
    def _screen(self, message: bytes) -> bool:
        """True (drop it) for what is not a well-formed sync or awareness message."""
        if len(message) < 2 or message[0] not in (YMessageType.SYNC, YMessageType.AWARENESS):
            return self._drop(message, "not a Yjs sync or awareness message")
        if message[0] == YMessageType.AWARENESS:
            if len(message) > MAX_AWARENESS:
                return self._drop(message, f"awareness message over {MAX_AWARENESS} bytes")
            try:
                _awareness_ok(message)
            except Exception as exc:   # any decoding failure: the message is garbage
                return self._drop(message, f"awareness message does not decode ({exc!r:.80})")
        return False

    def _drop(self, message: bytes, why: str) -> bool:
        self.dropped += 1
        log.warning("project %s: dropped a %d-byte message: %s", self.name, len(message), why)
        return True

    def _message_error(self, exc: Exception, message: bytes, channel) -> bool:
        self._drop(message, f"pycrdt could not apply it ({exc!r:.120})")
        return True   # handled: the connection goes on with the next message

    async def serve(self, channel) -> None:
        await super().serve(_AfterCommit(channel, self))

    # ---------------------------------------------------------------- commit, then relay
    async def _watch_ready(self):
        await self.ready_event.wait()
        self._subscription = self.ydoc.observe(self._queue)
        self.ydoc_observed.set()

    def _queue(self, event) -> None:
        try:
            self._update_send_stream.send_nowait(event.update)
        except anyio.WouldBlock:   # 65 536 updates behind: the flush at close stores it
            log.error("project %s: the commit queue is full; an update waits for the "
                      "room's final flush", self.name)
            return
        except Exception:   # the room is stopping
            return
        self._taken.append(time.perf_counter())
        self.applied += 1

    def relay_stats(self) -> str | None:
        """One line on the updates relayed so far: how many, in how many commits, and
        the wait from taking an update to its commit (then it is sent), p50/p99."""
        if not self.waits:
            return None
        def pct(values, q):
            values = sorted(values)
            return 1e3 * values[min(len(values) - 1, int(q * len(values)))]

        return (f"{self.committed} updates in {self.batches} commits; taken → committed "
                f"p50 {pct(self.waits, 0.5):.1f} ms, p99 {pct(self.waits, 0.99):.1f} ms "
                f"(last {len(self.waits)}); the commit itself p50 {pct(self.writes, 0.5):.1f} ms, "
                f"p99 {pct(self.writes, 0.99):.1f} ms")

    async def committed_up_to(self, count: int) -> None:
        """Return once ``count`` updates are committed."""
        while self.committed < count:
            await self._commit.wait()

    async def _write(self, update: bytes) -> None:
        pause = 0.05
        while True:
            try:
                await self.ystore.write(update)
                return
            except Exception:
                log.exception("project %s: storing an update failed; retrying in %.2f s "
                              "(nothing is relayed meanwhile)", self.name, pause)
                await anyio.sleep(pause)
                pause = min(2 * pause, 5.0)

    async def _broadcast_updates(self):
        async with self.ystore.start_lock:
            if not self.ystore.started.is_set():
                await self._task_group.start(self.ystore.start)
        stream = self._update_receive_stream
        async with stream:
            async for update in stream:
                if self._task_group.cancel_scope.cancel_called:
                    return
                batch = [update]
                while len(batch) < MAX_BATCH:
                    try:
                        batch.append(stream.receive_nowait())
                    except anyio.WouldBlock:
                        break
                merged = batch[0] if len(batch) == 1 else merge_updates(*batch)
                began = time.perf_counter()
                await self._write(merged)
                now = time.perf_counter()
                self.writes.append(now - began)
                for _ in batch:
                    if self._taken:
                        self.waits.append(now - self._taken.popleft())
                self.batches += 1
                self.committed += len(batch)
                self._commit.set()
                self._commit = anyio.Event()
                if self.clients:
                    message = create_update_message(merged)
                    for client in self.clients:
                        self._task_group.start_soon(client.send, message)
