"""How many individuals a run will reach, and the memory they need, estimated before it starts.

The estimate is a pilot run of the model itself on a sample of the reef: square windows
(at least 32 m and 4 cells a side) centred on wet cells drawn at random, about a tenth of the
wet area and at most a hectare in all, each seeded with its share of the initial count and
run for the same steps. Their populations, scaled by the wet area they stand for, give the
run's population after its steps and at its peak. Growth, competition, recruitment and the
larvae from outside all act in the windows as on the whole reef, so the estimate follows the
species' sizes, the habitat their growth factors allow and the site. Windows are small
against the reef but large against a colony and its dispersal, so their edges matter little.

Memory is what a stage needs per cell of the map and per individual (measured,
docs/model.md#memory), plus the interpreter's own; the run is refused when the peak
population would exceed ``max_individuals`` (by default what fits in half of this
machine's memory).
"""

from __future__ import annotations

import os
from dataclasses import asdict, dataclass

import numpy as np

from reefcli import rng as rngs
from reefcli.errors import ReefError

PILOT_FRACTION = 0.1  # of the wet area
PILOT_MAX_M2 = 10_000.0
WINDOW_MIN_M = 32.0
WINDOW_MIN_CELLS = 4
WINDOWS = (4, 64)  # fewest and most windows
# Peak memory of a whole build (measured, docs/model.md#memory):
BASE_BYTES = 750 * 2**20  # the interpreter and the libraries of every stage (USD, GL, ...)
BYTES_PER_CELL = 1150  # environment maps, growth factors, the seabed's textures and meshes
BYTES_PER_INDIVIDUAL = 1500  # the population, its decoded variant, tips, batches, prims


@dataclass(frozen=True)
class Estimate:
    final: int  # individuals after the run's steps
    peak: int  # most individuals at any step
    wet_area_m2: float
    pilot_area_m2: float
    windows: int
    memory_bytes: int  # at the peak

    def as_dict(self) -> dict:
        return asdict(self)


def memory_bytes(cells: int, individuals: int) -> int:
    return BASE_BYTES + BYTES_PER_CELL * int(cells) + BYTES_PER_INDIVIDUAL * int(individuals)


def machine_memory_bytes() -> int:
    try:
        return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return 8 * 2**30


def default_max_individuals(cells: int) -> int:
    """What fits in half of this machine's memory next to a map of ``cells`` cells."""
    room = machine_memory_bytes() // 2 - BASE_BYTES - BYTES_PER_CELL * int(cells)
    return max(0, room // BYTES_PER_INDIVIDUAL)


def _windows(env, gen: np.random.Generator) -> tuple[list[tuple[slice, slice]], int]:
    """Row and column slices of the pilot windows (wet cells at their centres), and their
    side in cells."""
    rows, cols = env.depth.shape
    px = env.pixel_size
    wet = np.flatnonzero(env.wet.ravel())
    side = int(min(max(WINDOW_MIN_CELLS, np.ceil(WINDOW_MIN_M / px)), rows, cols))
    budget = min(PILOT_FRACTION * len(wet) * px * px, PILOT_MAX_M2)
    count = int(np.clip(np.ceil(budget / (side * px) ** 2), *WINDOWS))
    centres = gen.choice(wet, size=min(count, len(wet)), replace=False)
    out = []
    for c in np.sort(centres):
        r, q = divmod(int(c), cols)
        r0 = int(np.clip(r - side // 2, 0, rows - side))
        q0 = int(np.clip(q - side // 2, 0, cols - side))
        out.append((slice(r0, r0 + side), slice(q0, q0 + side)))
    return out, side


def _mosaic(env, windows: list[tuple[slice, slice]]):
    """The windows side by side in one row: one environment for one pilot simulation."""
    from reefcli.ecology.environment import Environment, MapFields, local_environment

    def row(a):
        return np.ascontiguousarray(np.concatenate([a[rs, cs] for rs, cs in windows], axis=1))

    if isinstance(env, MapFields):
        return local_environment(row(env.depth), row(env.height), env.pixel_size, env.site,
                                 env.species)

    return Environment(depth=row(env.depth), pixel_size=env.pixel_size,
                       wave_height=row(env.wave_height),
                       orbital_velocity=row(env.orbital_velocity),
                       shear_stress=row(env.shear_stress), light=row(env.light),
                       growth={sid: row(g) for sid, g in env.growth.items()})


class _Tiles:
    """The windows as tiles of one simulation. A larva dispersing from a tile lands where it
    would on the whole reef: lost if that is off the map or where its species cannot grow
    (as in the full run); otherwise in its own tile, wrapped round as a torus, standing for
    the larvae the reef around the window would send into it."""

    def __init__(self, env, windows, side: int, species: list):
        self.px, self.side = env.pixel_size, side
        self.width = side * env.pixel_size
        self.origin = np.array([(cs.start, rs.start) for rs, cs in windows],
                               dtype=np.float64) * env.pixel_size  # tile corner, full map
        from reefcli.ecology.environment import MapFields

        self.fields = env if isinstance(env, MapFields) else None
        self.growth = None if self.fields is not None else \
            np.stack([env.growth[s.id] for s in species])
        self.shape = env.depth.shape

    def redirect(self, species, mother_x, mother_y, x, y):
        tile = np.clip(np.floor(mother_x / self.width).astype(np.int64), 0,
                       len(self.origin) - 1)
        fx = x - tile * self.width + self.origin[tile, 0]  # where it lands on the full map
        fy = y + self.origin[tile, 1]
        col, row = np.floor(fx / self.px).astype(np.int64), np.floor(fy / self.px).astype(
            np.int64)
        inside = (col >= 0) & (col < self.shape[1]) & (row >= 0) & (row < self.shape[0])
        g = np.full(len(x), -1.0)
        sp = species[inside].astype(np.int64)
        if self.fields is not None:
            stack = self.fields.growth_stack_at(row[inside], col[inside])
            g[inside] = stack[sp, np.arange(len(sp))]
        else:
            g[inside] = self.growth[sp, row[inside], col[inside]]
        lands = np.isfinite(g) & (g > 0)
        local_x = np.mod(x - tile * self.width, self.width) + tile * self.width
        return local_x, np.mod(y, self.width), lands


def estimate_population(env, species: list, site, seed: int, steps: int, count: int,
                        limit: int | None = None) -> Estimate:
    """The pilot run (module docstring) for a run of ``steps`` from ``count`` individuals
    spread at random. It stops as soon as the population it stands for passes ``limit``:
    the run will be refused anyway, and a pilot of a huge map need not finish."""
    from reefcli.simulate.model import Simulation

    gen = rngs.stream(seed, "simulate.capacity")
    wet_cells = int(np.isfinite(env.depth).sum())
    px2 = env.pixel_size ** 2
    windows, side = _windows(env, gen)
    pilot = _mosaic(env, windows)
    pilot_cells = int(np.isfinite(pilot.depth).sum())
    sim = Simulation(pilot, species, site, int(gen.integers(2**31)),
                     tiles=_Tiles(env, windows, side, species))
    sim.seed_random(round(count * pilot_cells / max(wet_cells, 1)))
    scale = wet_cells / max(pilot_cells, 1)
    totals = [len(sim.population)]
    for _ in range(steps):
        if limit is not None and max(totals) * scale > limit:
            break
        totals.append(sim.step().count)
    final, peak = round(totals[-1] * scale), round(max(totals) * scale)
    return Estimate(final=final, peak=peak, wet_area_m2=wet_cells * px2,
                    pilot_area_m2=pilot_cells * px2, windows=len(windows),
                    memory_bytes=memory_bytes(env.depth.size, peak))


def limit_for(dm, max_individuals: int | None) -> int:
    return (default_max_individuals(dm.depth.size) if max_individuals is None
            else int(max_individuals))


def check_cells(dm, path) -> None:
    """Refuse a map whose cells alone would fill half of this machine's memory."""
    need = memory_bytes(dm.depth.size, 0)
    if need <= machine_memory_bytes() // 2:
        return
    rows, cols = dm.depth.shape
    raise ReefError(
        f"{path}: {cols:,} x {rows:,} cells at {dm.pixel_size:g} m need about "
        f"{need / 2**30:,.1f} GiB before a single individual, over half of this machine's "
        f"{machine_memory_bytes() / 2**30:,.0f} GiB. Build a part of the map with --region "
        f"X0,Y0,X1,Y1 (it is {cols * dm.pixel_size:,.0f} m x {rows * dm.pixel_size:,.0f} m) "
        f"or a coarser --pixel-size")


def tile_cells(dm, tile_m: float) -> int:
    """Cells of one tile (at most the map's)."""
    return min(round(tile_m / dm.pixel_size) ** 2, dm.depth.size)


def check_start(count: int, source: str, max_individuals: int | None, dm,
                tile_m: float | None = None) -> None:
    """Refuse a start population (of one tile ``tile_m`` across, for a tiled build) over
    the limit before the pilot run allocates it."""
    cells = dm.depth.size if tile_m is None else tile_cells(dm, tile_m)
    limit = default_max_individuals(cells) if max_individuals is None else max_individuals
    if count <= limit:
        return
    need = memory_bytes(cells, count)
    if tile_m is not None:
        raise ReefError(f"{source}: about {count:,} individuals to start from in one tile of "
                        f"{tile_m:g} m would need about {need / 2**30:,.1f} GiB; the limit "
                        f"is {limit:,}: give a smaller --tile-size (at least 256 m)")
    what = ("--max-individuals" if max_individuals is not None
            else "what fits in half of this machine's memory")
    raise ReefError(f"{source}: {count:,} individuals to start from would need about "
                    f"{need / 2**30:,.1f} GiB; the limit is {limit:,} ({what}). Start from "
                    f"fewer, or raise --max-individuals if the machine has the memory")


def check_capacity(estimate: Estimate, max_individuals: int | None, dm,
                   tile_m: float | None = None) -> None:
    """Refuse a run whose peak population (of one tile, for a tiled build of tiles
    ``tile_m`` across) is over the limit, saying what to do instead."""
    limit = limit_for(dm, max_individuals) if tile_m is None else (
        default_max_individuals(tile_cells(dm, tile_m)) if max_individuals is None
        else max_individuals)
    if estimate.peak <= limit:
        return
    if tile_m is not None:
        raise ReefError(
            f"one tile of {tile_m:g} m would grow to about {estimate.peak:,} individuals and "
            f"need about {estimate.memory_bytes / 2**30:,.1f} GiB; the limit is {limit:,}: "
            f"give a smaller --tile-size (at least 256 m)")
    rows, cols = dm.depth.shape
    source = ("--max-individuals" if max_individuals is not None
              else "what fits in half of this machine's memory")
    raise ReefError(
        f"this run would grow to about {estimate.peak:,} individuals (estimated from a pilot "
        f"run on {estimate.pilot_area_m2 / 1e4:.2f} ha of the {estimate.wet_area_m2 / 1e4:,.1f} "
        f"ha wet area) and need about {estimate.memory_bytes / 2**30:,.1f} GiB; the limit is "
        f"{limit:,} ({source}). Build a part of the map with --region X0,Y0,X1,Y1 (the map "
        f"is {cols * dm.pixel_size:,.0f} m x {rows * dm.pixel_size:,.0f} m), run fewer "
        f"--steps, build it in tiles on a cluster (reefcli build --tile-size 256 "
        f"--scheduler tcp://HOST:PORT, docs/cluster.md), or raise --max-individuals if the "
        f"machine has the memory")
