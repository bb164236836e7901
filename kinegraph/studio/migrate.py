"""Migrating studio documents from older schema versions.

``MIGRATIONS[v]`` turns a version-``v`` document into a version-``v + 1`` one; it
takes and returns a plain dict and must not mutate its argument. A document newer
than :data:`~kinegraph.studio.schema.SCHEMA_VERSION` is refused: an older server
cannot know what its new fields mean.
"""

from __future__ import annotations

import copy

from kinegraph.studio.schema import SCHEMA_VERSION, DocumentError


def _from_0(doc: dict) -> dict:
    """Version 0 (drafts written before the schema was numbered) had the same layout
    but no ``meta.schema_version``; it only gains the number."""
    doc = copy.deepcopy(doc)
    meta = doc.get("meta") if isinstance(doc.get("meta"), dict) else {}
    doc["meta"] = {**meta, "schema_version": 1}
    return doc


MIGRATIONS = {0: _from_0}


def document_version(doc: dict) -> int:
    """``meta.schema_version`` (0 when absent); raises DocumentError when not a whole
    number."""
    meta = doc.get("meta")
    version = meta.get("schema_version", 0) if isinstance(meta, dict) else 0
    if isinstance(version, bool) or not isinstance(version, (int, float)) or version != int(version) \
            or version < 0:
        raise DocumentError(f"meta.schema_version = {version!r:.40}: expected a whole number "
                            f"0–{SCHEMA_VERSION}")
    return int(version)


def migrate(doc: dict, migrations: dict | None = None, target: int = SCHEMA_VERSION) -> dict:
    """``doc`` brought to schema version ``target`` step by step (a new dict when it
    changed). Raises DocumentError for a newer document or a missing step."""
    steps = MIGRATIONS if migrations is None else migrations
    version = document_version(doc)
    if version > target:
        raise DocumentError(f"meta.schema_version = {version}: this document was written by a "
                            f"newer kinegraph (this one reads versions up to {target}); "
                            "upgrade kinegraph to open it")
    while version < target:
        step = steps.get(version)
        if step is None:
            raise DocumentError(f"meta.schema_version = {version}: no migration from version "
                                f"{version} to {version + 1}")
        doc = step(doc)
        version += 1
    return doc
