"""Meshes of their own near the preview's camera. Decode gives the individuals near the named
views their own meshes (`decode --unique-within`); everywhere else an individual shares its
variant with the others of its size group. Wherever the camera comes to rest, the preview
decodes, in two worker processes, the individuals within the same distance that share a mesh,
each from its own seed (the mesh `decode --unique` gives it), and swaps them in: no two
individuals near the eye share a mesh.

The reef on screen becomes a copy of the workspace's with those variants appended to their
species' arrays (reefcli/formats/decoded.py), the individuals pointed at them at scale 1, and
the batches and tip instances made again as bake makes them. The workspace's files are not
touched. A representative keeps its variant: its mesh is its own already.

    near = NearEye()                                    # or NearEye(within_m=5.0)
    near.update(session.reef, camera.position, moving)  # starts a decode when at rest
    patched = near.take(session.reef, geometry_cache)   # a ReefData, or None
"""

from __future__ import annotations

import math
import multiprocessing
import os
import threading
from dataclasses import replace
from pathlib import Path

import numpy as np

MOVE_M = 3.0  # the camera at rest this far from the last decode's centre decodes again
MAX_AT_ONCE = 1500  # individuals per decode, the nearest first
WORKERS = 2  # decoding processes (fewer on a machine with fewer cores)
CHUNK = 16  # individuals a worker decodes at a time


def sharing_near(reef, eye, within_m: float) -> dict[str, np.ndarray]:
    """Per species: population indices of the individuals within ``within_m`` (horizontal)
    of ``eye`` whose variant another individual shares and who are not its representative,
    nearest first."""
    pop = reef.pop
    d2 = (pop.x - eye[0]) ** 2 + (pop.y - eye[1]) ** 2
    near = np.flatnonzero(d2 < within_m * within_m)
    near = near[np.argsort(d2[near], kind="stable")]
    out = {}
    for k, sid in enumerate(reef.species_ids):
        arrays = reef.decoded.get(sid)
        mine = near[pop.species[near] == k]
        if arrays is None or not len(mine):
            continue
        members = reef.species_members(sid)
        variant = np.asarray(arrays["variant"])[np.searchsorted(members, mine)]
        counts = np.bincount(arrays["variant"], minlength=int(variant.max()) + 1)
        is_rep = np.asarray(arrays["representative_id"])[variant] == pop.id[mine]
        shared = mine[(counts[variant] > 1) & ~is_rep]
        if len(shared):
            out[sid] = shared
    return out


def requests(reef, chosen: dict[str, np.ndarray]) -> list[tuple[str, list[dict]]]:
    """What the workers decode: per species, its individuals as decode passes them."""
    from reefcli.decode.run import individual_of

    return [(sid, [individual_of(reef.pop, i) for i in idx]) for sid, idx in chosen.items()]


def chunks(wanted: list[tuple[str, list[dict]]], size: int = CHUNK) -> list[tuple]:
    """The requests cut into pieces of ``size`` individuals, in order, for the workers."""
    return [(sid, individuals[i:i + size]) for sid, individuals in wanted
            for i in range(0, len(individuals), size)]


def pack(done: list[tuple[str, list]], tip_kinds: list[str]) -> dict[str, dict]:
    """The decoded pieces, in their order, packed per species as decode.npz holds them."""
    from reefcli.formats.decoded import pack_species

    by_species: dict[str, list] = {}
    for sid, decoded in done:
        by_species.setdefault(sid, []).extend(decoded)
    kinds = list(tip_kinds)
    return {sid: pack_species(decoded, kinds) for sid, decoded in by_species.items()}


def with_own_meshes(reef, chosen: dict[str, np.ndarray], packed: dict[str, dict]):
    """A copy of ``reef`` in which the individuals ``chosen`` (population indices per
    species, in the order they were decoded) draw the variants ``packed`` (one each),
    appended to their species' arrays, with the batches and tip instances made again."""
    from reefcli.bake.instances import build_instances
    from reefcli.formats.batches import build_batches

    decoded = dict(reef.decoded)
    for sid, idx in chosen.items():
        decoded[sid] = append_variants(reef.decoded[sid], packed[sid],
                                       np.searchsorted(reef.species_members(sid), idx))
    baked = reef.baked
    species = sorted(decoded)
    batches = build_batches(reef.pop, reef.species_ids, reef.z, decoded, species,
                            _margins(reef, species))
    tip_types = [str(n) for n in reef.atlas["tip_types"]]
    instances = build_instances(reef.pop, reef.species_ids, reef.z, decoded, species,
                                list(baked.tip_kinds), tip_types, batches, reef.seed)
    baked = replace(baked, decoded=decoded, batches=batches, instances=instances)
    return replace(reef, decoded=decoded, batches=batches, instances=instances, baked=baked)


def append_variants(arrays: dict, new: dict, members: np.ndarray) -> dict:
    """A species' arrays with the variants of ``new`` appended and its individuals at
    ``members`` (positions in the species' order) drawing them, one each, at scale 1."""
    k = len(arrays["triangle_offsets"]) - 1
    out = dict(arrays)
    for name in ("points", "normals", "triangles", "uv", "chain_points", "chain_kind",
                 "tip_position", "tip_direction", "tip_scale", "tip_kind"):
        out[name] = np.concatenate([arrays[name], new[name].astype(arrays[name].dtype)])
    for what in ("point", "triangle", "chain", "tip"):
        old, add = arrays[f"{what}_offsets"], new[f"{what}_offsets"]
        out[f"{what}_offsets"] = np.concatenate([old, old[-1] + add[1:]]).astype(old.dtype)
    out["chain_variant"] = np.concatenate([arrays["chain_variant"],
                                           new["chain_variant"] + k]).astype(
        arrays["chain_variant"].dtype)
    individual_id = np.asarray(arrays["individual_id"])
    out["representative_id"] = np.concatenate([arrays["representative_id"],
                                               individual_id[members]])
    variant = np.array(arrays["variant"], copy=True)
    variant[members] = k + np.arange(len(members))
    scale = np.array(arrays["scale"], copy=True)
    scale[members] = 1.0
    out["variant"], out["scale"] = variant, scale
    return out


def _margins(reef, species: list[str]) -> dict[str, float]:
    """Per species, the largest displacement of its skin (as bake recorded it)."""
    entry = reef.baked.ws.manifest().get("stages", {}).get("bake") or {}
    recorded = (entry.get("stats") or {}).get("per_species") or {}
    return {sid: float(recorded.get(sid, {}).get("displacement_max_m",
                                                 reef.skins[sid].height_max
                                                 if sid in reef.skins else 0.0))
            for sid in species}


class NearEye:
    """The preview's own-mesh decode: one at a time, started when the camera rests MOVE_M
    or more from where the last one was, for up to MAX_AT_ONCE individuals. Each reef (the
    workspace's, or a tile's) decodes with the species files and grammars its own decode
    read, within ``within_m`` (None: the distance its decode used)."""

    def __init__(self, within_m: float | None = None):
        self.override = within_m
        self.within_m = within_m  # of the reef last looked at, for the HUD
        self.centres: dict[int, tuple[float, float]] = {}  # id(reef) -> its last centre
        self.pending: tuple | None = None  # (reef it was for, chosen, async result)
        self.decoded = 0  # own meshes made in this session
        self.error: str | None = None
        self._pool = None
        self._patch: _Patch | None = None
        self._settings: dict[str, tuple[float, str, str]] = {}

    @property
    def busy(self) -> bool:
        return self.pending is not None

    def settings(self, reef) -> tuple[float, str, str]:
        """(within_m, species folder, grammar folder) for the workspace ``reef`` came from:
        its decode's distance and the files that decode read."""
        if reef.baked is None or reef.source is None:  # a reef put together in code
            return 0.0, "", ""
        key = str(reef.source)
        if key not in self._settings:
            from reefcli.data import data_dir
            from reefcli.decode.args import UNIQUE_WITHIN_M

            ws = reef.baked.ws
            decode = ws.manifest().get("stages", {}).get("decode") or {}
            recorded = (decode.get("parameters") or {}).get("unique_within_m")
            within = (self.override if self.override is not None else
                      recorded if recorded is not None else UNIQUE_WITHIN_M)
            grammars = [Path(r["path"]) for r in
                        ((decode.get("inputs") or {}).get("grammars") or {}).values()]
            folder = grammars[0].parent if grammars else data_dir("grammars")
            self._settings[key] = (float(within), str(ws.path("inputs", "species")),
                                   str(folder))
        return self._settings[key]

    def update(self, reef, eye, moving: bool) -> bool:
        """Start a decode when the camera (``eye`` in the reef's frame) rests MOVE_M or more
        from the reef's last centre and individuals near it share a mesh; True when one
        was started."""
        if moving or self.pending is not None or reef is None:
            return False
        within, species_dir, grammars_dir = self.settings(reef)
        self.within_m = within
        centre = self.centres.get(id(reef))
        if within <= 0 or (centre is not None and math.dist(centre, eye[:2]) < MOVE_M):
            return False
        self.centres[id(reef)] = (float(eye[0]), float(eye[1]))
        chosen = _nearest(reef, sharing_near(reef, eye, within), eye, MAX_AT_ONCE)
        if not chosen:
            return False
        if self._pool is None:
            workers = max(1, min(WORKERS, os.cpu_count() or 1))
            self._pool = multiprocessing.get_context("spawn").Pool(workers)
        from reefcli.decode.run import decode_individuals

        job = self._pool.starmap_async(
            decode_individuals, [(species_dir, grammars_dir, int(reef.seed), sid, part)
                           for sid, part in chunks(requests(reef, chosen))])
        self.pending = (reef, chosen, job)
        return True

    def take(self, reef, geometry_cache: dict | None = None):
        """The reef with the finished decode's meshes swapped in, once a thread has made it
        and the changed species' geometry (into ``geometry_cache``, the renderer's): None
        until then, or when the reef on screen changed meanwhile (a rebuild). A failed
        decode is kept in ``error`` for the HUD."""
        if self.pending is None:
            return None
        for_reef, chosen, job = self.pending
        if for_reef is not reef:  # replaced (a rebuild), or another tile: look again later
            self.pending = None
            self.centres.pop(id(for_reef), None)
            return None
        if self._patch is None:
            if not job.ready():
                return None
            try:
                done = job.get()
            except Exception as exc:  # a grammar error, or a bug in the worker
                self.pending, self.error = None, f"near-eye decode failed: {exc}"
                return None
            self._patch = _Patch(reef, chosen, done, geometry_cache)
        if self._patch.is_alive():
            return None
        patched, self._patch, self.pending = self._patch.reef, None, None
        self.decoded += sum(len(v) for v in chosen.values())
        centre = self.centres.pop(id(reef), None)
        if centre is not None:
            self.centres[id(patched)] = centre
        return patched

    def close(self) -> None:
        if self._pool is not None:
            self._pool.terminate()
            self._pool.join()
            self._pool = None


class _Patch(threading.Thread):
    """with_own_meshes, and the changed species' geometry put into the renderer's cache, off
    the window's thread (the GL uploads stay on it)."""

    def __init__(self, reef, chosen, done, cache):
        super().__init__(name="reefcli-near-eye", daemon=True)
        self.args = (reef, chosen, done, cache)
        self.reef = None
        self.start()

    def run(self) -> None:
        from reefcli.render.species_draw import cached_geometry

        reef, chosen, done, cache = self.args
        patched = with_own_meshes(reef, chosen, pack(done, list(reef.baked.tip_kinds)))
        if cache is not None:
            for sid in chosen:
                members = patched.species_batches(patched.species.index(sid))
                cached_geometry(patched, sid, members, cache)
        self.reef = patched


def _nearest(reef, chosen: dict[str, np.ndarray], eye, most: int) -> dict[str, np.ndarray]:
    """The ``most`` nearest of ``chosen``, kept per species in their order."""
    if sum(len(v) for v in chosen.values()) <= most:
        return chosen
    pop = reef.pop
    every = np.concatenate(list(chosen.values()))
    d2 = (pop.x[every] - eye[0]) ** 2 + (pop.y[every] - eye[1]) ** 2
    keep = set(every[np.argsort(d2, kind="stable")[:most]].tolist())
    out = {sid: np.array([i for i in idx.tolist() if i in keep], np.int64)
           for sid, idx in chosen.items()}
    return {sid: idx for sid, idx in out.items() if len(idx)}
