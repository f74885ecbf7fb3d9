"""The stages of a tiled build (reefcli/builder/tiled.py), as the build loop runs them:
simulate (every tile, step by step), tiles (each tile's decode, bake and package) and the
package's root. One runner serves them all; ``close_runner`` ends it with the build."""

from __future__ import annotations

import contextlib
import math
import shutil
from pathlib import Path

from reefcli.builder import tiled
from reefcli.formats.manifest import Workspace, now_iso

_OPEN: dict[str, object] = {}  # the build's runner and the context that closes it


def runner_for(args):
    if "runner" not in _OPEN:
        from reefcli.builder.cluster import open_runner

        stack = contextlib.ExitStack()
        _OPEN["runner"] = stack.enter_context(open_runner(args.scheduler))
        _OPEN["stack"] = stack
    return _OPEN["runner"]


def close_runner() -> None:
    stack = _OPEN.pop("stack", None)
    _OPEN.pop("runner", None)
    if stack is not None:
        stack.close()


def _key(args, sim_args) -> str:
    from reefcli.io.hashing import sha256_json
    from reefcli.simulate.args import fingerprint

    return sha256_json({"simulate": fingerprint(sim_args), "tile_m": float(args.tile_size)})


def _tiles(ws: Workspace) -> dict:
    entry = ws.manifest().get("stages", {}).get("simulate") or {}
    return (entry.get("tiled") or {}).get("tiles") or {}


def simulate(args, work: Path, report):
    from reefcli.builder.run import _simulate_args, _Step, _unchanged
    from reefcli.formats.lock import begin_workspace
    from reefcli.formats.root_layer import write_root_layer
    from reefcli.simulate.capacity import check_capacity, check_start

    ws = Workspace(work)
    sim_args = _simulate_args(args, work)
    key = _key(args, sim_args)
    step = _Step("simulate")
    known = _tiles(ws) if ws.exists() else {}
    outputs = [tiled.tile_workspace(work, n) / "population.npz" for n in known]
    if known and _unchanged(ws, "simulate", key, args.force, *outputs):
        return step
    prep = tiled.prepared(sim_args)
    share = min(1.0, (args.tile_size / prep.dm.pixel_size) ** 2 / max(prep.dm.depth.size, 1))
    check_start(math.ceil(prep.start * share), prep.start_source, sim_args.max_individuals,
                prep.dm, args.tile_size)
    estimate = prep.estimate()
    check_capacity(_per_tile(estimate, prep, args.tile_size), sim_args.max_individuals,
                   prep.dm, args.tile_size)
    begin_workspace(work)
    started = now_iso()
    from reefcli.formats.manifest import file_record

    depth_record = file_record(sim_args.depth)
    info = tiled.simulate_tiles(prep, work, args.tile_size, runner_for(args), report,
                                depth_record)
    _remove_stale(Path(work) / tiled.TILES, set(info["tiles"]))
    for path, sp in prep.loaded:
        ws.copy_input(path, "species", f"{sp.id}.yaml")
    from reefcli.version import __version__

    ws.record("simulate", {
        "tool_version": __version__, "started": started, "finished": now_iso(),
        "inputs": {"depth": depth_record,
                   "species": {sp.id: file_record(p) for p, sp in prep.loaded}},
        "parameters": {"steps": sim_args.steps, "count": sim_args.count,
                       "pixel_size_m": prep.dm.pixel_size, "origin_m": list(prep.dm.origin_m),
                       "species": [s.id for s in prep.species], "tile_m": info["tile_m"],
                       "site": prep.site.model_dump(mode="json")},
        "estimate": estimate.as_dict(), "seed": sim_args.seed, "tiled": info,
        "outputs": {"tiles": [f"{tiled.TILES}/{n}/population.npz" for n in info["tiles"]]},
        "stats": {"individuals": info["individuals"], "wet_area_m2": info["wet_area_m2"],
                  "history": info["history"], "tiles": len(info["tiles"]),
                  "map_shape": list(prep.env.depth.shape)},
        "timings": {"simulation_s": info["simulation_s"]}, "build_key": key})
    write_root_layer(ws)
    step.ran = True
    return step


def _per_tile(estimate, prep, tile_m: float):
    """The estimate of one tile's share (what one worker holds), for the capacity guard."""
    from dataclasses import replace

    from reefcli.simulate.capacity import memory_bytes

    px = prep.dm.pixel_size
    share = min(1.0, (tile_m / px) ** 2 / max(prep.env.depth.size, 1))
    peak = round(estimate.peak * share)
    return replace(estimate, peak=peak, final=round(estimate.final * share),
                   memory_bytes=memory_bytes(int((tile_m / px) ** 2), peak))


def _remove_stale(folder: Path, keep: set[str]) -> None:
    """Tiles of an earlier tiling that this one does not have."""
    if folder.is_dir():
        for p in sorted(folder.iterdir()):
            if p.is_dir() and p.name not in keep:
                shutil.rmtree(p)


def _package_dir(args, work: Path) -> Path:
    from reefcli.builder.run import _target

    return _target(args, work)


def tiles(args, work: Path, report):
    from reefcli.builder.run import _Step

    ws = Workspace(work)
    names = sorted(_tiles(ws))
    package = _package_dir(args, work)
    _clear_untiled(package)
    (package / "tiles").mkdir(parents=True, exist_ok=True)
    runner = runner_for(args)
    from reefcli.package.tiled_root import tile_package
    from reefcli.simulate.tiled import in_tile

    handles = [runner.submit(f"tile-{n}", in_tile, n, tiled.build_tile,
                             tiled.tile_workspace(work, n), tile_package(package, n), args)
               for n in names]
    done = {}
    with report.progress(len(names), f"decode, bake and package {len(names)} tiles") as adv:
        for n, h in zip(names, handles, strict=True):
            done[n] = runner.gather([h])[0]
            adv(f"tile {n}")
    ran = any(s["ran"] for d in done.values() for s in d.values())
    ws.record("tiles", {"finished": now_iso(), "tiles": done,
                        "outputs": {n: f"{tiled.TILES}/{n}/decode.npz" for n in names}})
    return _Step("tiles", ran=ran)


def _clear_untiled(package: Path) -> None:
    """An untiled package of an earlier build where the tiled one goes: ours, so replaced."""
    if package.is_dir() and not (package / "tiles").is_dir() and any(package.iterdir()):
        from reefcli.package.build import _check_out

        _check_out(package)  # refuses a folder that is not a reefcli package
        shutil.rmtree(package)


def package(args, work: Path, report):
    from reefcli.builder.run import _Step, _unchanged, validated
    from reefcli.io.hashing import sha256_json
    from reefcli.package import layout
    from reefcli.package.tiled_root import write_tiled_root

    ws = Workspace(work)
    found = _tiles(ws)
    target = _package_dir(args, work)
    entry = ws.manifest()["stages"]["simulate"]
    info = {"tiles": len(found), "tile_m": entry["tiled"]["tile_m"],
            "individuals": entry["tiled"]["individuals"]}
    key = sha256_json({"tiles": found, "info": info, "packages": {
        n: Workspace(tiled.tile_workspace(work, n)).manifest().get("stages", {})
        .get("package", {}).get("build_key") for n in sorted(found)}})
    if _unchanged(ws, "package", key, args.force, target / layout.ROOT_LAYER):
        return _Step("package")
    _remove_stale(target / "tiles", set(found))
    write_tiled_root(target, found, info)
    ws.record("package", {"finished": now_iso(), "outputs": {"package": str(target)},
                          "build_key": key, "stats": info, "validation": validated(target)})
    return _Step("package", ran=True)
