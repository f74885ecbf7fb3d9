"""The tiles of a tiled workspace (docs/cluster.md), as the renderer and the preview see them:
where each lies, which are near a camera, and the seabed across their borders. Nothing of a
tile is read until it is asked for.

    index = TileIndex.of_workspace(work)     # None for a workspace in one piece
    near = index.near(camera)                # the tiles a frame from ``camera`` can show
    crop, corner, rows, cols = index.seabed_crop(tile)   # its depth with a one-cell margin
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from reefcli.errors import ReefError

TILES = "tiles"
CACHE_DEPTH = ("cache", "depth.npy")  # the whole map's depth, written by the tiled simulate
# A tile's box reaches this far above its highest colony base: the tallest colony stands
# below it (as the package's extentsHint).
COLONY_HEADROOM_M = 10.0


@dataclass(frozen=True)
class TileInfo:
    name: str
    folder: Path  # the tile's own workspace
    box: tuple[float, float, float, float]  # x0, y0, x1, y1 in the reef's frame (m)
    z: tuple[float, float]  # deepest seabed, highest colony base
    individuals: int
    rows: slice  # its cells of the whole map
    cols: slice

    @property
    def corner(self) -> tuple[float, float]:
        return self.box[0], self.box[1]

    def local(self, point) -> np.ndarray:
        """A point of the reef's frame in the tile's own."""
        p = np.asarray(point, np.float64).copy()
        p[..., 0] -= self.box[0]
        p[..., 1] -= self.box[1]
        return p


class TileIndex:
    def __init__(self, work: Path, tiles: list[TileInfo], pixel_size: float,
                 shape: tuple[int, int], species: list[str], key: str | None):
        self.work = Path(work)
        self.tiles = tiles
        self.pixel_size = float(pixel_size)
        self.shape = shape
        self.species = species  # the reef's species, in the simulation's order
        self.key = key  # the simulation's build key: views chosen for it stay
        self._depths: dict[str, np.ndarray] = {}

    @classmethod
    def of_workspace(cls, work: Path) -> TileIndex | None:
        """The workspace's tiles, or None when it is not tiled (or not a workspace: the
        command's own checks say what is wrong)."""
        path = Path(work) / "manifest.json"
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
            entry = data["stages"]["simulate"]
            tiled = entry["tiled"]
        except (OSError, ValueError, KeyError, TypeError, AttributeError, RecursionError):
            return None  # not a tiled manifest: the workspace's own reader says what it is
        try:
            px = float(entry["parameters"]["pixel_size_m"])
            rows, cols = (int(v) for v in entry["stats"]["map_shape"])
            tiles = []
            for name, t in sorted(tiled["tiles"].items()):
                x0, y0, x1, y1 = (float(v) for v in t["box"])
                tiles.append(TileInfo(
                    name, Path(work) / TILES / name, (x0, y0, x1, y1),
                    (float(t["z"][0]), float(t["z"][1])), int(t["individuals"]),
                    slice(round(y0 / px), min(round(y1 / px), rows)),
                    slice(round(x0 / px), min(round(x1 / px), cols))))
            species = [str(s) for s in entry["parameters"]["species"]]
        except (KeyError, TypeError, ValueError, AttributeError, IndexError) as exc:
            raise ReefError(f"{path}: the tiled simulate entry is damaged ({exc}); run "
                            f"`reefcli build` again") from None
        return cls(work, tiles, px, (rows, cols), species, entry.get("build_key"))

    def __len__(self) -> int:
        return len(self.tiles)

    def named(self, name: str) -> TileInfo:
        return next(t for t in self.tiles if t.name == name)

    @cached_property
    def boxes(self) -> tuple[np.ndarray, np.ndarray]:
        """(lo, hi) (T, 3): each tile's box, from the deepest seabed to the headroom above
        its highest colony base."""
        lo = np.array([[t.box[0], t.box[1], t.z[0]] for t in self.tiles], np.float64)
        hi = np.array([[t.box[2], t.box[3], t.z[1] + COLONY_HEADROOM_M] for t in self.tiles],
                      np.float64)
        return lo.reshape(-1, 3), hi.reshape(-1, 3)

    def near(self, camera) -> list[TileInfo]:
        """The tiles a frame from ``camera`` can show: those whose box lies within the far
        plane of the eye and meets the frustum, nearest first."""
        from reefcli.render.meshes import box_distance, boxes_in_frustum

        lo, hi = self.boxes
        if not len(lo):
            return []
        dist = box_distance(lo, hi, np.asarray(camera.position, np.float64))
        inside = (dist <= camera.far) & boxes_in_frustum(lo, hi, camera.frustum_planes())
        order = np.flatnonzero(inside)
        order = order[np.argsort(dist[order], kind="stable")]
        return [self.tiles[i] for i in order.tolist()]

    def at(self, x: float, y: float) -> TileInfo | None:
        """The tile holding the point (x, y), or the nearest one (a point off the map)."""
        if not self.tiles:
            return None
        lo, hi = self.boxes
        dx = np.maximum(np.maximum(lo[:, 0] - x, x - hi[:, 0]), 0.0)
        dy = np.maximum(np.maximum(lo[:, 1] - y, y - hi[:, 1]), 0.0)
        return self.tiles[int(np.argmin(np.hypot(dx, dy)))]

    @property
    def extent(self) -> tuple[float, float, float, float]:
        rows, cols = self.shape
        return 0.0, 0.0, cols * self.pixel_size, rows * self.pixel_size

    # -- the seabed -----------------------------------------------------------------------------
    def depth(self, rows: slice, cols: slice) -> np.ndarray:
        """The whole map's depth over these cells (NaN dry): from the simulation's cache of
        the map, or pieced together from the tiles' own maps where it is gone."""
        whole = self._whole
        if whole is not None:
            return np.array(whole[rows, cols], np.float32)
        out = np.full((rows.stop - rows.start, cols.stop - cols.start), np.nan, np.float32)
        for t in self.tiles:
            r0, r1 = max(rows.start, t.rows.start), min(rows.stop, t.rows.stop)
            c0, c1 = max(cols.start, t.cols.start), min(cols.stop, t.cols.stop)
            if r0 < r1 and c0 < c1:
                own = self._tile_depth(t)
                out[r0 - rows.start:r1 - rows.start, c0 - cols.start:c1 - cols.start] = \
                    own[r0 - t.rows.start:r1 - t.rows.start, c0 - t.cols.start:c1 - t.cols.start]
        return out

    @cached_property
    def _whole(self) -> np.ndarray | None:
        """The cached map, memory-mapped (read cell by cell as asked), if it is there and of
        the map's shape."""
        cache = self.work.joinpath(*CACHE_DEPTH)
        if not cache.is_file():
            return None
        try:
            whole = np.load(cache, mmap_mode="r")
        except (OSError, ValueError):
            return None
        return whole if whole.shape == self.shape else None

    def _tile_depth(self, tile: TileInfo) -> np.ndarray:
        if tile.name not in self._depths:
            from reefcli.formats.environment import read_environment

            path = tile.folder / "environment.exr"
            if not path.is_file():
                raise ReefError(f"{path}: tile {tile.name} has no environment map; run "
                                f"`reefcli build` again")
            self._depths[tile.name] = np.asarray(read_environment(path)["depth"], np.float32)
        return self._depths[tile.name]

    def seabed_crop(self, tile: TileInfo):
        """The tile's depth with a margin of one cell of its neighbours on each side (where
        it has them), and how the Terrain places it: (depth, corner_cells (columns, rows
        before the tile's corner), patch_rows, patch_cols). The patches run from the tile's
        first cell centre to its next neighbour's first (the map's last cell at its edge),
        where that neighbour's own patches start."""
        rows, cols = self.shape
        r0, c0 = max(tile.rows.start - 1, 0), max(tile.cols.start - 1, 0)
        r1, c1 = min(tile.rows.stop + 1, rows), min(tile.cols.stop + 1, cols)
        crop = self.depth(slice(r0, r1), slice(c0, c1))
        first_r, first_c = tile.rows.start - r0, tile.cols.start - c0
        last_r = min(tile.rows.stop, rows - 1) - r0
        last_c = min(tile.cols.stop, cols - 1) - c0
        return crop, (first_c, first_r), (first_r, last_r), (first_c, last_c)

    def seabed_z(self, x: float, y: float) -> float:
        """The seabed's height at (x, y) of the reef's frame, read from the map around the
        point only (the whole map need not fit in memory)."""
        from reefcli.terrain.depth import seabed_depth, seabed_z

        px = self.pixel_size
        rows, cols = self.shape
        c = int(np.clip(math.floor(x / px - 0.5), 0, max(cols - 2, 0)))
        r = int(np.clip(math.floor(y / px - 0.5), 0, max(rows - 2, 0)))
        patch = seabed_depth(self.depth(slice(r, min(r + 2, rows)), slice(c, min(c + 2, cols))))
        return float(seabed_z(patch, px, np.array([x - c * px]), np.array([y - r * px]))[0])
