"""One growth step of one tile, in two phases that meet the neighbours in between.

The model (reefcli/simulate/model.py's docstring) is written so that every decision about an
individual depends only on what lies near it:

- **Phase A** (the tile's own individuals, with strips of its neighbours' ``strip_m`` wide):
  death by chance and age (draws keyed by id), growth, competition, death by size and of
  guests without a host; then the larvae of its mothers (draws keyed by the mother's id)
  and of the supply from outside (keyed by block). Competition needs neighbours within
  2 r_max, and a guest's host within its reach: the strips hold both, and one radius more
  so the hosts in them are themselves decided exactly.
- **Phase B** (the tile's survivors, with its neighbours' survivors near its edge, their
  hosts, and every larva landing within reach): guests' larvae home in on the nearest host
  within CUTOFF_M, up to its capacity in priority order; larvae settle where their species
  grows and no resident covers the spot, unless a larva of higher priority overlaps them.
  A settler belongs to the tile where it settles, and its id names its block.

The untiled run is the same two phases on one tile with no neighbours, so a tiled run gives
the same individuals, with the same bytes (tests/test_tiled.py).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from reefcli.formats.population import Population
from reefcli.simulate import draws, kernels
from reefcli.simulate.tiling import CUTOFF_M, Tile, Tiling, pack_ids, ranks_within


@dataclass(frozen=True)
class Model:
    """What every tile of one simulation shares (small: sent with each task)."""

    table: object  # SpeciesTable
    rules: object  # site.simulation
    seed: int
    tiling: Tiling
    supply_scale: float = 1.0  # the pilot run's windows stand for a larger area

    @property
    def dt(self) -> float:
        return self.rules.step_years

    @property
    def strip_m(self) -> float:
        """Width of the strips of neighbours phase A needs (module docstring)."""
        t = self.table
        reach = float(t.host_reach.max()) if len(t.host_reach) else 0.0
        return 3.0 * float(t.max_radius.max()) + reach + self.settle_margin_m

    @property
    def settle_margin_m(self) -> float:
        """The farthest one larva's spot can overlap another's."""
        return 2.0 * float(self.table.recruit_radius.max())

    @property
    def guest_margin_m(self) -> float:
        return CUTOFF_M + self.strip_m


@dataclass
class TileEnv:
    """A tile's growth factors and wet cells, with a margin of ``strip_m`` around it."""

    growth: np.ndarray  # (species, rows, cols) float32, -1 where nothing grows
    wet: np.ndarray  # (rows, cols) bool
    row0: int  # the crop's first cell in the map
    col0: int
    pixel_size: float
    cache: dict = field(default_factory=dict, compare=False, repr=False)  # wet_blocks

    @classmethod
    def crop(cls, growth_stack, wet, tile: Tile, margin_cells: int) -> TileEnv:
        r0 = max(tile.rows.start - margin_cells, 0)
        c0 = max(tile.cols.start - margin_cells, 0)
        rs = slice(r0, min(tile.rows.stop + margin_cells, wet.shape[0]))
        cs = slice(c0, min(tile.cols.stop + margin_cells, wet.shape[1]))
        return cls(np.ascontiguousarray(growth_stack[:, rs, cs]),
                   np.ascontiguousarray(wet[rs, cs]), r0, c0, tile.pixel_size)

    def growth_at(self, species: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Growth factor of each species at each point; -1 off the crop or where dry."""
        px = self.pixel_size
        col = np.floor(x / px).astype(np.int64) - self.col0
        row = np.floor(y / px).astype(np.int64) - self.row0
        rows, cols = self.wet.shape
        inside = (col >= 0) & (col < cols) & (row >= 0) & (row < rows)
        g = self.growth[species.astype(np.int64), np.clip(row, 0, rows - 1),
                        np.clip(col, 0, cols - 1)]
        return np.where(inside, g, -1.0).astype(np.float32)


@dataclass
class Candidates:
    """Larvae looking for a place: species, landing point and a key unique to each (a
    mother's id and her larva's number, or -1 - block and the supply's number)."""

    species: np.ndarray
    x: np.ndarray
    y: np.ndarray
    key_a: np.ndarray
    key_b: np.ndarray

    @classmethod
    def empty(cls) -> Candidates:
        f, i = np.empty(0), np.empty(0, dtype=np.int64)
        return cls(np.empty(0, dtype=np.int16), f, f, i, i)

    def select(self, m) -> Candidates:
        return Candidates(self.species[m], self.x[m], self.y[m], self.key_a[m], self.key_b[m])

    @classmethod
    def join(cls, parts: list[Candidates]) -> Candidates:
        parts = [p for p in parts if len(p.x)] or [cls.empty()]
        return cls(*(np.concatenate([getattr(p, f) for p in parts])
                     for f in ("species", "x", "y", "key_a", "key_b")))


@dataclass
class PhaseA:
    """What phase A leaves: the survivors, their living hosts, each surviving guest's host
    (guest species, host id), the larvae, and the step's counts."""

    survivors: Population
    hosts: Population
    homes: tuple[np.ndarray, np.ndarray]
    larvae: Candidates
    deaths: dict = field(default_factory=dict)
    pairs: int = 0


def join(pops: list[Population]) -> Population:
    out = Population.empty()
    for p in pops:
        if len(p):
            out = out.extend(p)
    return out


def _area(model: Model, tile: Tile, margin: float) -> tuple[tuple, tuple]:
    """(extent, origin) of a grid over the tile and ``margin`` around it."""
    x0, y0, x1, y1 = tile.box
    return (x1 - x0 + 2 * margin, y1 - y0 + 2 * margin), (x0 - margin, y0 - margin)


# -- phase A ------------------------------------------------------------------------------
def phase_a(model: Model, tile: Tile, env: TileEnv, own: Population, strips: Population,
            step: int, redirect=None) -> PhaseA:
    t, dt, seed, rules = model.table, model.dt, model.seed, model.rules
    pop = own.extend(strips) if len(strips) else own
    owned = np.zeros(len(pop), dtype=bool)
    owned[:len(own)] = True
    sp = pop.species.astype(np.int64)
    deaths = {}

    # 1. background mortality and old age
    p_die = 1.0 - draws.power(1.0 - t.mortality, dt)
    random_death = draws.uniform(seed, "simulate.mortality", step, pop.id) < p_die[sp]
    old = (pop.age + 1) * dt > t.lifespan[sp]
    deaths["mortality"] = int(np.count_nonzero(random_death & ~old & owned))
    deaths["age"] = int(np.count_nonzero(old & owned))
    keep = ~(random_death | old)
    pop, owned = pop.select(keep), owned[keep]
    sp = pop.species.astype(np.int64)

    # 2. growth by the site's growth factor
    g = pop.growth.astype(np.float64)
    rate = t.rate[sp] * dt
    r_old = pop.radius
    r = r_old + np.where(g > 0, rate * g * (1.0 - r_old / t.max_radius[sp]), rate * g)
    r = np.maximum(r, 0.0)

    # 3. competition for space (self-thinning)
    extent, origin = _area(model, tile, model.strip_m)
    layer = t.layer[sp]
    grid = kernels.Grid(pop.x, pop.y, extent, kernels.grid_cell_size(r, extent), origin)
    o = grid.order
    score = g * r * t.strength[sp]
    inh, cap, pairs = kernels.compete(pop.x[o], pop.y[o], r[o], score[o], layer[o],
                                      pop.id[o], owned[o], grid.start, grid.cell, grid.ncx,
                                      grid.ncy, grid.ox, grid.oy, rules.overlap_allowed)
    inhibited, capped = grid.unsorted(inh), grid.unsorted(cap)
    r = np.minimum(np.where(inhibited, r - rules.inhibition * rate, r), capped)
    realised = np.clip((r - r_old) / rate, 0.0, 1.0)
    m = rules.vigor_memory
    pop.vigor = (m * pop.vigor + (1.0 - m) * realised).astype(np.float32)
    pop.radius = r

    # 4. death by size, then the guests no living host keeps
    gone = r < t.min_radius[sp]
    deaths["size"] = int(np.count_nonzero(gone & owned))
    homes = (np.empty(0, dtype=np.int64), np.empty(0, dtype=np.int64))
    if t.hosted:
        homeless, homes = _homeless(model, tile, pop, sp, ~gone, owned)
        deaths["host"] = int(np.count_nonzero(homeless & owned))
        gone |= homeless
    survivors = pop.select(owned & ~gone)
    ssp = survivors.species.astype(np.int64)
    hosts = survivors.select(t.is_host[ssp]) if t.hosted else Population.empty()

    # 5. larvae of the tile's mothers, and from outside over its blocks
    larvae = Candidates.join([_kids(model, survivors, step, redirect),
                              _supply(model, tile, env, step)])
    return PhaseA(survivors, hosts, homes, larvae, deaths, int(pairs))


def _homeless(model, tile, pop, sp, alive, owned):
    """Living guests (the tile's own) with no living host within reach, and each kept
    guest's host id."""
    t = model.table
    guest = np.flatnonzero(alive & owned & (t.host[sp] >= 0))
    hosts = np.flatnonzero(alive & t.is_host[sp])
    gsp = sp[guest]
    extent, origin = _area(model, tile, model.strip_m)
    at = kernels.host_within_reach(pop.x[guest], pop.y[guest], t.host[gsp], t.host_reach[gsp],
                                   pop.x[hosts], pop.y[hosts], pop.radius[hosts], sp[hosts],
                                   pop.id[hosts], extent, origin)
    out = np.zeros(len(pop), dtype=bool)
    out[guest[at < 0]] = True
    return out, (gsp[at >= 0], pop.id[hosts[at[at >= 0]]])


def _kids(model: Model, pop: Population, step: int, redirect) -> Candidates:
    t, dt, seed = model.table, model.dt, model.seed
    sp = pop.species.astype(np.int64)
    mature = (pop.age * dt >= t.maturity[sp]) & (pop.growth > 0)
    parents = np.flatnonzero(mature)
    psp = sp[parents]
    lam = t.fecundity[psp] * dt * (pop.radius[parents] / t.max_radius[psp]) ** 2 \
        * pop.growth[parents]
    n = draws.poisson(seed, "simulate.larvae", step, pop.id[parents], lam)
    mother = np.repeat(parents, n)
    k = np.arange(len(mother)) - np.repeat(np.cumsum(n) - n, n)
    mid = pop.id[mother]
    ksp = sp[mother]
    dist = draws.exponential(draws.uniform(seed, "simulate.dispersal", step, mid, k),
                             t.dispersal[ksp])
    turn = draws.uniform(seed, "simulate.direction", step, mid, k)
    kx, ky = draws.polar(pop.x[mother], pop.y[mother], dist, turn)
    near = dist <= CUTOFF_M
    if redirect is not None:
        kx, ky, lands = redirect(ksp, pop.x[mother], pop.y[mother], kx, ky)
        near &= lands
    return Candidates(ksp.astype(np.int16), kx, ky, mid, k).select(near)


def _supply(model: Model, tile: Tile, env: TileEnv, step: int) -> Candidates:
    """Larvae from outside: Poisson(supply * dt * wet hectares) per block and species,
    landing uniformly on the block's wet cells."""
    t, dt, seed = model.table, model.dt, model.seed
    nsp = len(t.ids)
    if not np.any(t.supply > 0):
        return Candidates.empty()
    blocks, counts, offsets, cells = wet_blocks(model.tiling, tile, env)
    if not len(blocks):
        return Candidates.empty()
    ha = counts * env.pixel_size**2 / 1e4 * model.supply_scale
    key = (blocks[:, None] * nsp + np.arange(nsp)[None, :]).ravel()
    lam = (t.supply[None, :] * dt * ha[:, None]).ravel()
    n = draws.poisson(seed, "simulate.supply", step, key, lam)
    which = np.repeat(np.arange(len(key)), n)
    j = np.arange(len(which)) - np.repeat(np.cumsum(n) - n, n)
    b, s = np.divmod(which, nsp)
    key_a = -1 - blocks[b]
    key_b = s * (1 << 32) + j
    pick = np.floor(draws.uniform(seed, "simulate.supply.cell", step, key_a, key_b)
                    * counts[b]).astype(np.int64)
    flat = cells[offsets[b] + pick]
    row, col = np.divmod(flat, model.tiling.shape[1])
    px = env.pixel_size
    x = (col + draws.uniform(seed, "simulate.supply.x", step, key_a, key_b)) * px
    y = (row + draws.uniform(seed, "simulate.supply.y", step, key_a, key_b)) * px
    return Candidates(s.astype(np.int16), x, y, key_a, key_b)


def wet_blocks(tiling: Tiling, tile: Tile, env: TileEnv):
    """The tile's blocks with wet cells: (blocks, counts, offsets, cells), block k's wet
    cells (map-wide cell index, in row order) being ``cells[offsets[k]:][:counts[k]]``.
    Made once per tile environment: the outside supply reads it every step."""
    from reefcli.simulate.tiling import BLOCK_CELLS

    key = ("wet_blocks", tile.rows.start, tile.rows.stop, tile.cols.start, tile.cols.stop)
    if key in env.cache:
        return env.cache[key]
    rr, cc = np.nonzero(env.wet)
    rr, cc = rr + env.row0, cc + env.col0
    inside = ((rr >= tile.rows.start) & (rr < tile.rows.stop) & (cc >= tile.cols.start)
              & (cc < tile.cols.stop))
    rr, cc = rr[inside], cc[inside]
    block = (rr // BLOCK_CELLS) * tiling.blocks_across + cc // BLOCK_CELLS
    flat = rr * tiling.shape[1] + cc
    order = np.lexsort((flat, block))
    block, flat = block[order], flat[order]
    blocks, offsets, counts = np.unique(block, return_index=True, return_counts=True)
    env.cache[key] = out = (blocks, counts.astype(np.int64), offsets.astype(np.int64), flat)
    return out


# -- what a neighbour needs ---------------------------------------------------------------
def a_piece(model: Model, a: PhaseA, target: Tile) -> PhaseA:
    """Of ``a``, what phase B of the neighbour ``target`` reads."""
    tiling = model.tiling
    s = a.survivors
    gsp = model.table.host[a.larvae.species.astype(np.int64)] >= 0
    margin = np.where(gsp, model.guest_margin_m, model.strip_m)
    lx, ly = a.larvae.x, a.larvae.y
    x0, y0, x1, y1 = target.box
    near = (lx >= x0 - margin) & (lx < x1 + margin) & (ly >= y0 - margin) & (ly < y1 + margin)
    return PhaseA(s.select(tiling.near_tile(target, s.x, s.y, model.strip_m)), a.hosts,
                  a.homes, a.larvae.select(near))


def b_piece(model: Model, pop: Population, target: Tile) -> Population:
    """Of a tile's population after its step, the strip phase A of ``target`` reads."""
    return pop.select(model.tiling.near_tile(target, pop.x, pop.y, model.strip_m))


# -- phase B ------------------------------------------------------------------------------
def phase_b(model: Model, tile: Tile, env: TileEnv, a: PhaseA, pieces: list[PhaseA],
            step: int) -> tuple[Population, int]:
    """The tile's population after the step (sorted by id), and its settlers' count."""
    t, seed = model.table, model.seed
    tiling = model.tiling
    residents = join([a.survivors] + [p.survivors for p in pieces])
    larvae = Candidates.join([a.larvae] + [p.larvae for p in pieces])
    prio = draws.bits(seed, "simulate.priority", step, larvae.key_a, larvae.key_b)
    order = np.lexsort((larvae.key_b, larvae.key_a, prio))
    rank = np.empty(len(order), dtype=np.int64)
    rank[order] = np.arange(len(order))
    x, y = larvae.x.copy(), larvae.y.copy()
    csp = larvae.species.astype(np.int64)
    found = np.ones(len(x), dtype=bool)
    if t.hosted:
        hosts = join([a.hosts] + [p.hosts for p in pieces])
        homes = [np.concatenate(h) for h in zip(a.homes, *[p.homes for p in pieces],
                                                strict=True)]
        found = _onto_hosts(model, tile, larvae, rank, x, y, hosts, homes, step)
    near = found & tiling.near_tile(tile, x, y, model.settle_margin_m)
    idx = np.flatnonzero(near)
    idx = idx[env.growth_at(csp[idx], x[idx], y[idx]) > 0]
    r0 = t.recruit_radius[csp[idx]]
    extent, origin = _area(model, tile, model.strip_m)
    if len(idx):
        rsp = residents.species.astype(np.int64)
        free = kernels.settle(x[idx], y[idx], r0, t.layer[csp[idx]], rank[idx], residents.x,
                      residents.y, residents.radius, t.layer[rsp], extent, origin,
                      max(1e-3, 4.0 * float(t.recruit_radius.max())),
                      model.rules.overlap_allowed)
        idx, r0 = idx[free], r0[free]
    mine = tiling.in_tile(tile, x[idx], y[idx])
    idx, r0 = idx[mine], r0[mine]
    block = tiling.blocks_of(x[idx], y[idx])
    ids = pack_ids(step + 1, block, ranks_within(block, rank[idx]))
    g = env.growth_at(csp[idx], x[idx], y[idx])
    yaw = 2.0 * np.pi * draws.uniform(seed, "simulate.yaw", 0, ids)
    born = Population.from_arrays(id=ids, species=csp[idx], x=x[idx], y=y[idx], radius=r0,
                                  age=0, growth=g, vigor=np.clip(g, 0.0, 1.0), yaw=yaw)
    out = a.survivors.extend(born).sorted_by_id()
    out.age = out.age + 1
    return out, len(born)


def _onto_hosts(model, tile, larvae: Candidates, rank, x, y, hosts: Population, homes,
                step: int) -> np.ndarray:
    """Guests' larvae home in on the nearest living host whose centre lies within their
    search (their dispersal distance, at most CUTOFF_M) of where they land; a host keeps at
    most ``host_capacity`` of a species, its residents first, then larvae by priority. The
    settling spot is drawn within the host's reach. ``x`` and ``y`` change in place;
    returns which larvae found a place (the others: all that are not guests)."""
    t, seed = model.table, model.seed
    sp = larvae.species.astype(np.int64)
    found = np.ones(len(sp), dtype=bool)
    guest = np.flatnonzero(t.host[sp] >= 0)
    guest = guest[model.tiling.near_tile(tile, x[guest], y[guest], model.guest_margin_m)]
    found[t.host[sp] >= 0] = False
    if len(guest) == 0 or len(hosts) == 0:
        return found
    gsp = sp[guest]
    hsp = hosts.species.astype(np.int64)
    at = kernels.nearest_host(x[guest], y[guest], t.host[gsp],
                              np.minimum(t.dispersal[gsp], CUTOFF_M), hosts.x, hosts.y, hsp)
    ok = at >= 0
    hid = np.where(ok, hosts.id[np.maximum(at, 0)], -1)
    home_sp, home_id = homes
    for k in np.unique(gsp[ok]):
        if t.host_capacity[k] >= 2**40:
            continue
        mine = np.flatnonzero(ok & (gsp == k))
        resident = np.sort(home_id[home_sp == k])
        count = np.searchsorted(resident, hid[mine], side="right") \
            - np.searchsorted(resident, hid[mine], side="left")
        ok[mine] = ranks_within(hid[mine], rank[guest[mine]]) < t.host_capacity[k] - count
    g, h = guest[ok], at[ok]
    reach = hosts.radius[h] + t.host_reach[sp[g]]
    dist = reach * np.sqrt(draws.uniform(seed, "simulate.guest", step, larvae.key_a[g],
                                         larvae.key_b[g]))
    turn = draws.uniform(seed, "simulate.guest.turn", step, larvae.key_a[g], larvae.key_b[g])
    x[g], y[g] = draws.polar(hosts.x[h], hosts.y[h], dist, turn)
    found[g] = True
    return found
