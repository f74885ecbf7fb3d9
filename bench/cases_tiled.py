"""Tiled builds on Dask: a reef of about 1 km^2 at natural density, simulated with 1 and 2
workers of one thread each, one tile's decode, bake and package, and from those figures an
extrapolation to a whole reef of 100 million individuals."""

from __future__ import annotations

import math
import resource
import tempfile
import time
from pathlib import Path

from measure import peak_rss_mb
from reefs import SEED
from registry import case

TILE_M = 256.0
WHOLE_REEF = 100_000_000
WORKERS = (16, 64, 256)


def _worker_peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _build(depth: Path, out: Path, workers: int, count: int, steps: int, until: str) -> dict:
    import distributed

    from reefcli.builder.cluster import WORKER_ENV
    from reefcli.builder.progress import BuildReporter
    from reefcli.builder.run import BuildArgs, run

    with distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                  dashboard_address=None, env=dict(WORKER_ENV),
                                  silence_logs=40) as cluster, \
            distributed.Client(cluster) as client:
        args = BuildArgs(out=out, depth=depth, site="fringing", count=count, steps=steps,
                         tile_size=TILE_M, scheduler=cluster.scheduler_address, views=False,
                         until=until)
        t = time.perf_counter()
        data = run(args, BuildReporter(quiet=True)).data
        seconds = time.perf_counter() - t
        peaks = client.run(_worker_peak_mb)
    return {"seconds": seconds, "stages": {k: v["seconds"] for k, v in data["stages"].items()},
            "worker_peak_mb": max(peaks.values()), "individuals": sum(
                data["individuals"].values())}


@case
def tiled_1km2(quick: bool) -> dict:
    """A 4096 x 4096 map at 0.25 m (quick: 2048, 20 steps), 16 tiles of 256 m: the tiled
    simulation with 1 and 2 workers, then one tile's decode, bake and package."""
    import numpy as np

    from reefcli.builder.run import BuildArgs
    from reefcli.builder.tiled import build_tile, tile_workspace
    from reefcli.formats.manifest import Workspace
    from reefcli.io.exr import write_exr
    from reefcli.terrain import generate

    size, steps = (2048, 20) if quick else (4096, 100)
    count = 128_000 * (size // 1024) ** 2  # the bundled reef's initial density
    root = Path(tempfile.mkdtemp(prefix="reefcli-bench-tiled-"))
    depth = root / "depth.exr"
    write_exr(depth, {"depth": np.nan_to_num(generate("fringing", size, 0.25, SEED), nan=0.0)},
              {"reef:pixelSize": 0.25})
    runs = {}
    for w in (1, 2):
        runs[w] = _build(depth, root / f"reef{w}", w, count, steps, "simulate")
    sim1, sim2 = runs[1]["stages"]["simulate"], runs[2]["stages"]["simulate"]
    ws = Workspace(root / "reef2")
    entry = ws.manifest()["stages"]["simulate"]
    tiles = entry["tiled"]["tiles"]
    counts = [h["count"] for h in entry["tiled"]["history"]]
    # the client's serial part of the simulate stage: reading the map and its wave field
    # (per cell), and the pilot estimate (its windows are capped at PILOT_MAX_M2: constant)
    from reefcli.builder.run import _simulate_args
    from reefcli.builder.tiled import Prepared

    sim_args = _simulate_args(BuildArgs(out=root / "reef2", depth=depth, site="fringing",
                                        count=count, steps=steps), root / "reef2")
    Prepared(sim_args).estimate()  # imports and compiled kernels loaded: not per cell
    t = time.perf_counter()
    prep = Prepared(sim_args)
    fields_s = time.perf_counter() - t
    t = time.perf_counter()
    prep.estimate()
    pilot_s = time.perf_counter() - t
    client_s = fields_s + pilot_s
    cells = prep.env.depth.size
    # the tile with the most individuals: the slowest of the per-tile tasks
    name = max(tiles, key=lambda n: tiles[n]["individuals"])
    t = time.perf_counter()
    stages = build_tile(tile_workspace(root / "reef2", name), root / "package" / name,
                        BuildArgs(out=root / "reef2", depth=depth, views=False))
    tile_s = time.perf_counter() - t
    individuals = runs[2]["individuals"]
    table = _extrapolate(sim1 - client_s, sim2 - client_s, steps, counts, fields_s / cells,
                         pilot_s, tile_s / tiles[name]["individuals"],
                         runs[2]["worker_peak_mb"], individuals / (cells * 0.25 * 0.25))
    return {"map": f"{size}x{size} at 0.25 m", "steps": steps, "tiles": len(tiles),
            "individuals": individuals,
            "simulate_1_worker_s": sim1, "simulate_2_workers_s": sim2,
            "scaling_efficiency": sim1 / (2 * sim2),
            "worker_peak_mb": {1: runs[1]["worker_peak_mb"], 2: runs[2]["worker_peak_mb"]},
            "client_setup_s": {w: runs[w]["seconds"] - runs[w]["stages"]["simulate"]
                               for w in runs},
            "client_serial_s": client_s, "client_fields_s": fields_s,
            "client_pilot_s": pilot_s,
            "scaling_efficiency_workers_only": (sim1 - client_s) / (2 * (sim2 - client_s)),
            "one_tile_build_s": tile_s, "one_tile_stages_s": {
                k: v["seconds"] for k, v in stages.items()},
            "one_tile_individuals": tiles[name]["individuals"],
            "client_peak_mb": peak_rss_mb(), "whole_reef": table}


def _extrapolate(work1, work2, steps, counts, client_per_cell, pilot_s,
                 build_per_individual, worker_mb, density) -> dict:
    """Time and memory per worker of a whole reef, from this run's measured costs.

    Assumes: the simulation's work per individual-step is this run's (one worker), the
    population grows over the steps as here, scaled to WHOLE_REEF at the end, and is spread
    over as many 256 m tiles as this density gives; each step costs the workers' share plus
    this run's per-step overhead (what two workers took beyond half of one); the per-tile
    stages cost this run's largest tile per individual, spread evenly over the workers
    (tiles are many more than workers); the client's serial part grows with the cells
    (reading the map, its wave field), plus the pilot estimate, which does not (its windows
    are capped); a worker holds one 256 m tile as here."""
    individual_steps = sum(counts)
    per_individual_step = work1 / individual_steps
    overhead = max(0.0, (work2 - work1 / 2) / steps)
    whole_steps = individual_steps / counts[-1] * WHOLE_REEF * (100 / steps)
    cells = WHOLE_REEF / density / (0.25 * 0.25)
    out = {"assumed": {"per_individual_step_s": per_individual_step,
                       "per_step_overhead_s": overhead,
                       "build_per_individual_s": build_per_individual,
                       "client_per_cell_s": client_per_cell, "pilot_s": pilot_s,
                       "cells": cells,
                       "tiles": math.ceil(cells / (TILE_M / 0.25) ** 2)}}
    for w in WORKERS:
        sim = per_individual_step * whole_steps / w + 100 * overhead
        build = build_per_individual * WHOLE_REEF / w
        client = client_per_cell * cells + pilot_s
        out[w] = {"simulate_s": sim, "tiles_s": build, "client_s": client,
                  "total_s": sim + build + client, "worker_memory_mb": worker_mb}
    return out
