"""The `reefcli bake` command: decoded prototypes -> parameter and albedo maps, the tip atlas,
every tip instance, draw batches, and the layer that binds materials and instances them."""

from __future__ import annotations

import os
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from reefcli.bake.args import BakeArgs
from reefcli.errors import ReefError
from reefcli.formats.bake_archives import OUTPUTS, read_archive, write_archive
from reefcli.formats.manifest import Workspace, file_record, now_iso
from reefcli.formats.root_layer import write_root_layer
from reefcli.formats.skin_maps import MAPS_DIR, map_paths
from reefcli.io.hashing import sha256_file, sha256_json
from reefcli.report import Reporter, Result
from reefcli.species.sections import BAKE_SECTIONS, section_fingerprint
from reefcli.version import __version__


# -- worker side: one species' maps and tip meshes ----------------------------------------------
def _bake_species(task: tuple) -> dict:
    from reefcli.bake.skin import bake_skin, write_skin
    from reefcli.bake.tips import build_tip_meshes

    species, source, kinds, seed, param, albedo = task
    t = time.perf_counter()
    maps = bake_skin(species, seed, source)
    write_skin(maps, Path(param), Path(albedo))
    meshes = build_tip_meshes(species, list(kinds), seed) if kinds else {}
    return {"sid": species.id, "uv_repeat": tuple(float(v) for v in maps.uv_repeat),
            # as the half-float map stores it, so a kept species reads back the same reach
            "displacement_max_m": float(np.abs(maps.height.astype(np.float16)).max()),
            "resolution": int(maps.height.shape[0]), "meshes": meshes,
            "seconds": time.perf_counter() - t}


def _kept_species(ws: Workspace, sid: str, kinds: list[str], atlas: dict | None) -> dict:
    """What an earlier bake left for a species that is not re-baked: its maps' uvRepeat and
    reach, and its tip meshes cut back out of the old atlas."""
    from reefcli.bake.skin import read_skin
    from reefcli.bake.tips.mesh import TipMesh

    maps = read_skin(ws.path(map_paths(sid)[0]))
    names = [str(n) for n in atlas["tip_types"]] if atlas is not None else []
    meshes = {}
    for kind in kinds:
        t = names.index(f"{sid}:{kind}")
        lods = []
        for first, count, base in atlas["ranges"][t].tolist():
            tris = atlas["indices"][first:first + count].astype(np.int64).reshape(-1, 3)
            verts = atlas["vertices"][base:base + int(tris.max()) + 1]
            lods.append(TipMesh(verts[:, 0:3].copy(), verts[:, 3:6].copy(),
                                verts[:, 6:8].copy(), tris.astype(np.int32)))
        meshes[kind] = lods
    return {"sid": sid, "uv_repeat": tuple(float(v) for v in maps.uv_repeat),
            "displacement_max_m": float(np.abs(maps.height).max()),
            "resolution": int(maps.height.shape[0]), "meshes": meshes, "seconds": 0.0}


def fingerprint(species, kinds: list[str], seed: int) -> str:
    """Everything a species' maps and tip meshes depend on."""
    return sha256_json({"sections": section_fingerprint(species, BAKE_SECTIONS),
                        "kinds": list(kinds), "seed": seed, "version": __version__})


def _can_keep(ws: Workspace, previous: dict | None, sid: str, record: dict, seed: int,
              kinds: list[str], atlas: dict | None, print_: str | None) -> bool:
    """Whether the last bake's files of a species can stand for a new bake of it: they are
    the files that bake wrote (their hashes), and it had the same inputs (the fingerprint
    ``print_``, or the same species file and seed when no fingerprint is asked for)."""
    if previous is None or previous.get("seed") != seed or atlas is None:
        return False
    if print_ is not None:
        if previous.get("fingerprints", {}).get(sid) != print_:
            return False
    elif previous["inputs"]["species"].get(sid, {}).get("sha256") != record["sha256"]:
        return False
    written = previous.get("written", {}).get("maps", {}).get(sid)
    for kind, rel in zip(("param", "albedo"), map_paths(sid), strict=True):
        path = ws.path(rel)
        if not path.is_file() or (written and written[kind] != sha256_file(path)):
            return False
    names = {str(n) for n in atlas["tip_types"]}
    return all(f"{sid}:{k}" in names for k in kinds)


def _old_atlas(ws: Workspace, previous: dict | None) -> dict | None:
    """The last bake's tip atlas, when it is the file that bake wrote."""
    path = ws.path(OUTPUTS["tips"])
    if previous is None or not path.is_file():
        return None
    written = previous.get("written", {}).get("tips")
    if written is not None and written != sha256_file(path):
        return None
    return read_archive(path)


# -- the command ------------------------------------------------------------------------------
def run(args: BakeArgs, report: Reporter) -> Result:
    from reefcli.bake.instances import build_instances
    from reefcli.formats import decoded as store
    from reefcli.formats.batches import build_batches
    from reefcli.formats.population import read_population

    t0 = time.perf_counter()
    started = now_iso()
    ws = Workspace(args.work)
    decode_entry = ws.require("decode")
    sim_entry = ws.require("simulate")
    seed = int(sim_entry["seed"])
    decode_path = ws.path(decode_entry["outputs"]["decoded"])
    data, tip_kinds = store.read(decode_path)
    decode_species = sorted(data)
    wanted = args.species or decode_species
    unknown = sorted(set(wanted) - set(decode_species))
    if unknown:
        raise ReefError(f"--species: {', '.join(unknown)} not in this workspace (it has "
                        f"{', '.join(decode_species)})")

    # Every species' skin and tips sections are checked before anything is written.
    species_dir = ws.path("inputs", "species")
    loaded = _load_species(species_dir, decode_species)
    kinds = {sid: [tip_kinds[k] for k in np.unique(data[sid]["tip_kind"]).tolist()]
             for sid in decode_species}
    _validate({sid: (ws.species_source(sid), sp) for sid, (_p, sp) in loaded.items()},
              kinds)

    population = ws.path(sim_entry["outputs"]["population_npz"])
    pop, species_ids, z = read_population(population)
    records = {sid: file_record(path, ws.root) for sid, (path, _sp) in loaded.items()}
    prints = {sid: fingerprint(loaded[sid][1], kinds[sid], seed) for sid in decode_species}
    previous = ws.last_entry("bake") if args.reuse else ws.manifest().get(
        "stages", {}).get("bake")
    old_atlas = _old_atlas(ws, previous)
    keep = [sid for sid in decode_species
            if ((args.reuse and sid in wanted) or (args.species and sid not in wanted))
            and _can_keep(ws, previous, sid, records[sid], seed, kinds[sid], old_atlas,
                          prints[sid] if args.reuse and sid in wanted else None)]
    bake = [sid for sid in decode_species if sid not in keep]
    if args.species and set(bake) != set(wanted):
        report.info(f"no earlier bake to keep for {', '.join(sorted(set(bake) - set(wanted)))}"
                    f"; baking them too")

    # Maps and tip meshes, one species per worker process.
    t = time.perf_counter()
    tasks = [(loaded[sid][1], str(loaded[sid][0]), tuple(kinds[sid]), seed,
              *(str(ws.path(p)) for p in map_paths(sid))) for sid in bake]
    ws.path(MAPS_DIR).mkdir(parents=True, exist_ok=True)
    from reefcli.io.workers import die_with_parent, worker_count

    jobs = worker_count(args.jobs, report)
    results = {sid: _kept_species(ws, sid, kinds[sid], old_atlas) for sid in keep}
    with report.progress(len(tasks), "baking maps") as advance:
        if jobs == 1 or len(tasks) <= 1:
            outputs = map(_bake_species, tasks)
            for out in outputs:
                results[out["sid"]] = out
                advance(f"baked {out['sid']}")
        else:
            with ProcessPoolExecutor(max_workers=min(jobs, len(tasks)),
                                     initializer=die_with_parent) as ex:
                for out in ex.map(_bake_species, tasks):
                    results[out["sid"]] = out
                    advance(f"baked {out['sid']}")
    maps_s = time.perf_counter() - t

    from reefcli.bake.tips import pack_atlas

    t = time.perf_counter()
    meshes = {f"{sid}:{kind}": lods for sid in decode_species
              for kind, lods in results[sid]["meshes"].items()}
    atlas = pack_atlas(meshes)
    write_archive(ws.path(OUTPUTS["tips"]), atlas)
    atlas_s = time.perf_counter() - t

    t = time.perf_counter()
    margins = {sid: results[sid]["displacement_max_m"] for sid in decode_species}
    batches = build_batches(pop, species_ids, z, data, decode_species, margins)
    batches_s = time.perf_counter() - t
    t = time.perf_counter()
    tip_types = [str(n) for n in atlas["tip_types"]]
    instances = build_instances(pop, species_ids, z, data, decode_species, tip_kinds,
                                tip_types, batches, seed)
    instances_s = time.perf_counter() - t
    t = time.perf_counter()
    write_archive(ws.path(OUTPUTS["instances"]), instances)
    write_archive(ws.path(OUTPUTS["batches"]), batches)

    from reefcli.bake.usd_layer import write_bake_layer

    layer_dir = ws.layer_path("bake").parent
    maps = {sid: (os.path.relpath(ws.path(map_paths(sid)[1]), layer_dir),
                  os.path.relpath(ws.path(map_paths(sid)[0]), layer_dir),
                  results[sid]["uv_repeat"]) for sid in decode_species}
    spans = species_spans(batches, decode_species)
    species = [loaded[sid][1] for sid in decode_species]
    write_bake_layer(ws.layer_path("bake"), species,
                     {sid: len(data[sid]["point_offsets"]) - 1 for sid in decode_species},
                     maps, atlas, instances,
                     {sid: spans[sid] for sid in decode_species if kinds[sid]})
    write_s = time.perf_counter() - t

    outputs = {**OUTPUTS, "maps": {sid: dict(zip(("param", "albedo"), map_paths(sid),
                                                  strict=True)) for sid in decode_species}}
    plot_s = 0.0
    if args.plot:
        t = time.perf_counter()
        outputs["plots"] = _plots(ws, decode_species, meshes, loaded)
        plot_s = time.perf_counter() - t

    stats = _stats(ws, decode_species, results, atlas, instances, batches, spans, keep, jobs)
    timings = {"maps_s": maps_s, "atlas_s": atlas_s, "batches_s": batches_s,
               "instances_s": instances_s, "write_s": write_s, "plot_s": plot_s,
               "total_s": time.perf_counter() - t0}
    entry = {"tool_version": __version__, "started": started, "finished": now_iso(),
             "inputs": {"decode": file_record(decode_path, ws.root),
                        "population": file_record(population, ws.root), "species": records},
             "parameters": {"species": sorted(bake), "kept": sorted(keep), "jobs": jobs,
                            "max_batch_members": 256},
             "fingerprints": prints,
             "written": {"tips": sha256_file(ws.path(OUTPUTS["tips"])),
                         "maps": {sid: {kind: sha256_file(ws.path(rel)) for kind, rel in
                                        zip(("param", "albedo"), map_paths(sid), strict=True)}
                                  for sid in decode_species}},
             "seed": seed, "outputs": outputs, "stats": stats, "timings": timings}
    ws.record("bake", entry)
    write_root_layer(ws)
    return Result({"workspace": str(ws.root), "baked": sorted(bake), "kept": sorted(keep),
                   "instances": stats["instances"], "batches": stats["batches"],
                   "atlas_triangles": stats["atlas_triangles"],
                   "map_bytes": stats["map_bytes"], "outputs": outputs, "timings": timings},
                  summary)


def summary(data: dict) -> str:
    kept = f", kept {len(data['kept'])}" if data["kept"] else ""
    return (f"baked {len(data['baked'])} species{kept} into {data['workspace']}: "
            f"{data['instances']:,} tip instances, {data['batches']:,} batches, "
            f"{data['atlas_triangles']:,} atlas triangles, {data['map_bytes']:,} bytes of maps")


def species_spans(batches: dict, decode_species: list[str]) -> dict[str, slice]:
    """Each species' slice of the instance arrays (batches are grouped by species)."""
    spans, toff = {}, batches["tip_offsets"]
    for d, sid in enumerate(decode_species):
        mine = np.flatnonzero(batches["species"] == d)
        spans[sid] = slice(int(toff[mine[0]]), int(toff[mine[-1] + 1])) if len(mine) else \
            slice(0, 0)
    return spans


def _load_species(folder: Path, needed: list[str]) -> dict:
    from reefcli.species.load import load_species_dir

    loaded = {sp.id: (path, sp) for path, sp in load_species_dir(folder)}
    missing = [sid for sid in needed if sid not in loaded]
    if missing:
        raise ReefError(f"{folder}: no species file for {', '.join(missing)} (decode.npz has "
                        f"it); re-run simulate and decode")
    return loaded


def _validate(loaded: dict, kinds: dict[str, list[str]]) -> None:
    from reefcli.bake.skin.schema import skin_section
    from reefcli.bake.tips.schema import require_kinds, validate_tips

    for sid, (path, sp) in loaded.items():
        skin_section(sp, path)
        params = validate_tips(sp, path)
        require_kinds(sp, params, kinds.get(sid, []), path)


def _plots(ws: Workspace, decode_species: list[str], meshes: dict, loaded: dict) -> list[str]:
    from reefcli.bake.plot import maps_sheet
    from reefcli.bake.tips import plot_tips

    sheet = ws.path("plots", "bake_maps.png")
    maps_sheet(sheet, [(sid, *(ws.path(p) for p in map_paths(sid))) for sid in decode_species])
    plots = [ws.rel(sheet)]
    if meshes:  # a reef without tip anchors has no tips to show
        tips = ws.path("plots", "bake_tips.png")
        plot_tips(meshes, tips, {name: loaded[name.split(":", 1)[0]][1].material.rgb
                                 for name in meshes})
        plots.append(ws.rel(tips))
    return plots


def _stats(ws, decode_species, results, atlas, instances, batches, spans, keep, jobs) -> dict:
    map_bytes = sum(ws.path(p).stat().st_size for sid in decode_species for p in map_paths(sid))
    sizes = np.diff(batches["member_offsets"])
    extent = (batches["bbox_max"] - batches["bbox_min"]).astype(np.float64)
    per_species = {}
    for d, sid in enumerate(decode_species):
        r = results[sid]
        per_species[sid] = {"resolution": r["resolution"], "uv_repeat": list(r["uv_repeat"]),
                            "displacement_max_m": r["displacement_max_m"],
                            "tip_types": len(r["meshes"]),
                            "instances": spans[sid].stop - spans[sid].start,
                            "batches": int(np.sum(batches["species"] == d)),
                            "kept": sid in keep, "bake_s": r["seconds"]}
    # Every tip instance at its finest level (LOD 0), as a full-detail export would hold it.
    lod0 = atlas["ranges"][:, 0, 1] // 3 if len(atlas["ranges"]) else np.zeros(0, np.int64)
    tip_triangles = int(lod0[instances["type"].astype(np.int64)].sum()) if len(lod0) else 0
    return {"map_bytes": map_bytes, "atlas_triangles": len(atlas["indices"]) // 3,
            "tip_triangles_lod0": tip_triangles,
            "atlas_vertices": len(atlas["vertices"]), "tip_types": len(atlas["tip_types"]),
            "instances": len(instances["scale"]), "batches": len(sizes),
            "batch_members_mean": float(sizes.mean()) if len(sizes) else 0.0,
            "batch_members_max": int(sizes.max()) if len(sizes) else 0,
            "batch_extent_mean_m": float(extent[:, :2].max(1).mean()) if len(sizes) else 0.0,
            "bytes": {k: ws.path(v).stat().st_size for k, v in OUTPUTS.items()},
            "jobs": jobs, "per_species": per_species}
