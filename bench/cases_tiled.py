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
    # the tile with the most individuals: the slowest of the per-tile tasks
    name = max(tiles, key=lambda n: tiles[n]["individuals"])
    t = time.perf_counter()
    build_tile(tile_workspace(root / "reef2", name), root / "package" / name,
               BuildArgs(out=root / "reef2", depth=depth, views=False))
    tile_s = time.perf_counter() - t
    individuals = runs[2]["individuals"]
    per_tile = individuals / len(tiles)
    sim_tile_step = sim1 / (len(tiles) * steps)  # one worker: every tile-step in turn
    sync = max(0.0, (sim2 - sim1 / 2) / steps)  # per step, on top of perfect halving
    table = {}
    whole_tiles = math.ceil(WHOLE_REEF / per_tile)
    for workers in WORKERS:
        rounds = math.ceil(whole_tiles / workers)
        sim_s = 100 * (rounds * sim_tile_step + sync)
        build_s = rounds * tile_s  # the largest tile's time for every tile: an upper bound
        table[workers] = {"tiles": whole_tiles, "simulate_s": sim_s, "tiles_s": build_s,
                          "total_s": sim_s + build_s,
                          "worker_memory_mb": max(runs[2]["worker_peak_mb"], 0.0)}
    return {"map": f"{size}x{size} at 0.25 m", "steps": steps, "tiles": len(tiles),
            "individuals": individuals,
            "simulate_1_worker_s": sim1, "simulate_2_workers_s": sim2,
            "scaling_efficiency": sim1 / (2 * sim2),
            "worker_peak_mb": {1: runs[1]["worker_peak_mb"], 2: runs[2]["worker_peak_mb"]},
            "client_setup_s": {w: runs[w]["seconds"] - runs[w]["stages"]["simulate"]
                               for w in runs},
            "one_tile_build_s": tile_s, "one_tile_individuals": tiles[name]["individuals"],
            "client_peak_mb": peak_rss_mb(), "whole_reef": table}
