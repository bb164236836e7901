"""Version history of a project: snapshots of its document, and restoring one.

Snapshots live in the project's database, table ``kinegraph_history``: ``id``
(increasing), ``time`` (seconds since the epoch), ``author`` (who asked, or
``"auto"``), ``updates`` (document edits since the previous snapshot) and ``state``
(the document's JSON form without ``status``, zlib-compressed). A snapshot is taken
every :data:`EVERY` edits of a room's content and on demand.

A restore does not rewind the Yjs history: :func:`apply_difference` edits the live
document, field by field, until it equals the snapshot, as one new transaction that
every client receives. The state before the restore is snapshotted first, so nothing
is lost.
"""

from __future__ import annotations

import json
import sqlite3
import time
import zlib

from kinegraph.errors import KinegraphError
from kinegraph.studio.schema import TOP_LEVEL

EVERY = 200          # content edits between automatic snapshots
CONTENT = tuple(k for k in TOP_LEVEL if k != "status")
ITEM_MAPS = ("nodes", "tracks", "paths", "increments")
MAX_AUTHOR = 100


class HistoryError(KinegraphError):
    """A snapshot that does not exist, or a bad author."""


def check_author(author) -> str:
    if author is None:
        return "anonymous"
    if not isinstance(author, str) or len(author) > MAX_AUTHOR or any(ord(c) < 32 for c in author):
        raise HistoryError(f"author = {str(author)[:40]!r}: expected up to {MAX_AUTHOR} "
                           "printable characters")
    return author.strip() or "anonymous"


def _connect(db_path) -> sqlite3.Connection:
    db = sqlite3.connect(db_path, timeout=10)
    db.execute("CREATE TABLE IF NOT EXISTS kinegraph_history (id INTEGER PRIMARY KEY "
               "AUTOINCREMENT, time REAL, author TEXT, updates INTEGER, state BLOB)")
    return db


def snapshot(db_path, doc: dict, author: str, updates: int = 0) -> int:
    """Store ``doc`` (its content keys) as a new snapshot; its id."""
    content = {k: doc.get(k) or {} for k in CONTENT}
    blob = zlib.compress(json.dumps(content, sort_keys=True).encode("utf-8"))
    db = _connect(db_path)
    try:
        with db:
            cursor = db.execute("INSERT INTO kinegraph_history (time, author, updates, state) "
                                "VALUES (?, ?, ?, ?)", (time.time(), author, int(updates), blob))
        return int(cursor.lastrowid)
    finally:
        db.close()


def listing(db_path) -> list[dict]:
    """The snapshots, newest first: ``[{"id", "time", "author", "updates"}]``."""
    db = _connect(db_path)
    try:
        rows = db.execute("SELECT id, time, author, updates FROM kinegraph_history "
                          "ORDER BY id DESC").fetchall()
    finally:
        db.close()
    return [{"id": i, "time": t, "author": a, "updates": u} for i, t, a, u in rows]


def check_snapshot_id(value) -> int:
    if not (isinstance(value, str) and value.isdigit() and len(value) < 19):
        raise HistoryError(f"snapshot {str(value)[:30]!r}: expected a snapshot id (a whole "
                           "number from the history list)")
    return int(value)


def load(db_path, sid: int) -> dict:
    """The document of snapshot ``sid``."""
    db = _connect(db_path)
    try:
        row = db.execute("SELECT state FROM kinegraph_history WHERE id = ?", (sid,)).fetchone()
    finally:
        db.close()
    if row is None:
        raise HistoryError(f"snapshot {sid}: no such snapshot in this project's history")
    return json.loads(zlib.decompress(row[0]))


# ------------------------------------------------------------------ restoring
def _set_item(ymap, key, value, nested: bool) -> None:
    """Set ``ymap[key]`` as the document layout wants it (items as Y.Maps)."""
    from pycrdt import Map  # pycrdt on first use: start-up speed

    ymap[key] = Map(dict(value)) if nested and isinstance(value, dict) else value


def _merge_map(ymap, target: dict, nested: bool) -> None:
    """Edit ``ymap`` until its JSON form equals ``target``: deleted keys go, changed
    values are set; with ``nested``, an item that is a Y.Map on both sides is edited
    field by field (so an untouched field keeps its history)."""
    from pycrdt import Map  # pycrdt on first use: start-up speed

    for key in [k for k in ymap if k not in target]:
        del ymap[key]
    for key, value in target.items():
        current = ymap.get(key)
        plain = current.to_py() if isinstance(current, Map) else current
        if plain == value and key in ymap:   # a missing key reads as None too
            continue
        if nested and isinstance(current, Map) and isinstance(value, dict):
            _merge_map(current, value, nested=False)
        else:
            _set_item(ymap, key, value, nested)


def apply_difference(ydoc, doc: dict) -> None:
    """Edit the Yjs document ``ydoc`` (one transaction) so that its content equals the
    JSON document ``doc``."""
    from pycrdt import Map  # pycrdt on first use: start-up speed

    with ydoc.transaction():
        for top in CONTENT:
            ymap = ydoc.get(top, type=Map)
            target = doc.get(top) or {}
            if not isinstance(target, dict):
                target = {}
            if top == "storyboard":
                segments = target.get("segments")
                rest = {k: v for k, v in target.items() if k != "segments"}
                for key in [k for k in ymap if k not in target]:
                    del ymap[key]
                _merge_map_plain(ymap, rest)
                if isinstance(segments, dict):
                    current = ymap.get("segments")
                    if not isinstance(current, Map):
                        ymap["segments"] = current = Map()
                    _merge_map(current, segments, nested=True)
                elif "segments" in target:
                    ymap["segments"] = segments
            else:
                _merge_map(ymap, target, nested=top in ITEM_MAPS)


def _merge_map_plain(ymap, target: dict) -> None:
    for key, value in target.items():
        if ymap.get(key) != value or key not in ymap:
            ymap[key] = value


class Counter:
    """Counts the content edits of open rooms and says when a snapshot is due."""

    def __init__(self, every: int = EVERY):
        self.every = int(every)
        self.counts: dict[str, int] = {}
        self._watched: dict[str, object] = {}
        self._subscriptions: dict[str, list] = {}

    def watch(self, pid: str, ydoc, due) -> None:
        """Count the edits of ``ydoc`` (once per document object); call ``due(pid,
        count)`` when ``every`` edits have been made since the last snapshot."""
        from pycrdt import Map  # pycrdt on first use: start-up speed

        if self._watched.get(pid) is ydoc:
            return
        self._watched[pid] = ydoc

        def edited(events):   # one argument: pycrdt passes the transaction to a second
            self.counts[pid] = self.counts.get(pid, 0) + 1
            if self.counts[pid] >= self.every:
                count, self.counts[pid] = self.counts[pid], 0
                due(pid, count)

        # the subscriptions are kept: pycrdt drops an observer whose handle is collected
        self._subscriptions[pid] = [ydoc.get(top, type=Map).observe_deep(edited)
                                    for top in CONTENT]

    def taken(self, pid: str) -> int:
        """A snapshot was taken on demand: the edits since the previous one (reset)."""
        count = self.counts.get(pid, 0)
        self.counts[pid] = 0
        return count
