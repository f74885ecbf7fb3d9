"""The `reefcli decode` command: the population's species -> prototype base meshes."""

from __future__ import annotations

import os
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from reefcli.data import data_dir
from reefcli.decode import pool
from reefcli.decode.args import DecodeArgs
from reefcli.errors import ReefError
from reefcli.formats import decoded as store
from reefcli.formats.manifest import Workspace, file_record, now_iso
from reefcli.formats.root_layer import write_root_layer
from reefcli.io.hashing import sha256_bytes, sha256_json
from reefcli.report import Reporter, Result
from reefcli.species.sections import DECODE_SECTIONS, section_fingerprint
from reefcli.version import __version__


# -- worker side: each process loads the grammars and shapes once -------------------------------
@dataclass
class _Worker:
    """What a decoding process holds: the shapes of the species and grammar folders ``key``
    and the seed. A forked worker inherits the parent's, so it loads nothing again."""

    key: tuple[str, str] | None = None
    shapes: dict = field(default_factory=dict)
    seed: int = 0

    def load(self, species_dir: str, grammars_dir: str, shapes: dict | None = None) -> None:
        """The shapes of these folders: ``shapes`` when given (just loaded), else loaded
        here unless this process holds them already."""
        if shapes is not None or self.key != (species_dir, grammars_dir):
            self.shapes = shapes if shapes is not None else load_shapes(Path(species_dir),
                                                                        Path(grammars_dir))
            self.key = (species_dir, grammars_dir)


_WORKER = _Worker()


def _init_worker(species_dir: str, grammars_dir: str, seed: int, slot=None) -> None:
    if slot is not None:
        from reefcli.io.workers import die_with_parent

        die_with_parent()
    if slot is not None and hasattr(os, "sched_setaffinity"):
        # manifold3d runs its booleans on TBB threads; one core per worker process keeps
        # the workers from fighting over the same cores.
        with slot.get_lock():
            mine = slot.value
            slot.value += 1
        cores = sorted(os.sched_getaffinity(0))
        os.sched_setaffinity(0, {cores[mine % len(cores)]})
    _WORKER.load(species_dir, grammars_dir)
    _WORKER.seed = seed


def _decode_batch(batch):
    from reefcli.decode.build import decode_one

    sid, individuals = batch
    return sid, [decode_one(_WORKER.shapes[sid], ind, _WORKER.seed) for ind in individuals]


def decode_individuals(species_dir: str, grammars_dir: str, seed: int, sid: str,
                       individuals: list[dict]) -> tuple[str, list]:
    """``individuals`` (individual_of's) of ``sid``, each decoded from its own seed, with
    this process's shapes of the folders (loaded on its first call): what the preview's
    workers run for the meshes near its camera (reefcli/preview/near.py)."""
    _WORKER.load(species_dir, grammars_dir)
    _WORKER.seed = seed
    return _decode_batch((sid, individuals))


def individual_of(pop, i: int) -> dict:
    """What decode_one reads of population index ``i``."""
    return {"id": int(pop.id[i]), "radius": float(pop.radius[i]),
            "vigor": float(pop.vigor[i]), "age": int(pop.age[i])}


def load_shapes(species_dir: Path, grammars_dir: Path, ws: Workspace | None = None) -> dict:
    """Every species' shape; with the workspace, messages name the files the user edits."""
    from reefcli.decode.shape import load_grammars, resolve_shape
    from reefcli.species.load import load_species_dir

    grammars = load_grammars(grammars_dir)
    if not grammars:
        raise ReefError(f"{grammars_dir}: no .grammar files")
    return {sp.id: resolve_shape(sp, ws.species_source(sp.id) if ws else path, grammars)
            for path, sp in load_species_dir(species_dir)}


# -- the command ------------------------------------------------------------------------------
def run(args: DecodeArgs, report: Reporter) -> Result:
    from reefcli.formats.population import read_population

    t0 = time.perf_counter()
    started = now_iso()
    ws = Workspace(args.work)
    sim_entry = ws.require("simulate")
    species_dir = ws.path("inputs", "species")
    grammars_dir = args.grammars or data_dir("grammars")
    shapes = load_shapes(species_dir, grammars_dir, ws)  # validates every file up front
    _WORKER.load(str(species_dir), str(grammars_dir), shapes)
    pop, species_ids, z = read_population(ws.path(sim_entry["outputs"]["population_npz"]))
    wanted = args.species or species_ids
    unknown = sorted(set(wanted) - set(species_ids))
    if unknown:
        raise ReefError(f"--species: {', '.join(unknown)} not in this workspace (it has "
                        f"{', '.join(species_ids)})")
    variants = None if args.unique else args.variants
    seed = int(sim_entry["seed"])
    population = file_record(ws.path(sim_entry["outputs"]["population_npz"]), ws.root)
    members = {sid: np.flatnonzero(pop.species == k) for k, sid in enumerate(species_ids)}
    missing = sorted(set(species_ids) - set(shapes))
    if missing:
        raise ReefError(f"{species_dir}: no species file for {', '.join(missing)} (population."
                        f"npz has it); re-run `reefcli simulate`")
    near = near_views(ws, args.unique_within_m)
    own = {sid: near_mask(pop, members[sid], near, args.unique_within_m) for sid in species_ids}
    fingerprints = {sid: fingerprint(shapes[sid], pop, members[sid], variants, seed, own[sid])
                    for sid in species_ids}
    old, old_kinds, keep = _previous_decode(ws, args, wanted, population, fingerprints)

    plans, batches, counts = {}, [], {}
    for sid in species_ids:
        if sid not in wanted or sid in keep:
            continue
        sel = members[sid]
        plan = pool.plan(pop.radius[sel], pop.id[sel], variants, own[sid])
        plans[sid] = (sel, plan)
        reps = [individual_of(pop, sel[r]) for r in plan.representatives]
        counts[sid] = len(reps)
        step = 32
        batches += [(sid, reps[i:i + step]) for i in range(0, len(reps), step)]

    from reefcli.io.workers import worker_count

    jobs = worker_count(args.jobs, report)
    results: dict[str, list] = {sid: [] for sid in plans}
    t = time.perf_counter()
    total = sum(counts.values())
    with report.progress(len(batches), "decoding") as advance:
        if jobs == 1 or len(batches) <= 1:
            _init_worker(str(species_dir), str(grammars_dir), seed)
            outputs = map(_decode_batch, batches)
            for sid, decoded in outputs:
                results[sid].extend(decoded)
                advance(f"decoding {sid}")
        else:
            import multiprocessing

            # Compile (or load from numba's cache) every kernel once here, decoding the first
            # individual of each species, so the forked workers inherit them: on a fresh
            # checkout each worker compiling the same kernels took most of a minute.
            _init_worker(str(species_dir), str(grammars_dir), seed)
            for sid, individuals in {b[0]: b[1][:1] for b in reversed(batches)}.items():
                _decode_batch((sid, individuals))
            slot = multiprocessing.Value("i", 0)
            with ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context(
                                         "fork"), initializer=_init_worker,
                                     initargs=(str(species_dir), str(grammars_dir), seed,
                                               slot)) as ex:
                for sid, decoded in ex.map(_decode_batch, batches):
                    results[sid].extend(decoded)
                    advance(f"decoding {sid}")
    decode_s = time.perf_counter() - t

    # Kept and new species together, in population order, tip kinds numbered by first
    # appearance in that order: the same file a decode of every species writes.
    data, tip_kinds = {}, []
    for sid in species_ids:
        if sid in keep:
            data[sid] = store.renumber_tip_kinds(old[sid], old_kinds, tip_kinds)
        elif sid in plans:
            sel, plan = plans[sid]
            arrays = store.pack_species(results[sid], tip_kinds)
            arrays.update(representative_id=pop.id[sel][plan.representatives],
                          individual_id=pop.id[sel], variant=plan.variant, scale=plan.scale)
            data[sid] = arrays

    t = time.perf_counter()
    store.write(ws.path("decode.npz"), data, tip_kinds)
    species = [shapes[sid].species for sid in species_ids if sid in shapes]
    positions = {sid: np.stack([pop.x[pop.species == k], pop.y[pop.species == k],
                                z[pop.species == k]], axis=1)
                 for k, sid in enumerate(species_ids)}
    from reefcli.decode.usd_layer import write_decode_layer

    write_decode_layer(ws.layer_path("decode"), species, data, tip_kinds, positions)
    write_s = time.perf_counter() - t
    outputs = {"layer": "layers/decode.usdc", "decoded": "decode.npz"}
    if args.sheet:
        from reefcli.decode.sheet import contact_sheet

        sheet = ws.path("plots", "species_sheet.png")
        contact_sheet(sheet, [shapes[sid] for sid in species_ids if sid in shapes], seed)
        outputs["sheet"] = ws.rel(sheet)

    per_species = {}
    for sid, arrays in data.items():
        tri = np.diff(arrays["triangle_offsets"])
        per_species[sid] = {"variants": len(tri), "individuals": len(arrays["variant"]),
                            # every individual's base mesh (its variant's triangles)
                            "base_triangles": int(tri[arrays["variant"]].sum()),
                            "triangles_min": int(tri.min()) if len(tri) else 0,
                            "triangles_median": float(np.median(tri)) if len(tri) else 0,
                            "triangles_max": int(tri.max()) if len(tri) else 0,
                            "control_chains": len(arrays["chain_variant"]),
                            "tip_anchors": len(arrays["tip_scale"])}
    stats = {"meshes": total, "meshes_per_s": total / decode_s if decode_s > 0 else None,
             "near_views": int(sum(int(m.sum()) for m in own.values())),
             "base_triangles": sum(v["base_triangles"] for v in per_species.values()),
             "jobs": jobs, "per_species": per_species}
    timings = {"decode_s": decode_s, "write_s": write_s, "total_s": time.perf_counter() - t0}
    grammar_files = sorted(Path(grammars_dir).glob("*.grammar"))
    entry = {"tool_version": __version__, "started": started, "finished": now_iso(),
             "inputs": {"population": population,
                        "species": {p.stem: file_record(p, ws.root)
                                    for p in sorted(species_dir.glob("*.yaml"))},
                        "grammars": {p.stem: file_record(p) for p in grammar_files}},
             "parameters": {"species": sorted(plans), "kept": sorted(keep),
                            "variants": variants, "unique": args.unique,
                            "unique_within_m": args.unique_within_m,
                            "views": [list(p) for p in near.tolist()]},
             "fingerprints": {sid: fingerprints[sid] for sid in data},
             "written": {"decoded": file_record(ws.path("decode.npz"), ws.root)["sha256"]},
             "seed": seed, "outputs": outputs, "stats": stats, "timings": timings}
    ws.record("decode", entry)
    write_root_layer(ws)
    return Result({"workspace": str(ws.root), "meshes": total,
                   "meshes_per_s": stats["meshes_per_s"],
                   "species": {sid: v["variants"] for sid, v in per_species.items()},
                   "decoded": sorted(plans), "kept": sorted(keep),
                   "outputs": outputs, "timings": timings}, summary)


def near_views(ws: Workspace, within_m: float) -> np.ndarray:
    """(V, 2) x, y of the named views in WORK/views.json (none without the file, or with
    ``within_m`` 0)."""
    from reefcli.formats.views import read_views

    views = read_views(ws.root) if within_m > 0 else {}
    return np.array([v["position"][:2] for v in views.values()], np.float64).reshape(-1, 2)


def near_mask(pop, sel: np.ndarray, near: np.ndarray, within_m: float) -> np.ndarray:
    """Per individual of ``sel``: whether it stands within ``within_m`` of a view."""
    if not len(near) or not len(sel):
        return np.zeros(len(sel), bool)
    d2 = (pop.x[sel, None] - near[None, :, 0]) ** 2 + (pop.y[sel, None] - near[None, :, 1]) ** 2
    return (d2 < within_m * within_m).any(axis=1)


def fingerprint(shape, pop, sel: np.ndarray, variants: int | None, seed: int,
                own: np.ndarray | None = None) -> str:
    """Everything a species' prototypes depend on: its individuals (ids, radii, vigor, age),
    its shape section, the text of its grammar, the variant count, the seed and which
    individuals decode on their own (near a view)."""
    import hashlib

    digest = hashlib.sha256()
    for name in ("id", "radius", "vigor", "age"):
        digest.update(np.ascontiguousarray(getattr(pop, name)[sel]).tobytes())
    if own is not None and own.any():
        digest.update(np.ascontiguousarray(pop.id[sel][own]).tobytes())
    return sha256_json({"members": digest.hexdigest(),
                        "shape": section_fingerprint(shape.species, DECODE_SECTIONS),
                        "grammar": sha256_bytes(shape.grammar.program.source.encode()),
                        "variants": variants, "seed": seed, "version": __version__})


def _previous_decode(ws: Workspace, args: DecodeArgs, wanted, population: dict,
                     fingerprints: dict) -> tuple[dict, list[str], set[str]]:
    """The last decode's arrays and which species to keep from it: with ``reuse``, those
    whose fingerprint is unchanged; with ``species``, the others, when it decoded this
    same population."""
    current = ws.manifest().get("stages", {}).get("decode")
    previous = current or ws.last_entry("decode")
    path = ws.path("decode.npz")
    if previous is None or not path.is_file():
        return {}, [], set()
    written = previous.get("written", {}).get("decoded")
    if written is not None and written != file_record(path, ws.root)["sha256"]:
        return {}, [], set()  # the file is not the one that entry describes
    old, old_kinds = store.read(path)
    keep = set()
    for sid in old:
        same_inputs = previous.get("fingerprints", {}).get(sid) == fingerprints.get(sid)
        if args.reuse and same_inputs:
            keep.add(sid)
        elif args.species and sid not in wanted and sid in fingerprints and \
                current is not None and \
                current["inputs"]["population"]["sha256"] == population["sha256"]:
            keep.add(sid)
    return old, old_kinds, keep


def summary(data: dict) -> str:
    rate = data.get("meshes_per_s") or 0
    lines = [f"decoded {data['meshes']:,} base meshes ({rate:,.0f}/s) into "
             f"{data['workspace']}"]
    lines += [f"  {sid}: {n} variants" for sid, n in sorted(data["species"].items())]
    return "\n".join(lines)
