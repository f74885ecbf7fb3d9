"""The simulation as tasks, tile by tile and step by step, on any runner.

Per step, each tile runs phase A on its own individuals and the strips its neighbours sent,
then phase B on its survivors and the pieces of its neighbours' phase A
(reefcli/simulate/phases.py); the pieces are cut where their data lives, so only strips and
larvae travel. A runner decides where a task runs: ``Serial`` calls it at once, the Dask
runner (reefcli/builder/cluster.py) sends it to a cluster. Every task is a pure function of
its inputs, so the result never depends on the runner, the number of workers, or a worker
lost and its tasks rerun.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from reefcli.errors import ReefError
from reefcli.formats.population import Population
from reefcli.simulate import phases, spread
from reefcli.simulate.model import StepStats, step_stats, tally
from reefcli.simulate.tiling import CUTOFF_M, Tile


class Serial:
    """Runs every task here, at once, in submission order."""

    workers = 1

    def submit(self, key: str, fn, *args, tile: str | None = None):
        return fn(*args)

    def gather(self, handles: list) -> list:
        return list(handles)


def in_tile(name: str, fn, *args):
    """``fn(*args)``, its errors naming the tile."""
    try:
        return fn(*args)
    except ReefError as e:
        raise ReefError(f"tile {name}: {e}") from None


def check_tiling(model: phases.Model) -> None:
    need = 2 * CUTOFF_M + model.strip_m
    if model.tiling.count > 1 and model.tiling.tile_m < need:
        raise ReefError(f"--tile-size {model.tiling.tile_m:g}: these species need tiles of at "
                        f"least {need:g} m (twice the farthest larval trip, {CUTOFF_M:g} m, "
                        f"and strips of {model.strip_m:.3g} m for the largest colonies)")


def _spread_piece(model, drawn: Population, target: Tile) -> Population:
    """The hosts and guests of a tile's spread that ``target`` needs to place its guests."""
    t = model.table
    sp = drawn.species.astype(np.int64)
    wanted = t.is_host[sp] | ((t.host[sp] >= 0) & model.tiling.near_tile(
        target, drawn.x, drawn.y, model.guest_margin_m))
    return drawn.select(wanted)


def _cut(piece, model, data, targets: list[Tile]) -> dict:
    """``piece(model, data, target)`` for every target, by name."""
    return {t.name: piece(model, data, t) for t in targets}


def _phase_a(model, tile, env, own, strips: list[dict], step):
    return phases.phase_a(model, tile, env, own, phases.join([s[tile.name] for s in strips]),
                          step)


def _phase_b(model, tile, env, a, pieces: list[dict], step):
    return phases.phase_b(model, tile, env, a, [p[tile.name] for p in pieces], step)


def _step_figures(model, a: phases.PhaseA, b) -> dict:
    pop, births = b
    counts, area = tally(pop, len(model.table.ids))
    return {"counts": counts, "area": area, "births": births, "deaths": a.deaths,
            "pairs": a.pairs}


def _first(pair):
    return pair[0]


def run_tiled(model: phases.Model, envs: dict, start: dict, steps: int, runner,
              wet_m2: float, on_step: Callable[[StepStats], None] | None = None,
              weights: dict[str, float] | None = None) -> dict:
    """Populations per tile name after ``steps`` (runner handles; gather them).

    ``envs``: tile name -> TileEnv (or a runner handle to one); ``start``: either
    {"counts": individuals per block} for the random spread or {"table": rows} for a
    hand-placed one; ``weights``: tile name -> its expected work (wet cells), to spread the
    tiles evenly over a cluster's workers."""
    check_tiling(model)
    tiles = model.tiling.tiles()
    if hasattr(runner, "place"):
        runner.place(weights or {t.name: 1.0 for t in tiles})
    around = {t.name: model.tiling.neighbours(t) for t in tiles}

    def sub(tile, key, fn, *args):  # a task on ``tile``'s data, run where it lives
        return runner.submit(key, fn, *args, tile=tile)

    own = {}
    if "table" in start:
        for t in tiles:
            own[t.name] = sub(t.name, f"placed-{t.name}", in_tile, t.name, spread.placed,
                              model, t, envs[t.name], start["table"])
    else:
        drawn = {t.name: sub(t.name, f"spread-{t.name}", in_tile, t.name, spread.spread,
                             model, t, envs[t.name], start["counts"]) for t in tiles}
        for t in tiles:
            pieces = [sub(n.name, f"spread-piece-{n.name}-{t.name}", _spread_piece, model,
                          drawn[n.name], t) for n in around[t.name]]
            own[t.name] = sub(t.name, f"settle-{t.name}", in_tile, t.name,
                              spread.settle_guests, model, t, envs[t.name],
                              [drawn[t.name], *pieces])
        del drawn
    pending = None
    for step in range(steps):
        # One task cuts a tile's pieces for all its neighbours; each neighbour reads the
        # (small) dict and takes its own: fewer tasks per step than a task per piece.
        strips = {t.name: sub(t.name, f"strips-{step}-{t.name}", _cut, phases.b_piece, model,
                              own[t.name], around[t.name]) for t in tiles}
        a = {t.name: sub(t.name, f"a-{step}-{t.name}", in_tile, t.name, _phase_a, model, t,
                         envs[t.name], own[t.name],
                         [strips[n.name] for n in around[t.name]], step)
             for t in tiles}
        pieces = {t.name: sub(t.name, f"pieces-{step}-{t.name}", _cut, phases.a_piece, model,
                              a[t.name], around[t.name]) for t in tiles}
        b = {t.name: sub(t.name, f"b-{step}-{t.name}", in_tile, t.name, _phase_b, model, t,
                         envs[t.name], a[t.name], [pieces[n.name] for n in around[t.name]],
                         step)
             for t in tiles}
        figures = [sub(t.name, f"figures-{step}-{t.name}", _step_figures, model, a[t.name],
                       b[t.name]) for t in tiles]
        own = {t.name: sub(t.name, f"own-{step}-{t.name}", _first, b[t.name]) for t in tiles}
        del strips, a, pieces, b
        if pending is not None:  # the previous step's figures, while this one runs
            _report(*pending, runner, wet_m2, on_step)
        pending = (step, figures)
    if pending is not None:
        _report(*pending, runner, wet_m2, on_step)
    return own


def _report(step, figures, runner, wet_m2, on_step) -> None:
    got = runner.gather(figures)
    stats = step_stats(step, [(f["counts"], f["area"]) for f in got],
                       sum(f["births"] for f in got), [f["deaths"] for f in got],
                       sum(f["pairs"] for f in got), wet_m2)
    if on_step is not None:
        on_step(stats)


def whole_population(parts: list[Population]) -> Population:
    """The tiles' populations as one, sorted by id (the untiled run's order)."""
    return phases.join(parts).sorted_by_id()
