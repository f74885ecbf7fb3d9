"""How the map splits into tiles and blocks, and the ids individuals are born with.

- A **block** is BLOCK_CELLS x BLOCK_CELLS cells of the depth map. The larvae from outside
  arrive per block, the initial spread is drawn per block, and an individual's id names the
  block it was born in: so none of them depend on the tiling.
- A **tile** is a square of whole blocks, at least MIN_TILE_M across. Each individual belongs
  to the tile whose cells hold its centre. A tile's step needs its neighbours only through
  narrow strips and the larvae they send (reefcli/simulate/phases.py), and nothing in the
  model reaches farther than one tile in one step: larvae travel at most CUTOFF_M, and a
  guest's larva looks for a host at most CUTOFF_M from where it lands.
- An **id** packs (birth step, block, rank among the block's births that step): unique, and
  the same for the same individual however the map was tiled.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from reefcli.errors import ReefError

BLOCK_CELLS = 32
CUTOFF_M = 100.0  # the farthest a larva travels, and the farthest a guest's larva searches
MIN_TILE_M = 256.0  # >= 2 CUTOFF_M plus the strips: a step reaches only the 8 neighbours
RANK_BITS = 20
BLOCK_BITS = 22
STEP_BITS = 63 - RANK_BITS - BLOCK_BITS


def pack_ids(step: int, block: np.ndarray, rank: np.ndarray) -> np.ndarray:
    """Ids of individuals born in ``step`` (0: the initial spread; growth step s gives s+1)."""
    if len(rank) and int(rank.max()) >= 1 << RANK_BITS:
        raise ReefError(f"more than {1 << RANK_BITS:,} individuals born in one block of "
                        f"{BLOCK_CELLS}x{BLOCK_CELLS} cells in one step: use a finer map")
    return ((np.int64(step) << (RANK_BITS + BLOCK_BITS))
            | (block.astype(np.int64) << RANK_BITS) | rank.astype(np.int64))


def birth_step(ids: np.ndarray) -> np.ndarray:
    return ids >> (RANK_BITS + BLOCK_BITS)


def ranks_within(groups: np.ndarray, order_key: np.ndarray) -> np.ndarray:
    """Rank of each element among those of its group, by ``order_key`` (unique)."""
    order = np.lexsort((order_key, groups))
    g = groups[order]
    first = np.searchsorted(g, g, side="left")
    rank = np.empty(len(groups), dtype=np.int64)
    rank[order] = np.arange(len(groups)) - first
    return rank


@dataclass(frozen=True)
class Tile:
    i: int  # column of tiles
    j: int  # row of tiles
    rows: slice  # its cells in the map
    cols: slice
    pixel_size: float

    @property
    def name(self) -> str:
        return f"t{self.j:03d}_{self.i:03d}"

    @property
    def box(self) -> tuple[float, float, float, float]:
        """x0, y0, x1, y1 in map metres."""
        px = self.pixel_size
        return (self.cols.start * px, self.rows.start * px, self.cols.stop * px,
                self.rows.stop * px)


@dataclass(frozen=True)
class Tiling:
    shape: tuple[int, int]  # rows, cols of the map
    pixel_size: float
    tile_cells: int  # a multiple of BLOCK_CELLS

    @classmethod
    def whole(cls, shape, pixel_size: float) -> Tiling:
        """One tile over the whole map (the single-machine run)."""
        side = max(shape)
        return cls(tuple(shape), float(pixel_size),
                   BLOCK_CELLS * math.ceil(side / BLOCK_CELLS))

    @classmethod
    def of_size(cls, shape, pixel_size: float, tile_m: float) -> Tiling:
        """Tiles ``tile_m`` across, rounded up to whole blocks."""
        if tile_m < MIN_TILE_M:
            raise ReefError(f"--tile-size {tile_m:g}: tiles must be at least {MIN_TILE_M:g} m "
                            f"across (twice the farthest larval trip, {CUTOFF_M:g} m, plus the "
                            f"neighbour strips)")
        blocks = math.ceil(tile_m / (pixel_size * BLOCK_CELLS))
        tiling = cls(tuple(shape), float(pixel_size), blocks * BLOCK_CELLS)
        if tiling.count > 1 << BLOCK_BITS:
            raise ReefError(f"--tile-size {tile_m:g}: {tiling.count:,} tiles; at most "
                            f"{1 << BLOCK_BITS:,}")
        return tiling

    @property
    def tile_m(self) -> float:
        return self.tile_cells * self.pixel_size

    @property
    def grid(self) -> tuple[int, int]:
        """Tiles across (columns) and down (rows)."""
        rows, cols = self.shape
        return math.ceil(cols / self.tile_cells), math.ceil(rows / self.tile_cells)

    @property
    def count(self) -> int:
        nx, ny = self.grid
        return nx * ny

    @property
    def blocks_across(self) -> int:
        return math.ceil(self.shape[1] / BLOCK_CELLS)

    def tile(self, i: int, j: int) -> Tile:
        rows, cols = self.shape
        tc = self.tile_cells
        return Tile(i, j, slice(j * tc, min((j + 1) * tc, rows)),
                    slice(i * tc, min((i + 1) * tc, cols)), self.pixel_size)

    def tiles(self) -> list[Tile]:
        nx, ny = self.grid
        return [self.tile(i, j) for j in range(ny) for i in range(nx)]

    def neighbours(self, t: Tile) -> list[Tile]:
        """The up to 8 tiles around ``t``, in row order."""
        nx, ny = self.grid
        return [self.tile(i, j) for j in range(t.j - 1, t.j + 2) for i in range(t.i - 1, t.i + 2)
                if 0 <= i < nx and 0 <= j < ny and (i, j) != (t.i, t.j)]

    def cells_of(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Column and row of the cell under each point (may lie off the map)."""
        px = self.pixel_size
        return np.floor(x / px).astype(np.int64), np.floor(y / px).astype(np.int64)

    def blocks_of(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        col, row = self.cells_of(x, y)
        return (row // BLOCK_CELLS) * self.blocks_across + col // BLOCK_CELLS

    def in_tile(self, t: Tile, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        col, row = self.cells_of(x, y)
        return ((col >= t.cols.start) & (col < t.cols.stop) & (row >= t.rows.start)
                & (row < t.rows.stop))

    def near_tile(self, t: Tile, x: np.ndarray, y: np.ndarray, margin: float) -> np.ndarray:
        """Points within ``margin`` metres of the tile's cells (a square margin)."""
        x0, y0, x1, y1 = t.box
        return (x >= x0 - margin) & (x < x1 + margin) & (y >= y0 - margin) & (y < y1 + margin)
