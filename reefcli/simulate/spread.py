"""The population a simulation starts from, tile by tile.

- **The random spread** (``--count``): how many individuals each block gets is one
  multinomial draw over the whole map's blocks, weighted by their wet cells (the same for
  every tiling); within a block, species, spot, size and age come from draws keyed by
  (block, number), ids name the block. Sizes are log-uniform from recruit to half the
  maximum, ages consistent with size. A guest (an anemonefish) joins the nearest host of
  the spread within CUTOFF_M and settles within its reach, or is left out.
- **A hand-placed table** (``--initial``): each row goes to the tile under it; its id is
  its row number.
"""

from __future__ import annotations

import numpy as np

from reefcli import rng as rngs
from reefcli.formats.population import Population
from reefcli.simulate import draws, kernels
from reefcli.simulate.phases import Model, TileEnv, join, wet_blocks
from reefcli.simulate.tiling import CUTOFF_M, Tile, pack_ids


def block_counts(model: Model, wet: np.ndarray, count: int) -> np.ndarray:
    """Individuals per block of the map (index: row-major block index)."""
    from reefcli.simulate.tiling import BLOCK_CELLS

    rows, cols = wet.shape
    b = BLOCK_CELLS
    padded = np.zeros((-(-rows // b) * b, -(-cols // b) * b), dtype=np.int64)
    padded[:rows, :cols] = wet
    per = padded.reshape(padded.shape[0] // b, b, padded.shape[1] // b, b).sum(axis=(1, 3))
    weights = per.ravel().astype(np.float64)
    if weights.sum() == 0 or count == 0:
        return np.zeros(len(weights), dtype=np.int64)
    gen = rngs.stream(model.seed, "simulate.initial")
    return gen.multinomial(int(count), weights / weights.sum())


def spread(model: Model, tile: Tile, env: TileEnv, counts: np.ndarray) -> Population:
    """Everyone the random spread draws in the tile's blocks (guests where drawn)."""
    t, seed = model.table, model.seed
    blocks, sizes, offsets, cells = wet_blocks(model.tiling, tile, env)
    n = counts[blocks] if len(blocks) else np.zeros(0, dtype=np.int64)
    which = np.repeat(np.arange(len(blocks)), n)
    j = np.arange(len(which)) - np.repeat(np.cumsum(n) - n, n)
    b = blocks[which] if len(blocks) else np.zeros(0, dtype=np.int64)

    def u(purpose):
        return draws.uniform(seed, purpose, 0, b, j)

    nsp = len(t.ids)
    species = np.minimum(np.floor(u("simulate.initial.species") * nsp), nsp - 1).astype(
        np.int64)
    pick = np.floor(u("simulate.initial.cell") * sizes[which]).astype(np.int64)
    flat = cells[offsets[which] + pick] if len(cells) else pick
    row, col = np.divmod(flat, model.tiling.shape[1])
    px = env.pixel_size
    x = (col + u("simulate.initial.x")) * px
    y = (row + u("simulate.initial.y")) * px
    lo, hi = t.recruit_radius[species], 0.5 * t.max_radius[species]
    radius = draws.log_uniform(u("simulate.initial.size"), lo, hi)
    years = (radius - lo) / t.rate[species]
    age = np.round(np.minimum(years, 0.8 * t.lifespan[species]) / model.dt).astype(np.int32)
    ids = pack_ids(0, b, j)
    return born(model, env, ids, species, x, y, radius, age)


def born(model: Model, env: TileEnv, ids, species, x, y, radius, age) -> Population:
    g = env.growth_at(species, x, y)
    yaw = 2.0 * np.pi * draws.uniform(model.seed, "simulate.yaw", 0, ids)
    return Population.from_arrays(id=ids, species=species, x=x, y=y, radius=radius, age=age,
                                  growth=g, vigor=np.clip(g, 0.0, 1.0), yaw=yaw)


def settle_guests(model: Model, tile: Tile, env: TileEnv, drawn: list[Population]) -> \
        Population:
    """The tile's share of the spread: ``drawn`` is the tile's own draw first, then its
    neighbours'. Non-guests stay where drawn; guests move to the nearest host."""
    t = model.table
    own = drawn[0]
    gsp = t.host[own.species.astype(np.int64)]
    keep = own.select(gsp < 0)
    if not t.hosted:
        return keep.sorted_by_id()
    everyone = join(drawn)
    sp = everyone.species.astype(np.int64)
    hosts = everyone.select(t.is_host[sp])
    guests = everyone.select(t.host[sp] >= 0)
    guests = guests.select(model.tiling.near_tile(tile, guests.x, guests.y,
                                                  model.guest_margin_m))
    if len(guests) and len(hosts):
        gs = guests.species.astype(np.int64)
        at = kernels.nearest_host(guests.x, guests.y, t.host[gs], np.full(len(gs), CUTOFF_M),
                                  hosts.x, hosts.y, hosts.species.astype(np.int64))
        guests = guests.select(at >= 0)
        h = at[at >= 0]
        gs = guests.species.astype(np.int64)
        dist = (hosts.radius[h] + t.host_reach[gs]) * np.sqrt(
            draws.uniform(model.seed, "simulate.initial.guest", 0, guests.id))
        turn = draws.uniform(model.seed, "simulate.initial.guest.turn", 0, guests.id)
        guests.x, guests.y = draws.polar(hosts.x[h], hosts.y[h], dist, turn)
        guests = guests.select(model.tiling.in_tile(tile, guests.x, guests.y))
        guests.growth = env.growth_at(guests.species, guests.x, guests.y)
        guests.vigor = np.clip(guests.growth, 0.0, 1.0)
        keep = keep.extend(guests)
    return keep.sorted_by_id()


def placed(model: Model, tile: Tile, env: TileEnv, table: dict) -> Population:
    """The rows of an --initial table that lie in the tile (checked against the map by
    reefcli/simulate/initial.py), with their row numbers as ids."""
    t = model.table
    species = table["species"].astype(np.int64)
    x, y = table["x"], table["y"]
    mine = np.flatnonzero(model.tiling.in_tile(tile, x, y))
    radius = table.get("radius")
    radius = t.recruit_radius[species] if radius is None else radius
    age = table.get("age")
    age = np.zeros(len(x)) if age is None else age
    return born(model, env, mine.astype(np.int64), species[mine], x[mine], y[mine],
                radius[mine], age[mine].astype(np.int32))
