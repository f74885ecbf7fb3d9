"""The ecosystem model: growth, competition (self-thinning), aging, death and recruitment.

One growth step of ``site.simulation.step_years`` years, in this order:
1. death by background mortality (a yearly chance) and by old age (age > lifespan);
2. growth: r += rate * dt * g * (1 - r / r_max) where the growth factor g > 0, and
   r += rate * dt * g (shrinking) where g < 0;
3. competition: in every overlapping same-layer pair the individual with the smaller score
   g * r * competitive_strength is inhibited: it shrinks by ``inhibition`` * rate * dt, and is
   cut back so that no pair overlaps by more than ``overlap_allowed`` (r_i + r_j);
4. death by size: below min_radius the individual disappears, and a hosted species (an
   anemonefish: ``ecology.host``) dies when no living individual of its host has its edge
   within ``host_distance_m``;
5. recruitment: each mature individual with g > 0 sends Poisson(rate * dt * (r/r_max)^2 * g)
   larvae an exponential distance (mean ``dispersal_m``, those beyond CUTOFF_M = 100 m are
   lost to the reef) away in a uniform direction, and larvae from outside arrive uniformly
   (``larval_supply_per_ha_year``, per block of the map). A guest's larva homes in on the
   nearest living host within its dispersal distance (at most CUTOFF_M) that has room. A
   larva settles only on a wet cell where its species' growth factor is positive, where no
   individual of its layer covers the spot, and where no larva of its layer with a higher
   priority (a draw per larva) would overlap it;
6. everyone ages one step.

Every draw is keyed by the individual, larva or block it decides (reefcli/simulate/draws.py),
and every rule reads only what lies within one tile of a point, so the map can be cut into
tiles that step side by side and give the same population as the whole map
(reefcli/simulate/phases.py, reefcli/simulate/tiled.py).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from reefcli import strict
from reefcli.ecology.environment import Environment
from reefcli.formats.population import Population
from reefcli.simulate import kernels
from reefcli.simulate.phases import Model, TileEnv, phase_a, phase_b
from reefcli.simulate.species_table import SpeciesTable
from reefcli.simulate.spread import block_counts, placed, settle_guests, spread
from reefcli.simulate.tiling import Tiling
from reefcli.site import Site
from reefcli.species.schema import Species


@dataclass
class StepStats:
    step: int
    count: int
    counts: np.ndarray  # per species
    cover: np.ndarray  # per species: sum of pi r^2 / wet area
    births: int
    deaths: dict[str, int] = field(default_factory=dict)
    pairs: int = 0


class Simulation:
    """The model over one area as one tile: the whole map, or the capacity pilot's windows."""

    def __init__(self, env: Environment, species: list[Species], site: Site, seed: int,
                 tiles=None):
        """``tiles``: the map is made of samples of a larger reef (the pilot run of
        reefcli/simulate/capacity.py); ``tiles.redirect(species, mother_x, mother_y, x, y)``
        says where each dispersing larva lands instead, and which are lost."""
        self.env = env
        self.tiles = tiles
        self.species = species
        self.table = SpeciesTable.from_species(species)
        self.site = site
        self.seed = int(seed)
        self.dt = site.simulation.step_years
        self.rules = site.simulation
        if self.table.hosted:
            import scipy.spatial  # noqa: F401 -- the larvae's host search; loaded once, here
        rows, cols = env.depth.shape
        self.shape = (rows, cols)
        self.extent = (cols * env.pixel_size, rows * env.pixel_size)
        self.model = Model(self.table, self.rules, self.seed,
                           Tiling.whole(self.shape, env.pixel_size))
        self.tile = self.model.tiling.tile(0, 0)
        self.tile_env = TileEnv.crop(growth_stack(env, species), env.wet, self.tile, 0)
        self.wet_area_ha = float(np.count_nonzero(env.wet)) * env.pixel_size**2 / 1e4
        self.population = Population.empty()
        self.steps_done = 0
        self.history: list[StepStats] = []

    # -- lookups ---------------------------------------------------------------------------
    def cells(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Row, column and an in-bounds flag of the depth-map cell under each point."""
        px = self.env.pixel_size
        col = np.floor(x / px).astype(np.int64)
        row = np.floor(y / px).astype(np.int64)
        inside = (col >= 0) & (col < self.shape[1]) & (row >= 0) & (row < self.shape[0])
        return np.clip(row, 0, self.shape[0] - 1), np.clip(col, 0, self.shape[1] - 1), inside

    def growth_at(self, species: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Growth factor of each species at each point; -1 off the map or on dry cells."""
        return self.tile_env.growth_at(np.asarray(species), x, y)

    # -- populating ------------------------------------------------------------------------
    def seed_random(self, count: int) -> None:
        """The random spread (reefcli/simulate/spread.py)."""
        counts = block_counts(self.model, self.env.wet, count)
        drawn = spread(self.model, self.tile, self.tile_env, counts)
        self.population = settle_guests(self.model, self.tile, self.tile_env, [drawn])

    def place(self, table: dict) -> None:
        """A hand-placed table (``--initial``), already checked."""
        self.population = placed(self.model, self.tile, self.tile_env, table)

    # -- one growth step -------------------------------------------------------------------
    def step(self) -> StepStats:
        step = self.steps_done
        redirect = self.tiles.redirect if self.tiles is not None else None
        a = phase_a(self.model, self.tile, self.tile_env, self.population, Population.empty(),
                    step, redirect)
        self.population, births = phase_b(self.model, self.tile, self.tile_env, a, [], step)
        self.steps_done += 1
        if strict.enabled:
            self._check_invariants()
        stats = step_stats(step, [tally(self.population, len(self.table.ids))], births,
                           [a.deaths], a.pairs, self.wet_area_ha * 1e4)
        self.history.append(stats)
        return stats

    def _check_invariants(self) -> None:
        pop = self.population
        t = self.table
        sp = pop.species.astype(np.int64)
        strict.check(bool(np.all(np.isfinite(pop.radius))), "non-finite radius")
        strict.check(bool(np.all(pop.radius >= t.min_radius[sp])), "radius below the minimum")
        strict.check(bool(np.all(pop.radius <= t.max_radius[sp] + 1e-12)),
                     "radius above the maximum")
        strict.check(bool(np.all((pop.growth >= -1) & (pop.growth <= 1))), "growth off [-1, 1]")
        strict.check(len(np.unique(pop.id)) == len(pop), "duplicate ids")
        worst = self.max_overlap()
        strict.check(worst <= self.rules.overlap_allowed + 1e-9,
                     f"overlap {worst:.4f} beyond the rule {self.rules.overlap_allowed}")

    def run(self, steps: int, on_step: Callable[[StepStats], None] | None = None) -> None:
        for _ in range(steps):
            stats = self.step()
            if on_step is not None:
                on_step(stats)

    def max_overlap(self) -> float:
        """Largest same-layer overlap fraction in the population (checked by tests)."""
        return max_overlap(self.population, self.table, self.extent)


def growth_stack(env: Environment, species: list[Species]) -> np.ndarray:
    """(species, rows, cols) growth factors, -1 where a species cannot be."""
    stack = np.stack([env.growth[s.id] for s in species]).astype(np.float32)
    stack[~np.isfinite(stack)] = -1.0
    return stack


def tally(pop: Population, nsp: int) -> tuple[np.ndarray, np.ndarray]:
    """Per species: individuals and the area they cover (sum of pi r^2)."""
    counts = np.bincount(pop.species, minlength=nsp)
    area = np.bincount(pop.species, weights=np.pi * pop.radius**2, minlength=nsp)
    return counts, area


def step_stats(step: int, tallies: list, births: int, deaths: list[dict], pairs: int,
               wet_m2: float) -> StepStats:
    """One step's figures from its tiles' (summed in tile order)."""
    counts = sum(c for c, _a in tallies)
    area = sum(a for _c, a in tallies)
    total = {}
    for d in deaths:
        for k, v in d.items():
            total[k] = total.get(k, 0) + v
    return StepStats(step=step, count=int(counts.sum()), counts=counts,
                     cover=area / max(wet_m2, 1e-12), births=int(births), deaths=total,
                     pairs=int(pairs))


def max_overlap(pop: Population, table: SpeciesTable, extent) -> float:
    if len(pop) < 2:
        return 0.0
    grid = kernels.Grid(pop.x, pop.y, extent, kernels.grid_cell_size(pop.radius, extent))
    layer = table.layer[pop.species.astype(np.int64)]
    return float(kernels.max_overlap(grid.sorted(pop.x), grid.sorted(pop.y),
                                     grid.sorted(pop.radius), grid.sorted(layer),
                                     grid.start, grid.cell, grid.ncx, grid.ncy))
