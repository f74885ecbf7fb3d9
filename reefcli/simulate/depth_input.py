"""The depth map a simulation runs on: read from the user's EXR, cropped to a region and
resampled to the pixel size asked for.

Map frame: x east from the left edge of column 0, y north from the bottom edge of row 0, in
metres; cell (row, col) has its centre at ((col + 0.5) * pixel, (row + 0.5) * pixel).

- ``--region X0,Y0,X1,Y1`` keeps the cells whose centres lie in [X0, X1) x [Y0, Y1). The
  cropped map's frame starts again at its own corner; the manifest records the corner as
  ``origin_m`` so positions map back to the full map.
- ``--pixel-size`` is the map's pixel size when neither its header nor the site file gives
  one. When they do and it differs, the map is resampled to it: coarser by the mean of the
  wet cells under each new cell (a new cell is wet when at least half of what it covers is
  wet), finer by bilinear interpolation between wet centres. The model's scales are metres
  (dispersal, colony sizes of 0.05-2 m, wave shoaling over tens of metres), so pixels of
  0.25-2 m resolve a reef; 5-25 m maps (satellite bathymetry, regional DEMs) are best
  resampled to 1-2 m, or cropped to a region first.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from reefcli.errors import ReefError
from reefcli.io.exr import PIXEL_SIZE_ATTR, pick_channel, read_exr
from reefcli.terrain.depth import wet_depth

MIN_PIXEL_M = 0.01
MAX_PIXEL_M = 1000.0


@dataclass
class DepthMap:
    depth: np.ndarray  # metres, NaN dry
    pixel_size: float
    channel: str
    origin_m: tuple[float, float] = (0.0, 0.0)  # the map's corner in the source map's frame
    source_pixel_size: float | None = None  # before resampling (None: not resampled)


def parse_region(text: str) -> tuple[float, float, float, float]:
    parts = str(text).split(",")
    try:
        x0, y0, x1, y1 = (float(p) for p in parts)
    except ValueError:
        raise ReefError(f"--region {text!r}: expected X0,Y0,X1,Y1 in metres, e.g. "
                        f"0,0,400,400") from None
    if not all(np.isfinite(v) for v in (x0, y0, x1, y1)) or not (x1 > x0 and y1 > y0):
        raise ReefError(f"--region {text!r}: expected finite X0 < X1 and Y0 < Y1 (metres)")
    return x0, y0, x1, y1


def _pixel(source: str, value) -> float:
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ReefError(f"{source}: expected a number of metres (got {value!r})") from None
    if not (np.isfinite(value) and MIN_PIXEL_M <= value <= MAX_PIXEL_M):
        raise ReefError(f"{source}: pixel size must be {MIN_PIXEL_M:g} to {MAX_PIXEL_M:g} "
                        f"metres (got {value!r})")
    return value


def read_depth(path: Path, channel: str | None, site_pixel: float | None,
               flag_pixel: float | None, region=None) -> DepthMap:
    """The depth map: read, its pixel size from the EXR header, else the site file, else
    --pixel-size; cropped to ``region`` (map metres) and resampled to --pixel-size when the
    map's own pixel size is known and differs."""
    image = read_exr(path)
    name = pick_channel(image, channel)
    raw = image.channels[name]
    if raw.ndim != 2:
        raise ReefError(f"{path}: channel {name!r} is not a single channel image")
    if raw.dtype.kind != "f":
        raise ReefError(f"{path}: channel {name!r} holds {raw.dtype} integers; expected a "
                        f"HALF or FLOAT channel of depths in metres")
    depth = wet_depth(raw)
    if not np.isfinite(depth).any():
        raise ReefError(f"{path}: channel {name!r} is all dry (no finite depth > 0); "
                        f"expected positive depths in metres below the surface")
    known = None
    for source, value in ((f"{path} header {PIXEL_SIZE_ATTR}", image.attribute(PIXEL_SIZE_ATTR)),
                          ("site terrain.pixel_size_m", site_pixel)):
        if value is not None:
            known = _pixel(source, value)
            break
    wanted = _pixel("--pixel-size", flag_pixel) if flag_pixel is not None else None
    if known is None and wanted is None:
        raise ReefError(f"{path}: pixel size unknown; set the EXR attribute {PIXEL_SIZE_ATTR}, "
                        f"terrain.pixel_size_m in the site file, or pass --pixel-size")
    pixel = known if known is not None else wanted
    out = DepthMap(depth, pixel, name)
    if region is not None:
        out = crop(out, region, path)
    if known is not None and wanted is not None and wanted != known:
        out = resample(out, wanted, path)
    return out


def crop(dm: DepthMap, region, path: Path) -> DepthMap:
    x0, y0, x1, y1 = region
    rows, cols = dm.depth.shape
    px = dm.pixel_size
    centres_x = (np.arange(cols) + 0.5) * px
    centres_y = (np.arange(rows) + 0.5) * px
    keep_c = np.flatnonzero((centres_x >= x0) & (centres_x < x1))
    keep_r = np.flatnonzero((centres_y >= y0) & (centres_y < y1))
    if len(keep_c) < 2 or len(keep_r) < 2:
        raise ReefError(f"--region {x0:g},{y0:g},{x1:g},{y1:g}: covers fewer than 2 x 2 "
                        f"cells of {path} ({cols * px:g} m x {rows * px:g} m at {px:g} m)")
    sub = dm.depth[keep_r[0]:keep_r[-1] + 1, keep_c[0]:keep_c[-1] + 1]
    if not np.isfinite(sub).any():
        raise ReefError(f"--region {x0:g},{y0:g},{x1:g},{y1:g}: all dry in {path}")
    return DepthMap(np.ascontiguousarray(sub), px, dm.channel,
                    (float(keep_c[0] * px), float(keep_r[0] * px)), dm.source_pixel_size)


def resample(dm: DepthMap, pixel: float, path: Path) -> DepthMap:
    from scipy import ndimage

    rows, cols = dm.depth.shape
    old = dm.pixel_size
    new_rows = max(2, round(rows * old / pixel))
    new_cols = max(2, round(cols * old / pixel))
    if new_rows * new_cols > 16384 ** 2:
        raise ReefError(f"--pixel-size {pixel:g}: {path} at that size would be "
                        f"{new_cols} x {new_rows} cells, over 16384 x 16384; crop a "
                        f"--region first")
    wet = np.isfinite(dm.depth)
    filled = np.where(wet, dm.depth, 0.0).astype(np.float64)
    mask = wet.astype(np.float64)
    factor = pixel / old
    if factor > 1:  # coarser: average what each new cell covers first
        size = max(1, round(factor))
        filled = ndimage.uniform_filter(filled, size, mode="nearest")
        mask = ndimage.uniform_filter(mask, size, mode="nearest")
    # New cell centres in old pixel units (old centre c is at c + 0.5).
    ys = (np.arange(new_rows) + 0.5) * pixel / old - 0.5
    xs = (np.arange(new_cols) + 0.5) * pixel / old - 0.5
    grid = np.meshgrid(np.clip(ys, 0, rows - 1), np.clip(xs, 0, cols - 1), indexing="ij")
    total = ndimage.map_coordinates(filled, grid, order=1, mode="nearest")
    share = ndimage.map_coordinates(mask, grid, order=1, mode="nearest")
    depth = np.where(share >= 0.5, total / np.maximum(share, 1e-12), np.nan)
    depth = wet_depth(depth)
    if not np.isfinite(depth).any():
        raise ReefError(f"--pixel-size {pixel:g}: {path} is all dry at that pixel size")
    return DepthMap(depth, pixel, dm.channel, dm.origin_m, old)
