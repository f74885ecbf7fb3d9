"""A tiled build: the map cut into tiles (reefcli/simulate/tiling.py), each tile a workspace
of its own under WORK/tiles/, the package one payloaded layer per tile.

1. The client reads the inputs, computes the environment of the whole map and the capacity
   estimate, and sends each tile its crop.
2. The simulation runs tile by tile and step by step on the runner
   (reefcli/simulate/tiled.py).
3. Each tile's task writes its workspace (as `simulate --region` of the tile would: its own
   coordinates, ``origin_m`` its corner) and runs decode, bake and package on it, into
   PACKAGE/tiles/<tile>/.
4. The client writes the package's root layer (reefcli/package/tiled_root.py) and validates it.

The runner never changes a byte: the same tiling on one process (no --scheduler) or on any
cluster gives the same package.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from reefcli.errors import ReefError
from reefcli.formats.manifest import Workspace, now_iso
from reefcli.simulate.tiling import BLOCK_CELLS, MIN_TILE_M

TILES = "tiles"
AUTO_TILE_INDIVIDUALS = 2_000_000  # an estimated peak above this tiles the map by itself
TILE_INDIVIDUALS = 400_000  # what an automatic tile is sized to hold at its peak


def auto_tile_m(estimate, pixel_size: float) -> float | None:
    """The tile side the capacity estimate asks for (None: one piece will do)."""
    if estimate.peak <= AUTO_TILE_INDIVIDUALS:
        return None
    density = estimate.peak / max(estimate.wet_area_m2, 1.0)
    side = math.sqrt(TILE_INDIVIDUALS / density)
    block_m = BLOCK_CELLS * pixel_size
    return max(MIN_TILE_M, math.ceil(side / block_m) * block_m)


def tile_workspace(work: Path, name: str) -> Path:
    return Path(work) / TILES / name


class Prepared:
    """The whole map's inputs, read once on the client."""

    def __init__(self, sim_args):
        from reefcli.ecology.environment import MapFields, wave_field
        from reefcli.simulate.capacity import check_cells
        from reefcli.simulate.depth_input import read_depth
        from reefcli.simulate.initial import initial_rows
        from reefcli.site import resolve_site
        from reefcli.species.load import load_species_dir

        self.args = sim_args
        self.site, self.site_path = resolve_site(sim_args.site)
        self.loaded = load_species_dir(sim_args.species_dir)
        self.species = [s for _p, s in self.loaded]
        self.dm = read_depth(sim_args.depth, sim_args.channel, self.site.terrain.pixel_size_m,
                             sim_args.pixel_size, sim_args.region)
        check_cells(self.dm, sim_args.depth)
        depth, height = wave_field(self.dm.depth, self.dm.pixel_size, self.site)
        self.env = MapFields(depth, height, self.dm.pixel_size, self.site, self.species)
        self.start = sim_args.count if sim_args.initial is None else \
            initial_rows(sim_args.initial)
        self.start_source = "--count" if sim_args.initial is None else \
            f"--initial {sim_args.initial}"

    def estimate(self):
        from reefcli.simulate.capacity import estimate_population

        a = self.args
        return estimate_population(self.env, self.species, self.site, a.seed, a.steps,
                                   self.start, None)


def simulate_tiles(prep: Prepared, work: Path, tile_m: float, runner, report,
                   depth_record: dict) -> dict:
    """Steps 1-2 and the tiles' simulate workspaces; returns the main entry's tiles table."""
    from reefcli.simulate import phases, tiled
    from reefcli.simulate.species_table import SpeciesTable
    from reefcli.simulate.spread import block_counts
    from reefcli.simulate.tiling import Tiling

    a, env = prep.args, prep.env
    px = prep.dm.pixel_size
    tiling = Tiling.of_size(env.depth.shape, px, tile_m)
    table = SpeciesTable.from_species(prep.species)
    model = phases.Model(table, prep.site.simulation, a.seed, tiling)
    tiled.check_tiling(model)
    margin = math.ceil(model.strip_m / px) + 1
    fields = write_fields(work, env)
    weights = {t.name: float(np.count_nonzero(env.wet[t.rows, t.cols])) for t in tiling.tiles()}
    if hasattr(runner, "place"):
        runner.place(weights)
    envs, crops = {}, {}
    for t in tiling.tiles():
        rows, cols = _with_margin(t, margin, env.depth.shape)
        made = runner.submit(f"environment-{t.name}", tiled.in_tile, t.name, tile_environment,
                             fields, (rows, cols), t, px, prep.site, prep.species,
                             tile=t.name)
        envs[t.name] = runner.submit(f"tile-env-{t.name}", _pick, made, 0, tile=t.name)
        crops[t.name] = runner.submit(f"tile-channels-{t.name}", _pick, made, 1, tile=t.name)
    if a.initial is not None:
        from reefcli.simulate.initial import check_table, read_initial

        rows = read_initial(a.initial, table.ids)
        check_table(rows, table, env.wet, px, a.initial)
        start = {"table": rows}
    else:
        start = {"counts": block_counts(model, env.wet, a.count)}
    wet_m2 = float(np.count_nonzero(env.wet)) * px * px
    history = []
    t0 = time.perf_counter()
    with report.progress(a.steps, f"simulating {tiling.count} tiles") as advance:
        def on_step(stats):
            history.append(stats)
            advance(f"step {stats.step + 1}/{a.steps}: {stats.count:,} individuals")

        pops = tiled.run_tiled(model, envs, start, a.steps, runner, wet_m2, on_step,
                               weights)
    seconds = time.perf_counter() - t0
    ids = table.ids
    inputs = TileInputs(prep.loaded, prep.site, tuple(prep.dm.origin_m),
                        depth_record, a.steps, a.count, a.seed)
    written = []
    for t in tiling.tiles():
        written.append(runner.submit(
            f"write-{t.name}", tiled.in_tile, t.name, write_tile,
            tile_workspace(work, t.name), t, pops[t.name], crops[t.name], inputs, tile=t.name))
    tiles = dict(zip([t.name for t in tiling.tiles()], runner.gather(written), strict=True))
    from reefcli.simulate.run import history_figures

    return {"tile_m": tiling.tile_m, "tile_cells": tiling.tile_cells,
            "grid": list(tiling.grid), "tiles": tiles,
            "individuals": sum(v["individuals"] for v in tiles.values()),
            "history": history_figures(history, ids), "simulation_s": seconds,
            "wet_area_m2": wet_m2}


@dataclass(frozen=True)
class TileInputs:
    """What a tile's workspace records of the whole run (small: sent with each task)."""

    loaded: list  # (path, Species) of the species files
    site: object
    origin_m: tuple[float, float]  # the map's corner in the source map's frame
    depth: dict  # the depth map's file record
    steps: int
    count: int | None
    seed: int


def _with_margin(tile, margin: int, shape) -> tuple[slice, slice]:
    return (slice(max(tile.rows.start - margin, 0), min(tile.rows.stop + margin, shape[0])),
            slice(max(tile.cols.start - margin, 0), min(tile.cols.stop + margin, shape[1])))


def _pick(pair, k: int):
    return pair[k]


FIELDS = ("depth", "wave_height")


def write_fields(work: Path, fields) -> dict[str, str]:
    """The whole map's depth and wave height, as .npy files in the workspace's cache: each
    tile's task reads its crop from the shared folder, and a task rerun (a worker lost)
    reads it again."""
    from reefcli.io.atomic import atomic_path

    out = {}
    for name, a in zip(FIELDS, (fields.depth, fields.height), strict=True):
        path = Path(work) / "cache" / f"{name}.npy"
        path.parent.mkdir(parents=True, exist_ok=True)
        with atomic_path(path) as tmp, open(tmp, "wb") as fh:
            np.save(fh, a)
        out[name] = str(path.resolve())
    return out


def tile_environment(fields: dict, crop: tuple[slice, slice], tile, pixel_size: float, site,
                     species) -> tuple:
    """A tile's environment from its crop (with margin) of the depth and wave height: its
    TileEnv for the model, and its own cells' channels for its workspace."""
    from reefcli.ecology.environment import local_environment
    from reefcli.simulate import phases
    from reefcli.simulate.model import growth_stack

    depth, height = (np.ascontiguousarray(np.load(fields[n], mmap_mode="r")[crop])
                     for n in FIELDS)
    env = local_environment(depth, height, pixel_size, site, species)
    r0, c0 = crop[0].start, crop[1].start
    te = phases.TileEnv(growth_stack(env, species), env.wet, r0, c0, pixel_size)
    rs = slice(tile.rows.start - r0, tile.rows.stop - r0)
    cs = slice(tile.cols.start - c0, tile.cols.stop - c0)
    return te, {k: np.ascontiguousarray(v[rs, cs]) for k, v in env.channels().items()}


def write_tile(folder: Path, tile, pop, crop: dict, prep: TileInputs) -> dict:
    """A tile's simulate workspace, in the tile's own coordinates."""
    from reefcli.ecology.environment import Environment
    from reefcli.formats.lock import begin_workspace
    from reefcli.formats.root_layer import write_root_layer
    from reefcli.simulate.run import species_figures, write_outputs
    from reefcli.terrain.depth import seabed_z
    from reefcli.version import __version__

    x0, y0, x1, y1 = tile.box
    local = pop.select(slice(None))
    local.x = pop.x - x0
    local.y = pop.y - y0
    px = tile.pixel_size
    growth = {k.removeprefix("growth."): v for k, v in crop.items() if k.startswith("growth.")}
    env = Environment(depth=crop["depth"], pixel_size=px, wave_height=crop["wave_height"],
                      orbital_velocity=crop["orbital_velocity"],
                      shear_stress=crop["shear_stress"], light=crop["light"], growth=growth)
    ws = Workspace(folder)
    begin_workspace(ws.root)
    z = seabed_z(env.depth, px, local.x, local.y)
    outputs = write_outputs(ws, env, prep.loaded, prep.site, local, z)
    wet_m2 = float(np.count_nonzero(np.isfinite(env.depth))) * px * px
    ids = [s.id for _p, s in prep.loaded]
    origin = [prep.origin_m[0] + x0, prep.origin_m[1] + y0]
    entry = {"tool_version": __version__, "finished": now_iso(),
             "inputs": {"depth": prep.depth},
             "parameters": {"steps": prep.steps, "count": prep.count,
                            "pixel_size_m": px, "origin_m": origin, "tile": tile.name,
                            "region": [x0, y0, x1, y1], "species": ids,
                            "site": prep.site.model_dump(mode="json")},
             "seed": prep.seed, "outputs": outputs,
             "stats": {"individuals": len(local), "wet_area_m2": wet_m2,
                       "map_shape": list(env.depth.shape),
                       "per_species": species_figures(local, ids, z, max(wet_m2, 1e-9))}}
    ws.record("simulate", entry)
    write_root_layer(ws)
    finite = z[np.isfinite(z)] if len(z) else np.zeros(0)
    depth = env.depth[np.isfinite(env.depth)]
    return {"box": [x0, y0, x1, y1], "individuals": len(local),
            "z": [float(-depth.max()) if len(depth) else 0.0,
                  float(finite.max()) if len(finite) else 0.0]}


def build_tile(folder: Path, package: Path, build_args) -> dict:
    """Decode, bake and package one tile's workspace (one process: jobs 1)."""
    from dataclasses import replace

    from reefcli.builder import run as single
    from reefcli.report import Reporter

    args = replace(build_args, package=package, usdz=None, jobs=1, views=False)
    quiet = Reporter(quiet=True)
    out = {}
    for name in ("decode", "bake", "package"):
        t = time.perf_counter()
        step = single.STEPS[name](args, folder, quiet)
        out[name] = {"ran": step.ran, "seconds": time.perf_counter() - t}
    from reefcli.builder.keys import save_hashes

    save_hashes(Workspace(folder))
    return out


_PREPARED: dict[str, Prepared] = {}  # the inputs decide() read, for simulate to reuse
AUTO_CHECK_CELLS = 4 * 2**20  # a smaller map holds too few individuals to need tiles


def decide(args, sim_args, report) -> float | None:
    """The tile side for this build: --tile-size, else what the capacity estimate asks for
    (maps of more than AUTO_CHECK_CELLS cells), else None (one piece)."""
    if args.tile_size is not None:
        if args.usdz is not None:
            raise ReefError("--usdz: a tiled package is a folder of tile packages; give "
                            "--package DIR (or no --tile-size)")
        return float(args.tile_size)
    from reefcli.io.exr import declared_shape

    rows, cols = declared_shape(sim_args.depth)
    if rows * cols <= AUTO_CHECK_CELLS:
        return None
    prep = Prepared(sim_args)
    tile_m = auto_tile_m(prep.estimate(), prep.dm.pixel_size)
    if tile_m is not None:
        if args.usdz is not None:
            raise ReefError(f"--usdz: this map needs tiles of {tile_m:g} m (its estimate is "
                            f"over {AUTO_TILE_INDIVIDUALS:,} individuals), and a tiled package "
                            f"is a folder: give --package DIR")
        report.info(f"tiling the map in tiles of {tile_m:g} m: its estimate is over "
                    f"{AUTO_TILE_INDIVIDUALS:,} individuals")
        _PREPARED[str(Path(sim_args.out).resolve())] = prep
    return tile_m


def prepared(sim_args) -> Prepared:
    return _PREPARED.pop(str(Path(sim_args.out).resolve()), None) or Prepared(sim_args)
