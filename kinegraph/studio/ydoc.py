"""The studio document as a Yjs document (pycrdt) and back.

Layout: each top-level key is a ``Y.Map``; in ``nodes``, ``tracks``, ``paths`` and
``increments`` every item is a ``Y.Map`` (so two users editing different fields of one
node merge); the storyboard's ``segments`` is a ``Y.Map`` of ``Y.Map``. Field values
inside an item (vectors, recipes, key lists) are plain JSON values, replaced whole
when edited. Yjs numbers are doubles: whole numbers come back as floats.
"""

from __future__ import annotations

from kinegraph.studio.schema import TOP_LEVEL

ITEM_MAPS = ("nodes", "tracks", "paths", "increments")


def _map(value):
    from pycrdt import Map  # pycrdt on first use: start-up speed

    return Map(dict(value))


def write(ydoc, doc: dict, keys=TOP_LEVEL) -> None:
    """Replace the top-level maps ``keys`` of ``ydoc`` by the JSON document ``doc``
    (in one transaction)."""
    from pycrdt import Map  # pycrdt on first use: start-up speed

    with ydoc.transaction():
        for top in keys:
            ymap = ydoc.get(top, type=Map)
            value = doc.get(top) or {}
            ymap.clear()
            if not isinstance(value, dict):
                continue
            for k, v in value.items():
                if top in ITEM_MAPS and isinstance(v, dict):
                    ymap[k] = _map(v)
                elif top == "storyboard" and k == "segments" and isinstance(v, dict):
                    ymap[k] = Map({sid: _map(s) if isinstance(s, dict) else s
                                   for sid, s in v.items()})
                else:
                    ymap[k] = v


def read(ydoc, keys=TOP_LEVEL) -> dict:
    """The JSON form of ``ydoc`` (a plain dict of the top-level maps ``keys``)."""
    from pycrdt import Map  # pycrdt on first use: start-up speed

    return {top: ydoc.get(top, type=Map).to_py() or {} for top in keys}
