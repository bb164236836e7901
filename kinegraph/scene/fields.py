"""What materials, lights and cameras share: frozen records that make changed copies
(animation does this every frame) and turn into plain dictionaries (documents)."""

from __future__ import annotations

from dataclasses import fields, replace

from kinegraph.errors import SceneError


class Record:
    """Mixin for frozen dataclasses: ``with_(**changes)``, ``to_dict()``."""

    def with_(self, **changes):
        """A copy with some fields changed; an unknown field is a SceneError."""
        known = {f.name for f in fields(self)}
        for key in changes:
            if key not in known:
                raise SceneError(f"{type(self).__name__} {getattr(self, 'name', '')!r} has no "
                                 f"property {key!r}; valid: {', '.join(sorted(known))}")
        return replace(self, **changes)

    def to_dict(self) -> dict:
        """``{"type": class name, field: value, …}``."""
        return {"type": type(self).__name__, **{f.name: getattr(self, f.name) for f in fields(self)}}

    @classmethod
    def from_dict(cls, data: dict):
        """The record ``to_dict`` described (its ``type`` key is checked, then dropped)."""
        data = dict(data)
        kind = data.pop("type", cls.__name__)
        if kind != cls.__name__:
            raise SceneError(f"a {cls.__name__} cannot be made from a {kind!r} description")
        return cls(**data)
