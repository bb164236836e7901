"""Films on disk: H.264 MP4 (PyAV), looping animated GIF, PNG sequences.

Formats are chosen by the path:

=====================================  =============================================
path                                    written as
=====================================  =============================================
``film.mp4`` (also .m4v, .mov, .mkv)    H.264 (libx264 from PyAV's bundled FFmpeg;
                                        "h264", then MPEG-4 part 2 if it is missing),
                                        yuv420p, constant frame rate
``film.gif``                            animated GIF that loops for ever (see
                                        :mod:`kinegraph.io.gif`)
``out/frame_%04d.png``                  one PNG per frame, numbered by the pattern
``out/frames/`` (a directory, or a      ``frame_0000.png``, ``frame_0001.png``, … in it
path without an extension)
=====================================  =============================================

Frames are H×W×3 (or ×4) ``uint8`` arrays. They are encoded and written as they
arrive, so memory does not grow with the length of the film: MP4 keeps only the
encoder's look-ahead (a few dozen frames inside libx264), GIF the previous frame
(each frame is quantized to 255 colours without dithering and only what changed since
the previous frame is stored), PNG nothing. An alpha channel is kept in PNG files and
dropped for MP4 and GIF. H.264 in yuv420p needs an even width and height: an odd size
is padded by repeating the last column/row (``VideoWriter.size`` is the size written).
Any frame rate is accepted, fractional ones too (29.97 is stored as 2997/100, and
``Fraction(30000, 1001)`` exactly); GIF delays are whole centiseconds, so a GIF keeps
the film's duration but not an exact rate.

Nothing is written under the film's name until the film is complete (see
:mod:`kinegraph.io.atomic`): the frames go to a hidden temporary beside it (a staging
folder for a PNG sequence), which replaces the old film when the writer closes. An
exception or Ctrl-C before that leaves the old film as it was and no temporary.
"""

from __future__ import annotations

import contextlib
import os
import re
from collections.abc import Iterable, Iterator
from fractions import Fraction
from pathlib import Path
from typing import NamedTuple

import numpy as np

from kinegraph import validate
from kinegraph.errors import FormatError
from kinegraph.io.atomic import AtomicFile, AtomicFiles
from kinegraph.io.gif import GifStream

H264_EXTENSIONS = {".mp4": "mp4", ".m4v": "mp4", ".mov": "mov", ".mkv": "matroska"}
VALID = (".mp4 / .m4v / .mov / .mkv (H.264 video), .gif (looping animation), "
         "a PNG pattern such as out/frame_%04d.png, or a directory for a PNG sequence")
_PATTERN = re.compile(r"%0?(\d*)d")
DEFAULT_PNG_NAME = "frame_%04d.png"


# ------------------------------------------------------------ path kinds
def _kind(path: Path, text: str) -> str:
    """'h264', 'gif', 'png' (a numbered sequence) or 'dir' (a PNG sequence in a
    directory) for a path (``text`` is the path as given, trailing slash included)."""
    suffix = path.suffix.lower()
    if suffix in H264_EXTENSIONS:
        return "h264"
    if suffix == ".gif":
        return "gif"
    if suffix == ".png":
        matches = _PATTERN.findall(path.name)
        if len(matches) != 1 or "%" in _PATTERN.sub("", path.name):
            raise FormatError(f"PNG sequence path {text!r} needs exactly one frame-number pattern "
                              f"in its file name, such as {path.with_name(DEFAULT_PNG_NAME)}; "
                              "or give a directory")
        return "png"
    if path.is_dir() or text.endswith(("/", os.sep)) or suffix == "":
        return "dir"
    raise FormatError(f"cannot write video {text!r}: unknown extension {path.suffix!r}; valid: {VALID}")


def output_kind(path) -> str:
    """What :class:`VideoWriter` writes for ``path``: 'h264', 'gif', 'png' (a numbered
    pattern) or 'dir' (a PNG sequence folder); a FormatError listing the valid paths
    otherwise. Checks the name only: nothing is created."""
    return _kind(Path(path), os.fspath(path))


def frame_rate(fps) -> Fraction:
    """A frame rate (frames per second, in (0, 1000]) as the small fraction video
    containers store: ``24`` → 24, ``29.97`` or ``30000/1001`` → 30000/1001."""
    rate = validate.fps(fps, "frame rate", FormatError)
    exact = Fraction(fps) if isinstance(fps, (int, np.integer, Fraction)) else Fraction(rate)
    # a float like 29.97 or 30000/1001 evaluated: keep the small fraction it stands for
    return exact.limit_denominator(1001)


def _whole(value, what: str, high: int, rule: str) -> int:
    """``value`` as an int in [0, ``high``] (see :func:`kinegraph.validate.count`), or
    one error that says the whole ``rule``."""
    try:
        v = validate.count(value, what, FormatError)
    except FormatError:
        v = None
    if v is None or v > high:
        raise FormatError(f"{what} = {value!r}: expected {rule}")
    return v


def _check_image(image, index: int) -> np.ndarray:
    a = np.asarray(image)
    if a.dtype != np.uint8 or a.ndim != 3 or a.shape[2] not in (3, 4) or 0 in a.shape:
        raise FormatError(f"frame {index} is a {a.dtype} array of shape {a.shape}; expected "
                          "(height, width, 3) or (height, width, 4) uint8 pixels")
    return a


def _open_output(path: Path, kind: str):
    """The atomic output of a film (see :mod:`kinegraph.io.atomic`), opened at once so
    that a path that cannot be written fails before any frame is rendered: a temporary
    file for MP4 and GIF, a staging folder for a PNG sequence (for a pattern, the folder
    it names)."""
    if kind in ("h264", "gif"):
        if path.is_dir():
            raise FormatError(f"cannot write video {str(path)!r}: it is a directory; give a file "
                              f"name such as {str(path / 'film.mp4')!r}")
        return AtomicFile(path)
    folder = path if kind == "dir" else (path.parent if str(path.parent) else Path("."))
    return AtomicFiles(folder, folder=True)


def h264_codec() -> str:
    """The best H.264-capable encoder PyAV offers here (or MPEG-4 part 2 as a last resort)."""
    import av  # PyAV on first use: start-up speed

    for name in ("libx264", "h264", "libopenh264", "mpeg4"):
        try:
            av.codec.Codec(name, "w")
            return name
        except Exception:  # noqa: BLE001 - PyAV raises several types for a missing codec
            continue
    raise FormatError("PyAV's FFmpeg has no H.264 or MPEG-4 encoder; write a .gif or a PNG "
                      "sequence instead, or install a PyAV build with libx264")


# ---------------------------------------------------------------- writer
class VideoWriter:
    """Stream frames into a video file, a GIF or a PNG sequence.

    ``VideoWriter(path, fps=24, size=None)``; use it as a context manager and call
    :meth:`write` with each frame. ``size`` (width, height) is taken from the first
    frame when not given; every frame must have that size. ``codec`` overrides the
    encoder for MP4-like files (any PyAV encoder name); ``quality`` is libx264's CRF
    (0 lossless … 51 worst, default 18, visually lossless); ``options`` are passed to
    the encoder. ``loop`` is the GIF's repeat count (0 = for ever, None = play once).
    PNG sequences are numbered from ``start_number``.

    The film appears under ``path`` only when the writer closes normally; until then
    the frames go to a temporary beside it. If the block raises (Ctrl-C included), the
    temporary is removed and an existing file at ``path`` is left exactly as it was.
    Closing a writer that received no frame is an error (and writes nothing).
    PNG frames of a sequence replace the same names in an existing folder; other files
    there stay.
    """

    def __init__(self, path, fps=24, size=None, codec: str | None = None, quality: int = 18,
                 options: dict | None = None, loop: int | None = 0, start_number: int = 0):
        self.path = Path(path)
        self.kind = _kind(self.path, os.fspath(path))
        self.fps = frame_rate(fps)
        self.codec = codec
        self.quality = _whole(quality, "video quality", 51,
                              "libx264's CRF, a whole number 0–51 (0 lossless, 18 visually "
                              "lossless, 23 the usual default)")
        self.options = dict(options or {})
        self.loop = None if loop is None else _whole(
            loop, "GIF loop", 65535, "a repeat count 0–65535 (0: for ever) or None (play once)")
        self.start_number = int(start_number)
        self.frames_written = 0
        self.size = None if size is None else self._check_size(size)
        self.frame_size = self.size  # size of the frames given (before any padding)
        self._output = _open_output(self.path, self.kind)
        if self.kind == "dir":
            self.pattern = self.path / DEFAULT_PNG_NAME
        elif self.kind == "png":
            self.pattern = self.path
        if self.kind in ("dir", "png"):
            self._target = self._output.path / self.pattern.name  # frames wait in the stage
        else:
            self._target = self._output.path  # the temporary file, same extension
        self._container = None
        self._stream = None
        self._closed = False
        self._gif = None

    def __repr__(self) -> str:
        return f"VideoWriter({str(self.path)!r}, {self.kind}, {self.fps} fps, {self.frames_written} frames)"

    @property
    def partial_path(self) -> Path:
        """Where the frames go until the writer closes: a hidden temporary file beside
        ``path`` (a staging folder for a PNG sequence)."""
        return self._output.path

    @staticmethod
    def _check_size(size) -> tuple[int, int]:
        return validate.size(size, "video size", FormatError)

    # --------------------------------------------------------- context
    def __enter__(self) -> VideoWriter:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        self.close(_failing=exc)

    # ----------------------------------------------------------- write
    def write(self, image) -> None:
        """Encode one frame (H×W×3 or ×4 uint8) and write it out."""
        if self._closed:
            raise FormatError(f"video {str(self.path)!r} is already closed; open a new VideoWriter")
        index = self.frames_written
        a = _check_image(image, index)
        h, w = a.shape[:2]
        if self.frame_size is None:
            self.frame_size = (w, h)
        if (w, h) != self.frame_size:
            fw, fh = self.frame_size
            raise FormatError(f"frame {index} is {w}×{h} pixels but video {str(self.path)!r} is "
                              f"{fw}×{fh}; every frame of a film must have the same size")
        if self.kind in ("png", "dir"):
            self._write_png(a, index)
        else:
            if self._container is None:
                self._open_stream()
            self._encode(a)
        self.frames_written += 1

    def _write_png(self, a: np.ndarray, index: int) -> None:
        from PIL import Image  # Pillow on first use: start-up speed

        number = self.start_number + index
        target = str(self._target) % number
        try:
            # level 3 is about twice as fast as the default 6, for larger files (up to
            # 2–3× on smooth gradients): sequences are intermediate, speed matters more
            Image.fromarray(a).save(target, format="PNG", compress_level=3)
        except OSError as exc:
            raise FormatError(f"cannot write {str(self.pattern) % number!r}: "
                              f"{exc.strerror or exc}") from None
        if self.size is None:
            self.size = self.frame_size

    def _open_stream(self) -> None:
        import av  # PyAV on first use: start-up speed

        w, h = self.frame_size
        try:
            if self.kind == "gif":
                self._container = open(self._target, "wb")  # noqa: SIM115 — kept open across frames; closed in close()
                self._gif = GifStream(self._container, (w, h), float(self.fps), loop=self.loop)
                self.size = (w, h)
                return
            else:
                self._container = av.open(str(self._target), "w",
                                          format=H264_EXTENSIONS[self.path.suffix.lower()],
                                          options={"movflags": "+faststart"}
                                          if self.path.suffix.lower() in (".mp4", ".m4v", ".mov") else {})
                codec = self.codec or h264_codec()
                self.size = (w + w % 2, h + h % 2)  # yuv420p halves chroma: even sizes only
                opts = {"crf": str(self.quality), "preset": "medium"} if codec in ("libx264", "h264") else {}
                opts.update({k: str(v) for k, v in self.options.items()})
                try:
                    stream = self._container.add_stream(codec, rate=self.fps, options=opts)
                except Exception as exc:  # noqa: BLE001 - an unknown codec name
                    raise FormatError(f"video {str(self.path)!r}: encoder {codec!r} is not available "
                                      f"in PyAV ({exc}); leave codec unset to use {h264_codec()!r}") from None
                stream.pix_fmt = "yuv420p"
                if "crf" not in opts and "b" not in opts:
                    # no CRF: a generous bit rate (bits per pixel per frame) instead
                    stream.bit_rate = int(self.size[0] * self.size[1] * float(self.fps) * 0.25)
            stream.width, stream.height = self.size
            stream.codec_context.time_base = 1 / self.fps  # one tick per frame: pts = index
            self._stream = stream
        except FormatError:
            self._abandon()
            raise
        except (OSError, av.error.FFmpegError, ValueError) as exc:
            self._abandon()
            raise FormatError(f"cannot write video {str(self.path)!r}: {exc}") from None

    def _encode(self, a: np.ndarray) -> None:
        from av.video.frame import VideoFrame  # PyAV on first use: start-up speed

        rgb = np.ascontiguousarray(a[:, :, :3])
        try:
            if self._gif is not None:
                self._gif.write(rgb)
                return
            w, h = self.size
            if rgb.shape[:2] != (h, w):
                rgb = np.pad(rgb, ((0, h - rgb.shape[0]), (0, w - rgb.shape[1]), (0, 0)), mode="edge")
            frame = VideoFrame.from_ndarray(rgb, format="rgb24")
            frame.pts = self.frames_written
            for packet in self._stream.encode(frame):
                self._container.mux(packet)
        except FormatError:
            raise
        except Exception as exc:  # noqa: BLE001 - disk full, broken pipe, encoder failure
            raise FormatError(f"writing frame {self.frames_written} of {str(self.path)!r} failed: {exc}") from None

    # ----------------------------------------------------------- close
    def _abandon(self) -> None:
        """Close a container that could not be set up (its temporary goes at close)."""
        if self._container is not None:
            with contextlib.suppress(Exception):  # already failing: the first error is the one to report
                self._container.close()
        self._container = None

    def close(self, _failing: BaseException | bool | None = None) -> None:
        """Flush the encoder, finish the file and put it in place (idempotent).

        ``_failing`` (the exception that stops the film, from ``__exit__``) discards
        the temporary instead: the old file at ``path`` stays."""
        if self._closed:
            return
        self._closed = True
        try:
            if self._container is not None:
                try:
                    if self._gif is not None:
                        self._gif.close()
                    elif not _failing:
                        for packet in self._stream.encode(None):  # drain the encoder's look-ahead
                            self._container.mux(packet)
                finally:
                    self._container.close()
                    self._container = None
        except Exception as exc:  # noqa: BLE001 - reported unless another error is on its way
            if not _failing:
                error = FormatError(f"finishing {str(self.path)!r} failed: {exc}")
                self._output.discard(error)
                raise error from None
        if _failing:
            self._output.discard(_failing if isinstance(_failing, BaseException) else None)
            return
        if self.frames_written == 0:
            error = FormatError(f"no frames were written to {str(self.path)!r}; a film needs at "
                                "least one frame")
            self._output.discard(error)
            raise error
        self._output.commit()


def write_video(path, images: Iterable, fps=24, **options) -> Path:
    """Write every image of an iterable (consumed lazily) to ``path``; see
    :class:`VideoWriter` for formats and options. Returns the path."""
    with VideoWriter(path, fps=fps, **options) as writer:
        for image in images:
            writer.write(image)
    return writer.path


def write_image(path, image) -> Path:
    """Save one H×W×3 (or ×4) uint8 image as a PNG (or any format Pillow knows by
    the extension). Returns the path."""
    from PIL import Image  # Pillow on first use: start-up speed

    path = Path(path)
    a = _check_image(image, 0)
    output = AtomicFile(path)  # the temporary keeps the extension: Pillow picks the format
    try:
        Image.fromarray(a).save(output.path)
    except (OSError, ValueError, KeyError) as exc:
        error = FormatError(f"cannot write image {str(path)!r}: {exc}")
        output.discard(error)
        raise error from None
    except BaseException as exc:
        output.discard(exc)
        raise
    output.commit()
    return path


# ---------------------------------------------------------------- reader
class Video(NamedTuple):
    """What :func:`read_video` returns: ``frames`` (an iterator of H×W×3 uint8 arrays,
    decoded one by one), ``fps`` (a Fraction; None for a PNG sequence, which has no
    rate), ``size`` (width, height) and ``count`` (number of frames)."""

    frames: Iterator[np.ndarray]
    fps: Fraction | None
    size: tuple[int, int]
    count: int


def read_video(path) -> Video:
    """Open a film written by :class:`VideoWriter` (or any video PyAV reads, or a PNG
    sequence given by its pattern or directory) for reading."""
    path = Path(path)
    if path.is_dir() or (path.suffix.lower() == ".png" and _PATTERN.search(path.name)):
        return _read_png_sequence(path)
    if not path.is_file():
        raise FormatError(f"cannot read video {str(path)!r}: no such file")
    import av  # PyAV on first use: start-up speed

    try:
        with av.open(str(path)) as probe:
            if not probe.streams.video:
                raise FormatError(f"{str(path)!r} holds no video stream")
            stream = probe.streams.video[0]
            size = (stream.codec_context.width, stream.codec_context.height)
            if probe.format.name == "gif":
                # delays are whole centiseconds (24 fps is stored as 4, 4, 4, 5, …): the
                # rate is the simplest one that rounds to the film's total duration
                packets = [(p.duration or 0) for p in probe.demux(stream) if p.size]
                count = len(packets)
                fps = _rate_of(count, sum(packets) * float(stream.time_base))
            else:
                fps = stream.average_rate or stream.guessed_rate
                # container frame counts are missing in some MKVs: count packets then
                count = stream.frames or sum(1 for p in probe.demux(stream) if p.size)
    except av.error.FFmpegError as exc:
        raise FormatError(f"cannot read video {str(path)!r}: {exc}") from None
    return Video(_decode(path), Fraction(fps) if fps else None, size, int(count))


def _rate_of(count: int, seconds: float) -> Fraction | None:
    """The simplest frame rate (smallest denominator) at which ``count`` frames last
    ``seconds`` to within half a centisecond."""
    if count == 0 or seconds <= 0.005:
        return None
    lo, hi = count / (seconds + 0.005), count / max(seconds - 0.005, 1e-9)
    for d in range(1, 1002):
        n = -(-lo * d // 1)  # ceil
        if n / d <= hi:
            return Fraction(int(n), d)
    return Fraction(count / seconds).limit_denominator(1001)


def _decode(path: Path) -> Iterator[np.ndarray]:
    import av  # PyAV on first use: start-up speed

    with av.open(str(path)) as container:
        for frame in container.decode(video=0):
            yield frame.to_ndarray(format="rgb24")


def _read_png_sequence(path: Path) -> Video:
    from PIL import Image  # Pillow on first use: start-up speed

    if path.is_dir():
        directory, regex = path, re.compile(r"frame_(\d+)\.png$")
    else:
        directory = path.parent
        head, tail = _PATTERN.split(path.name, maxsplit=1)[0], _PATTERN.split(path.name, maxsplit=1)[-1]
        regex = re.compile(re.escape(head) + r"(\d+)" + re.escape(tail) + "$")
    found = []
    if directory.is_dir():
        for entry in directory.iterdir():
            m = regex.match(entry.name)
            if m:
                found.append((int(m.group(1)), entry))
    if not found:
        raise FormatError(f"cannot read PNG sequence {str(path)!r}: no numbered frames found")
    files = [p for _, p in sorted(found)]
    with Image.open(files[0]) as first:
        size = first.size

    def frames():
        for f in files:
            with Image.open(f) as im:
                yield np.asarray(im.convert("RGB"))

    return Video(frames(), None, size, len(files))


_fps = frame_rate  # the former private name
