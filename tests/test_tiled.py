"""Tiled builds: the tiled simulation against the untiled one, and builds on a Dask
LocalCluster of 2 workers against the same tiling in one process (docs/cluster.md)."""

from __future__ import annotations

import hashlib
import logging
import math
import os
import shutil
import signal
import threading
import time

import numpy as np
import pytest

from reefcli.ecology.environment import compute_environment
from reefcli.simulate import phases, tiled
from reefcli.simulate.model import Simulation, growth_stack
from reefcli.simulate.spread import block_counts
from reefcli.simulate.tiling import Tiling
from reefcli.site import resolve_site
from reefcli.terrain import generate
from tests.conftest import tiled_build as _build

FIELDS = ("id", "species", "x", "y", "radius", "age", "growth", "vigor", "yaw")


def _tiled_run(env, species, site, seed, count, steps, tile_m):
    tiling = Tiling.of_size(env.depth.shape, env.pixel_size, tile_m)
    sim = Simulation(env, species, site, seed)
    model = phases.Model(sim.table, site.simulation, seed, tiling)
    margin = math.ceil(model.strip_m / env.pixel_size) + 1
    stack = growth_stack(env, species)
    envs = {t.name: phases.TileEnv.crop(stack, env.wet, t, margin) for t in tiling.tiles()}
    history = []
    own = tiled.run_tiled(model, envs, {"counts": block_counts(model, env.wet, count)}, steps,
                          tiled.Serial(), sim.wet_area_ha * 1e4, history.append)
    return tiling, own, history


def test_tiled_simulation_equals_untiled(bundled_species):
    """The rule (docs/model.md#tiles): the same individuals with the same bytes, and the
    same step figures, whatever the tiling."""
    site, _ = resolve_site("fringing")
    env = compute_environment(generate("fringing", 256, 2.0, 11), 2.0, site, bundled_species)
    whole = Simulation(env, bundled_species, site, seed=5)
    whole.seed_random(6000)
    whole.run(30)
    tiling, own, history = _tiled_run(env, bundled_species, site, 5, 6000, 30, 256.0)
    assert tiling.grid == (2, 2)
    parts = list(own.values())
    assert all(len(p) > 1000 for p in parts)  # every tile holds part of the reef
    pop = tiled.whole_population(parts)
    for f in FIELDS:
        assert np.array_equal(getattr(pop, f), getattr(whole.population, f)), f
    # individuals near the borders exist (nothing is lost at a seam) and guests crossed them
    near = np.abs(pop.x - 256.0) < 2.0
    assert near.sum() > 50
    for mine, theirs in zip(history, whole.history, strict=True):
        assert (mine.count, mine.births, mine.deaths, mine.pairs) == \
            (theirs.count, theirs.births, theirs.deaths, theirs.pairs)
        assert np.array_equal(mine.counts, theirs.counts)
        np.testing.assert_allclose(mine.cover, theirs.cover, rtol=1e-12)


def test_tile_size_below_the_minimum_is_refused(bundled_species):
    from reefcli.errors import ReefError

    with pytest.raises(ReefError, match=r"--tile-size 100: tiles must be at least 256 m"):
        Tiling.of_size((512, 512), 1.0, 100.0)


# -- builds -------------------------------------------------------------------------------
def _digest(folder) -> dict[str, str]:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("distributed")
    from reefcli.builder.cluster import WORKER_ENV

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, env=dict(WORKER_ENV),
                                  silence_logs=logging.ERROR) as c, distributed.Client(c) as client:
        yield c, client


def test_cluster_build_matches_one_process(tiled_inputs, serial_build, cluster, tmp_path):
    c, _client = cluster
    out = tmp_path / "reef"
    result = _build(tiled_inputs, out, "--scheduler", c.scheduler_address)
    assert result.exit_code == 0, result.output
    mine, theirs = _digest(out / "package"), _digest(serial_build / "package")
    assert len(mine) > 20 and "tiles/t000_001/reef.usda" in mine
    assert mine == theirs


def test_killed_worker_still_gives_the_same_bytes(tiled_inputs, serial_build, cluster,
                                                   tmp_path):
    """A worker killed while it runs a tile's decode: the nanny restarts it, Dask reruns its
    tasks, and the package is byte for byte the one-process package."""
    c, client = cluster
    killed = []

    def kill_when_a_tile_runs():
        deadline = time.time() + 300
        while time.time() < deadline and not killed:
            for addr, keys in client.processing().items():
                if any("-tile-t" in str(k) for k in keys):
                    pid = client.run(os.getpid, workers=[addr])[addr]
                    time.sleep(1.0)  # well inside the task
                    os.kill(pid, signal.SIGKILL)
                    killed.append(pid)
                    return
            time.sleep(0.2)

    killer = threading.Thread(target=kill_when_a_tile_runs, daemon=True)
    killer.start()
    out = tmp_path / "reef"
    result = _build(tiled_inputs, out, "--scheduler", c.scheduler_address)
    killer.join(timeout=5)
    assert result.exit_code == 0, result.output
    assert killed, "no tile task was seen running"
    assert _digest(out / "package") == _digest(serial_build / "package")


def test_package_opens_unloaded_and_loads_one_tile(serial_build):
    from pxr import Usd, UsdGeom

    root = serial_build / "package" / "reef.usda"
    t = time.perf_counter()
    stage = Usd.Stage.Open(str(root), Usd.Stage.LoadNone)
    opened = time.perf_counter() - t
    assert opened < 1.0
    tiles = list(stage.GetPrimAtPath("/Reef/Tiles").GetAllChildren())  # unloaded too
    assert [p.GetName() for p in tiles] == ["t000_000", "t000_001"]
    assert not any(p.IsA(UsdGeom.PointInstancer) for p in stage.Traverse())
    hint = UsdGeom.ModelAPI(tiles[1]).GetExtentsHintAttr().Get()
    assert tuple(hint[1])[:2] == (256.0, 256.0)
    stage.Load(tiles[1].GetPath())
    counts = {}
    for p in stage.Traverse():
        if p.IsA(UsdGeom.PointInstancer):
            tile = p.GetPath().pathString.split("/")[3]
            counts[tile] = counts.get(tile, 0) + len(UsdGeom.PointInstancer(p)
                                                     .GetProtoIndicesAttr().Get())
    from reefcli.formats.population import read_population

    want = len(read_population(serial_build / "tiles" / "t000_001" / "population.npz").pop)
    assert counts == {"t000_001": want} and want == tiles[1].GetCustomDataByKey(
        "reefcli:individuals")


def test_a_failing_tile_is_named(tiled_inputs, serial_build, tmp_path):
    out = tmp_path / "reef"
    shutil.copytree(serial_build, out)
    (out / "tiles" / "t000_001" / "decode.npz").unlink()
    broken = out / "tiles" / "t000_001" / "inputs" / "species" / "porites_lobata.yaml"
    broken.write_text("id: porites_lobata\nphylum: [\n", encoding="utf-8")
    result = _build(tiled_inputs, out)
    assert result.exit_code == 2
    assert "tile t000_001: " in result.output and "porites_lobata.yaml" in result.output


def test_nothing_changed_reruns_nothing(tiled_inputs, serial_build):
    """Last in this file: it builds the shared serial build again, in place."""
    import json

    before = _digest(serial_build / "package")
    result = _build(tiled_inputs, serial_build, "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["nothing_changed"], data["stages"]
    assert _digest(serial_build / "package") == before


def test_commands_name_a_tiled_workspace(serial_build):
    from typer.testing import CliRunner

    from reefcli.cli.app import app

    result = CliRunner().invoke(app, ["decode", str(serial_build)])
    assert result.exit_code == 2
    assert "a tiled workspace, whose tiles are workspaces of their own" in result.output
