"""OpenEXR reading and writing through the OpenEXR 3 Python binding.

The binding reports damaged files in several ways (an exception, zero parts, warnings printed
by the C library); everything here turns those into one clear ReefError.
"""

from __future__ import annotations

import contextlib
import io
import os
import sys
from collections.abc import Iterator, Mapping
from pathlib import Path

import numpy as np

from reefcli.errors import ReefError
from reefcli.io.atomic import atomic_path

EXR_MAGIC = b"\x76\x2f\x31\x01"
MAX_SIDE = 16384  # pixels; a depth map at 0.5 m this wide is 8 km across
MAX_BYTES = 4 * 2**30  # the image's channels as float32, once read
DEPTH_CHANNELS = ("depth", "Z", "Y", "R")
PIXEL_SIZE_ATTR = "reef:pixelSize"
UV_REPEAT_ATTR = "reef:uvRepeat"  # skin maps: "ru rv", the shader samples at (u*ru, v*rv)


@contextlib.contextmanager
def _silence_library_output() -> Iterator[None]:
    """The EXR library prints its own diagnostics (to fds 1 and 2) while it reads a damaged
    file; we report the error ourselves, once."""
    fds = []
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
            fds.append(stream.fileno())
        except (AttributeError, ValueError, OSError):
            pass
    saved = [os.dup(fd) for fd in fds]
    sink = io.StringIO()  # the binding's own warnings go through Python's sys.stdout
    try:
        with open(os.devnull, "wb") as devnull, contextlib.redirect_stdout(sink), \
                contextlib.redirect_stderr(sink):
            for fd in fds:
                os.dup2(devnull.fileno(), fd)
            yield
    finally:
        for fd, copy in zip(fds, saved, strict=True):
            os.dup2(copy, fd)
            os.close(copy)


class ExrImage:
    """The first part of an EXR file: its header and its channels as separate 2-D arrays."""

    def __init__(self, path: Path, header: dict, channels: dict[str, np.ndarray]):
        self.path = path
        self.header = header
        self.channels = channels

    def attribute(self, name: str):
        return self.header.get(name)


def read_exr(path: str | os.PathLike, header_only: bool = False) -> ExrImage:
    """The image (checked: an OpenEXR file with pixels). With ``header_only`` the pixels
    are not read and ``channels`` is empty: for a file whose header attributes are wanted."""
    import OpenEXR

    from reefcli.io.files import regular_file

    path = Path(path)
    regular_file(path)
    with open(path, "rb") as fh:
        magic = fh.read(4)
    if len(magic) == 0:
        raise ReefError(f"{path}: empty file; expected an OpenEXR image")
    if magic != EXR_MAGIC:
        raise ReefError(f"{path}: not an OpenEXR file (bad magic number); expected a .exr image")
    try:
        with _silence_library_output():
            if not header_only:  # the declared size first: a 2 MB file can declare 8 GB
                probe = OpenEXR.File(str(path), header_only=True)
                if probe.parts:
                    _check_declared_size(path, dict(probe.parts[0].header))
            exr = OpenEXR.File(str(path), separate_channels=True, header_only=header_only)
            parts = exr.parts
            if not parts:
                raise ReefError(f"{path}: truncated or damaged OpenEXR file (no readable part)")
            header = dict(parts[0].header)
            channels = {} if header_only else {
                name: np.asarray(ch.pixels) for name, ch in parts[0].channels.items()}
    except ReefError:
        raise
    except Exception as exc:  # the binding raises RuntimeError, TypeError... for damaged files
        raise ReefError(f"{path}: unreadable OpenEXR file ({exc})") from None
    if header_only:
        return ExrImage(path, header, channels)
    if not channels:
        raise ReefError(f"{path}: OpenEXR file has no channels")
    first = next(iter(channels.values()))
    if first.size == 0:
        raise ReefError(f"{path}: OpenEXR image is empty (0 pixels)")
    return ExrImage(path, header, channels)


def _check_declared_size(path: Path, header: dict) -> None:
    (x0, y0), (x1, y1) = (np.asarray(c, dtype=np.int64) for c in header["dataWindow"])
    width, height = int(x1 - x0 + 1), int(y1 - y0 + 1)
    channels = max(1, len(header.get("channels", ())))
    if width <= 0 or height <= 0:
        raise ReefError(f"{path}: OpenEXR image is empty ({width} x {height} pixels)")
    need = width * height * channels * 4
    if width > MAX_SIDE or height > MAX_SIDE or need > MAX_BYTES:
        raise ReefError(f"{path}: an image of {width:,} x {height:,} pixels in {channels} "
                        f"channel(s), about {need / 2**30:,.1f} GiB once read; reefcli reads "
                        f"at most {MAX_SIDE:,} pixels a side and {MAX_BYTES / 2**30:g} GiB "
                        f"(downsample or split the map)")


def pick_channel(image: ExrImage, channel: str | None, preferred=DEPTH_CHANNELS) -> str:
    """The channel to read: the one asked for, else the first of ``preferred`` present."""
    names = sorted(image.channels)
    if channel is not None:
        if channel not in image.channels:
            raise ReefError(f"{image.path}: no channel {channel!r}; the file has "
                            f"{', '.join(names)}")
        return channel
    for name in preferred:
        if name in image.channels:
            return name
    raise ReefError(f"{image.path}: no usable depth channel; expected one of "
                    f"{', '.join(preferred)} (or pass --channel), the file has {', '.join(names)}")


def write_exr(path: str | os.PathLike, channels: Mapping[str, np.ndarray],
              attributes: Mapping[str, object] | None = None, half: bool = False) -> None:
    """Write 2-D channels (all the same shape) atomically, ZIP-compressed scanlines.

    Arrays are made C-contiguous first: the binding writes strided arrays wrong, silently.
    """
    import OpenEXR

    dtype = np.float16 if half else np.float32
    data = {name: np.ascontiguousarray(arr, dtype=dtype) for name, arr in channels.items()}
    shapes = {arr.shape for arr in data.values()}
    if len(shapes) != 1 or len(next(iter(shapes))) != 2:
        raise ValueError(f"EXR channels must be 2-D arrays of one shape, got {shapes}")
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    header.update(attributes or {})
    with atomic_path(path) as tmp:
        OpenEXR.File(header, data).write(str(tmp))


def declared_shape(path: str | os.PathLike) -> tuple[int, int]:
    """(rows, columns) the file's header declares, without reading its pixels."""
    header = read_exr(path, header_only=True).header
    (x0, y0), (x1, y1) = (np.asarray(c, dtype=np.int64) for c in header["dataWindow"])
    return int(y1 - y0 + 1), int(x1 - x0 + 1)
