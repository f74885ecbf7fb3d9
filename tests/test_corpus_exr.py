"""The corpus, depth maps: damaged, odd and hostile OpenEXR files given to `reefcli simulate`
end in exit 0, or exit 2 naming the file, with nothing written (tests/corpus)."""

from __future__ import annotations

import struct

import numpy as np
import pytest
from corpus.support import assert_clean, invoke

from reefcli.io.exr import write_exr

N = 24


def _ramp(rows: int = N, cols: int = N) -> np.ndarray:
    return np.repeat(np.linspace(0.5, 20, rows, dtype=np.float32)[:, None], cols, axis=1)


def _valid_bytes(tmp_path) -> bytes:
    path = tmp_path / "valid.exr"
    write_exr(path, {"depth": _ramp()}, {"reef:pixelSize": 1.0})
    return path.read_bytes()


def _header_end(data: bytes) -> int:
    """Offset just past the header's closing NUL (attributes: name\\0 type\\0 size data)."""
    at = 8
    while data[at] != 0:
        name_end = data.index(b"\0", at)
        type_end = data.index(b"\0", name_end + 1)
        (size,) = struct.unpack_from("<i", data, type_end + 1)
        at = type_end + 5 + size
    return at + 1


def _with_data_window(data: bytes, width: int, height: int) -> bytes:
    """The same file declaring another size (its chunks stay what they were)."""
    key = b"dataWindow\0box2i\0"
    at = data.index(key) + len(key) + 4
    return data[:at] + struct.pack("<iiii", 0, 0, width - 1, height - 1) + data[at + 16:]


def _writers() -> dict:
    """name -> function(path) writing that file with the EXR library itself."""
    import OpenEXR

    def channels(mapping, attrs=None, **header):
        def write(path):
            head = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage,
                    **header, **(attrs or {})}
            OpenEXR.File(head, mapping).write(str(path))
        return write

    def tiled(path):
        tiles = OpenEXR.TileDescription()
        tiles.xSize = tiles.ySize = 8
        OpenEXR.File({"type": OpenEXR.tiledimage, "tiles": tiles,
                      "reef:pixelSize": 1.0}, {"depth": _ramp()}).write(str(path))

    def multipart(path):
        parts = [OpenEXR.Part({"type": OpenEXR.scanlineimage, "reef:pixelSize": 1.0},
                              {"depth": _ramp()}, name=n) for n in ("a", "b")]
        OpenEXR.File(parts).write(str(path))

    px = {"reef:pixelSize": 1.0}
    nan = _ramp()
    nan[::3] = np.nan
    return {
        "1x1": channels({"depth": np.ones((1, 1), np.float32)}, px),
        "1x2": channels({"depth": np.ones((1, 2), np.float32)}, px),
        "all NaN": channels({"depth": np.full((N, N), np.nan, np.float32)}, px),
        "some NaN": channels({"depth": nan}, px),
        "all inf": channels({"depth": np.full((N, N), np.inf, np.float32)}, px),
        "-inf": channels({"depth": -_ramp()}, px),
        "all negative": channels({"depth": -_ramp()}, px),
        "all zero": channels({"depth": np.zeros((N, N), np.float32)}, px),
        "10 km deep": channels({"depth": _ramp() * 1e3}, px),
        "float max": channels({"depth": np.full((N, N), 3.4e38, np.float32)}, px),
        "half": channels({"depth": _ramp().astype(np.float16)}, px),
        "uint": channels({"depth": _ramp().astype(np.uint32)}, px),
        "wrong channel name": channels({"height": _ramp()}, px),
        "RGB": channels({"R": _ramp(), "G": _ramp(), "B": _ramp()}, px),
        "no pixel size": channels({"depth": _ramp()}),
        "pixel size 1e30": channels({"depth": _ramp()}, {"reef:pixelSize": 1e30}),
        "pixel size NaN": channels({"depth": _ramp()}, {"reef:pixelSize": float("nan")}),
        "pixel size negative": channels({"depth": _ramp()}, {"reef:pixelSize": -1.0}),
        "pixel size 1e-30": channels({"depth": _ramp()}, {"reef:pixelSize": 1e-30}),
        "pixel size text": channels({"depth": _ramp()}, {"reef:pixelSize": "one"}),
        "tiled": tiled,
        "multi-part": multipart,
    }


WRITERS = _writers()
# (from where, offset): the magic, the version, the attributes, the offset table, the chunks
TRUNCATIONS = [("start", n) for n in (0, 1, 3, 4, 7, 8, 30)] + [
    ("header", n) for n in (-1, 0, 4, 8, 40)] + [("end", n) for n in (-100, -1)]


def _simulate(tmp_path, exr):
    out = tmp_path / "ws"
    code, output = invoke(["simulate", exr, "--out", out, "--steps", "1", "--count", "20",
                           "-q"])
    if code != 0:
        assert not out.exists() or not any(p.name != ".reefcli.lock" for p in out.iterdir())
    return code, output


@pytest.mark.parametrize("name", sorted(WRITERS))
def test_odd_files(tmp_path, name):
    exr = tmp_path / "odd.exr"
    WRITERS[name](exr)
    code, output = _simulate(tmp_path, exr)
    assert_clean(code, output, [str(exr), "--pixel-size"], allow_ok=True)


@pytest.mark.parametrize("cut", TRUNCATIONS, ids=lambda c: f"{c[0]}{c[1]:+d}")
def test_truncated_at_every_section(tmp_path, cut):
    data = _valid_bytes(tmp_path)
    at = {"start": 0, "header": _header_end(data), "end": len(data)}[cut[0]] + cut[1]
    exr = tmp_path / "cut.exr"
    exr.write_bytes(data[:at])
    code, output = _simulate(tmp_path, exr)
    assert_clean(code, output, [str(exr)])


@pytest.mark.parametrize("size", [(20000, 20000), (2**31 - 1, 1), (70000, 2), (0, 0),
                                  (-5, 10)], ids=str)
def test_declared_sizes(tmp_path, size):
    """A small file whose header declares a huge (or impossible) image is refused before a
    byte of pixels is allocated."""
    exr = tmp_path / "bomb.exr"
    exr.write_bytes(_with_data_window(_valid_bytes(tmp_path), *size))
    code, output = _simulate(tmp_path, exr)
    assert_clean(code, output, [str(exr)])


def _as_deep(data: bytes) -> bytes:
    """The file's header saying it is deep scanline data (the chunks stay flat ones)."""
    key = b"type\0string\0"
    at = data.index(key) + len(key)
    (size,) = struct.unpack_from("<i", data, at)
    return data[:at] + struct.pack("<i", 12) + b"deepscanline" + data[at + 4 + size:]


@pytest.mark.parametrize("damage", ["magic", "version", "flipped header byte",
                                    "zeroed offsets", "garbage chunks", "text", "deep"])
def test_damaged(tmp_path, damage):
    data = bytearray(_valid_bytes(tmp_path))
    header = _header_end(bytes(data))
    if damage == "magic":
        data[0] ^= 0xFF
    elif damage == "version":
        data[4] = 99
    elif damage == "flipped header byte":
        data[20] ^= 0x5A
    elif damage == "zeroed offsets":
        data[header:header + 8 * 4] = bytes(32)
    elif damage == "garbage chunks":
        data[header + 200:] = bytes(np.random.default_rng(1).integers(0, 256, len(data)
                                                                       - header - 200,
                                                                       dtype=np.uint8))
    elif damage == "deep":
        data = bytearray(_as_deep(bytes(data)))
    else:
        data = bytearray(b"this is not an image\n" * 10)
    exr = tmp_path / "damaged.exr"
    exr.write_bytes(bytes(data))
    code, output = _simulate(tmp_path, exr)
    assert_clean(code, output, [str(exr)], allow_ok=damage == "garbage chunks")
