"""Where studio projects live on disk: one SQLite database per project, in WAL mode.

``DIR/projects/<id>.sqlite`` holds the project's Yjs updates (the tables of
``pycrdt-store``'s SQLiteYStore) and a small ``kinegraph_project`` table (name,
created, updated, seconds since the epoch). Deleting moves the database to
``DIR/trash/`` (never destroyed at once); ``DIR/scenes/<id>.glb`` is the last exported
scene, a cache that is rebuilt from the document when missing.

The operations here are short, synchronous SQLite calls; the server runs them in a
worker thread.
"""

from __future__ import annotations

import re
import secrets
import shutil
import sqlite3
import time
from pathlib import Path

from kinegraph.errors import KinegraphError

PROJECT_ID = re.compile(r"[A-Za-z0-9_-]{1,64}")   # whole ids only: used with fullmatch
MAX_NAME = 200


class ProjectError(KinegraphError):
    """A project that does not exist, or a bad project id or name."""


def check_project_id(pid) -> str:
    """A project id: 1–64 letters, digits, '_' or '-' (it becomes a file name)."""
    if not isinstance(pid, str) or not PROJECT_ID.fullmatch(pid):
        raise ProjectError(f"project id {str(pid)[:70]!r}: expected 1–64 characters from "
                           "A–Z a–z 0–9 _ -")
    return pid


def check_name(name) -> str:
    if not isinstance(name, str) or not name.strip() or len(name) > MAX_NAME \
            or any(ord(c) < 32 for c in name):
        raise ProjectError(f"name {str(name)[:40]!r}: expected 1–{MAX_NAME} printable characters")
    return name.strip()


class ProjectStore:
    """The projects under ``root`` (created when missing)."""

    def __init__(self, root):
        self.root = Path(root)
        self.projects = self.root / "projects"
        self.trash_dir = self.root / "trash"
        self.scenes = self.root / "scenes"
        for d in (self.projects, self.trash_dir, self.scenes):
            d.mkdir(parents=True, exist_ok=True)

    # ----------------------------------------------------------------- paths
    def db_path(self, pid: str) -> Path:
        return self.projects / f"{check_project_id(pid)}.sqlite"

    def scene_path(self, pid: str) -> Path:
        return self.scenes / f"{check_project_id(pid)}.glb"

    def exists(self, pid: str) -> bool:
        return self.db_path(pid).is_file()

    def require(self, pid: str) -> Path:
        path = self.db_path(pid)
        if not path.is_file():
            raise ProjectError(f"project {pid!r}: no such project")
        return path

    def _connect(self, path: Path) -> sqlite3.Connection:
        db = sqlite3.connect(path, timeout=10)
        try:
            db.execute("PRAGMA journal_mode=WAL")
        except sqlite3.DatabaseError as exc:   # not a database, or a damaged one
            db.close()
            raise ProjectError(f"project {path.stem!r}: its database {path.name} is unreadable "
                               f"({exc}); move it out of {path.parent} or restore it") from None
        return db

    def check_database(self, pid: str) -> Path:
        """The database of project ``pid``, once SQLite has opened it (a
        :class:`ProjectError` when it is missing or not a database)."""
        path = self.require(pid)
        self._connect(path).close()
        return path

    # ----------------------------------------------------------------- operations
    def create(self, name: str, pid: str | None = None) -> str:
        """A new, empty project database; its id."""
        name = check_name(name)
        pid = check_project_id(pid or secrets.token_hex(8))
        path = self.db_path(pid)
        if path.exists():
            raise ProjectError(f"project {pid!r}: already exists")
        now = time.time()
        with self._connect(path) as db:
            db.execute("CREATE TABLE IF NOT EXISTS kinegraph_project "
                       "(key TEXT PRIMARY KEY, value)")
            db.executemany("INSERT OR REPLACE INTO kinegraph_project VALUES (?, ?)",
                           [("name", name), ("created", now), ("updated", now)])
        db.close()
        return pid

    def info(self, pid: str) -> dict:
        path = self.require(pid)
        db = self._connect(path)
        try:
            rows = dict(db.execute("SELECT key, value FROM kinegraph_project").fetchall())
        except sqlite3.Error:
            rows = {}
        finally:
            db.close()
        return {"id": pid, "name": str(rows.get("name", pid)),
                "created": float(rows.get("created", path.stat().st_mtime)),
                "updated": float(rows.get("updated", path.stat().st_mtime)),
                "bytes": path.stat().st_size}

    def list(self) -> list[dict]:
        """Every readable project, most recently updated first."""
        return self.scan()[0]

    def scan(self) -> tuple[list[dict], list[str]]:
        """(every readable project, most recently updated first; the names of the files
        under ``projects/`` that are not readable project databases)."""
        out, unreadable = [], []
        for path in sorted(self.projects.glob("*.sqlite")):
            if not PROJECT_ID.fullmatch(path.stem):
                unreadable.append(path.name)
                continue
            try:
                out.append(self.info(path.stem))
            except (OSError, ProjectError, sqlite3.Error):   # e.g. not a database
                unreadable.append(path.name)
        return sorted(out, key=lambda p: -p["updated"]), unreadable

    def _set(self, pid: str, **values) -> None:
        db = self._connect(self.require(pid))
        try:
            with db:
                db.execute("CREATE TABLE IF NOT EXISTS kinegraph_project "
                           "(key TEXT PRIMARY KEY, value)")
                db.executemany("INSERT OR REPLACE INTO kinegraph_project VALUES (?, ?)",
                               list(values.items()))
        finally:
            db.close()

    def rename(self, pid: str, name: str) -> None:
        self._set(pid, name=check_name(name), updated=time.time())

    def touch(self, pid: str) -> None:
        self._set(pid, updated=time.time())

    def duplicate(self, pid: str, name: str) -> str:
        """A copy of project ``pid`` (through SQLite's backup, so the WAL is included)."""
        source = self.require(pid)
        new = check_project_id(secrets.token_hex(8))
        src = self._connect(source)
        dst = sqlite3.connect(self.db_path(new))
        try:
            src.backup(dst)
        finally:
            src.close()
            dst.close()
        now = time.time()
        self._set(new, name=check_name(name), created=now, updated=now)
        return new

    def trash(self, pid: str) -> Path:
        """Move project ``pid`` to the trash folder; its path there."""
        source = self.require(pid)
        stamp = time.strftime("%Y%m%dT%H%M%S", time.gmtime())
        target = self.trash_dir / f"{pid}-{stamp}-{secrets.token_hex(2)}.sqlite"
        # fold the WAL into the main file so that one file holds the whole project
        db = sqlite3.connect(source)
        try:
            db.execute("PRAGMA wal_checkpoint(TRUNCATE)")
        finally:
            db.close()
        shutil.move(source, target)
        for suffix in ("-wal", "-shm"):
            Path(f"{source}{suffix}").unlink(missing_ok=True)
        self.scene_path(pid).unlink(missing_ok=True)
        return target
