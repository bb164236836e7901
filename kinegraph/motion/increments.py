"""Incremental motion (Puppet Theater): per-frame increments applied together.

An object starts at its initial position. On every frame it turns by a rotation
increment (radians about x, y, z), is scaled by a scale factor and moves by a
translation increment, all at once; a sequence lasts 24 frames by default, and
sequences concatenate, each keeping or changing the previous increments.

Closed forms, for f frames into one sequence with increments (r, k, d):

* rotation: the object's Euler angles (order "xyz", about its own reference point)
  grow by r per frame — angles(f) = f·r, like a Puppet Theater atom's α, β, γ;
* scale: multiplicative, scale(f) = k**f per axis (k = 1 keeps the size);
* translation: additive, translation(f) = f·d.

Over several sequences the per-sequence amounts add up (angles, translations) or
multiply (scales). Frame f means "after f increments": frame 0 is the initial
position, and a 24-frame sequence ends at frame 24. Fractional frames interpolate
(linearly in angle and translation, geometrically in scale); frames outside
[0, frame_count] hold the end positions.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kinegraph import validate
from kinegraph.errors import MotionError
from kinegraph.motion._arrays import as_params
from kinegraph.motion.euler import euler_to_quaternion
from kinegraph.motion.quaternion import quat_to_matrix


def _triple(value, what: str, where: str) -> tuple[float, float, float]:
    try:
        array = np.array(value, dtype=np.float64).ravel()
    except (TypeError, ValueError, OverflowError):
        array = np.empty(0)
    if array.shape == (1,):
        array = np.repeat(array, 3)
    if array.shape != (3,) or not np.all(np.isfinite(array)):
        raise MotionError(f"Increments {where}: {what} {value!r} must be three finite numbers "
                          "(x, y, z) or one number for all three")
    return tuple(float(x) for x in array)


@dataclass(frozen=True)
class IncrementSequence:
    """One sequence: ``frames`` frames, each adding ``rotation`` (rad about x, y, z),
    multiplying by ``scale`` and adding ``translation`` (units)."""

    frames: int
    rotation: tuple[float, float, float]
    scale: tuple[float, float, float]
    translation: tuple[float, float, float]

    def to_dict(self) -> dict:
        return {"frames": self.frames, "rotation": list(self.rotation),
                "scale": list(self.scale), "translation": list(self.translation)}


def _sequence(frames, rotation, scale, translation, where: str) -> IncrementSequence:
    # a sequence lasts a whole number of frames, at least 1 (24 is customary)
    frames = validate.count(frames, f"Increments {where}: frames", MotionError, low=1,
                            kind="whole number of frames")
    k = _triple(scale, "scale", where)
    if min(k) <= 0:
        raise MotionError(f"Increments {where}: scale factors {k} must be positive (1 keeps "
                          "the size, 1.1 grows 10 % per frame)")
    return IncrementSequence(int(frames), _triple(rotation, "rotation", where), k,
                             _triple(translation, "translation", where))


class Increments:
    """A chain of incremental-motion sequences.

    ``Increments(rotation=(0, 0, 0), scale=(1, 1, 1), translation=(0, 0, 0),
    frames=24)`` is one sequence; ``.then(frames=24, rotation=..., ...)`` appends one
    (increments left out are kept from the last sequence) and
    ``Increments.sequence([...])`` concatenates several. Immutable.
    """

    def __init__(self, rotation=(0.0, 0.0, 0.0), scale=(1.0, 1.0, 1.0),
                 translation=(0.0, 0.0, 0.0), frames: int = 24, *,
                 _sequences: tuple[IncrementSequence, ...] | None = None):
        if _sequences is not None:
            self.sequences = _sequences
        else:
            self.sequences = (_sequence(frames, rotation, scale, translation,
                                        "sequence 0"),)
        self._prepare()

    def _prepare(self) -> None:
        seqs = self.sequences
        self._frames = np.array([s.frames for s in seqs], dtype=np.float64)
        self._starts = np.concatenate([[0.0], np.cumsum(self._frames)[:-1]])
        self._rotation = np.array([s.rotation for s in seqs])
        self._log_scale = np.log(np.array([s.scale for s in seqs]))
        self._translation = np.array([s.translation for s in seqs])

    @property
    def frame_count(self) -> int:
        """Total number of frames (increments) over all sequences."""
        return int(self._frames.sum())

    def duration(self, fps: float = 24.0) -> float:
        """Length in seconds at ``fps`` frames per second."""
        return self.frame_count / float(fps)

    def then(self, frames: int = 24, rotation=None, scale=None,
             translation=None) -> Increments:
        """These sequences followed by one more; None keeps the previous increment."""
        last = self.sequences[-1]
        new = _sequence(frames, last.rotation if rotation is None else rotation,
                        last.scale if scale is None else scale,
                        last.translation if translation is None else translation,
                        f"sequence {len(self.sequences)}")
        return Increments(_sequences=self.sequences + (new,))

    @classmethod
    def sequence(cls, parts) -> Increments:
        """Concatenate Increments objects (or dicts of Increments arguments) in order.

        In a dict, increments left out are kept from the previous sequence.
        """
        parts = list(parts)
        if not parts:
            raise MotionError("Increments.sequence: no sequences given; give a list of "
                              "Increments or of dicts such as {'frames': 24, 'rotation': ...}")
        result: Increments | None = None
        for n, part in enumerate(parts):
            if isinstance(part, Increments):
                result = part if result is None else Increments(
                    _sequences=result.sequences + part.sequences)
            elif isinstance(part, dict):
                unknown = set(part) - {"frames", "rotation", "scale", "translation"}
                if unknown:
                    raise MotionError(f"Increments.sequence: item {n} has unknown key(s) "
                                      f"{sorted(unknown)}; use frames, rotation, scale, "
                                      "translation")
                result = (cls(**part) if result is None else result.then(**part))
            else:
                raise MotionError(f"Increments.sequence: item {n} is {part!r}; give "
                                  "Increments objects or dicts")
        return result

    # -- evaluation -----------------------------------------------------------------
    def _elapsed(self, frames) -> tuple[np.ndarray, tuple]:
        flat, shape = as_params(frames)
        if not np.all(np.isfinite(flat)):
            raise MotionError("Increments.evaluate: frame numbers must be finite numbers")
        # (K, S): how many frames of each sequence have passed at each requested frame
        return np.clip(flat[:, None] - self._starts, 0.0, self._frames), shape

    def evaluate(self, frames) -> dict:
        """Position relative to the initial one at frame number(s) ``frames``.

        Returns a dict of ``translation`` (K, 3), ``rotation`` (K, 4) quaternions
        (w, x, y, z), ``scale`` (K, 3) and ``euler`` (K, 3) accumulated angles in
        radians (a scalar frame gives (3,), (4,), ...).
        """
        elapsed, shape = self._elapsed(frames)
        angles = elapsed @ self._rotation
        result = {"translation": elapsed @ self._translation,
                  "rotation": euler_to_quaternion(angles, "xyz"),
                  "scale": np.exp(elapsed @ self._log_scale),
                  "euler": angles}
        return {key: value.reshape(shape + value.shape[1:]) for key, value in result.items()}

    def matrices(self, frames) -> np.ndarray:
        """4×4 transforms T · R · S (scale and turn about the object's own origin, then
        move) at frame number(s) ``frames`` → (K, 4, 4)."""
        pose = self.evaluate(np.asarray(frames, dtype=np.float64).reshape(-1))
        count = pose["translation"].shape[0]
        m = np.zeros((count, 4, 4))
        m[:, :3, :3] = quat_to_matrix(pose["rotation"]) * pose["scale"][:, None, :]
        m[:, :3, 3] = pose["translation"]
        m[:, 3, 3] = 1.0
        return m.reshape(np.shape(frames) + (4, 4))

    # -- data -----------------------------------------------------------------------
    def to_dict(self) -> dict:
        return {"type": "Increments", "sequences": [s.to_dict() for s in self.sequences]}

    @classmethod
    def from_dict(cls, data: dict) -> Increments:
        try:
            parts = list(data["sequences"])
        except (KeyError, TypeError):
            raise MotionError(f"Increments.from_dict: {data!r} lacks a 'sequences' list") from None
        return cls.sequence([dict(p) for p in parts])

    def __eq__(self, other) -> bool:
        return isinstance(other, Increments) and self.sequences == other.sequences

    def __repr__(self) -> str:
        return f"Increments({len(self.sequences)} sequence(s), {self.frame_count} frames)"
