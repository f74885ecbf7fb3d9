"""The build's keys: one hash per stage of everything that stage's outputs depend on. A build
reruns a stage when its key differs from the one recorded beside the stage's manifest entry;
decode and bake then keep each species whose own fingerprint is unchanged (their
``reuse``). Keys hash parsed values and file contents, never times or paths of temporary
files, so an incremental build and a clean one agree.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from reefcli.formats.manifest import Workspace
from reefcli.io.hashing import sha256_file, sha256_json
from reefcli.species.sections import BAKE_SECTIONS, DECODE_SECTIONS, section_fingerprint
from reefcli.version import __version__

HASH_CACHE = ".build-hashes.json"


class FileHashes:
    """Content hashes of files, kept between builds beside the manifest: a file whose size
    and modification time (nanoseconds) are those of its last hashing is not read again, so
    a build with nothing to do does not read the reef's hundreds of megabytes."""

    def __init__(self, work: Path):
        self.path = Path(work) / HASH_CACHE
        try:
            self.known = json.loads(self.path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            self.known = {}
        self.changed = False

    def sha256(self, path: Path) -> str:
        st = os.stat(path)
        key, stamp = str(Path(path).resolve()), [st.st_size, st.st_mtime_ns]
        hit = self.known.get(key)
        if hit is not None and hit[:2] == stamp:
            return hit[2]
        digest = sha256_file(path)
        self.known[key] = [*stamp, digest]
        self.changed = True
        return digest

    def save(self) -> None:
        from reefcli.io.atomic import write_text

        if self.changed and self.path.parent.is_dir():
            write_text(self.path, json.dumps(self.known, sort_keys=True) + "\n")
            self.changed = False


_HASHES: dict[str, FileHashes] = {}


def hashes(ws: Workspace) -> FileHashes:
    key = str(ws.root.resolve())
    if key not in _HASHES:
        _HASHES[key] = FileHashes(ws.root)
    return _HASHES[key]


def save_hashes(ws: Workspace) -> None:
    found = _HASHES.pop(str(ws.root.resolve()), None)
    if found is not None:
        found.save()


def _listed(ws: Workspace, stage: str, name: str) -> str | None:
    entry = ws.manifest().get("stages", {}).get(stage) or {}
    rel = entry.get("outputs", {}).get(name)
    if rel is None or not ws.path(rel).is_file():
        return None
    return hashes(ws).sha256(ws.path(rel))


def folder_hash(folder: Path, ws: Workspace | None = None) -> str:
    """Every file under ``folder`` (relative path and contents)."""
    sha = hashes(ws).sha256 if ws is not None else sha256_file
    return sha256_json({str(p.relative_to(folder)): sha(p)
                        for p in sorted(Path(folder).rglob("*")) if p.is_file()})


def terrain_key(preset: str, size: int, pixel_size: float, seed: int) -> str:
    return sha256_json({"preset": preset, "size": size, "pixel_size": pixel_size,
                        "seed": seed, "version": __version__})


def decode_key(ws: Workspace, species: list, grammars: Path, variants: int | None,
               unique: bool) -> str:
    """The population decode reads, every species' shape section, the grammars, the
    settings, the seed and where the named views stand (their individuals decode on their
    own)."""
    from reefcli.formats.views import read_views

    entry = ws.manifest()["stages"]["simulate"]
    views = sorted(tuple(v["position"][:2]) for v in read_views(ws.root).values())
    return sha256_json({"views": views,
        "population": _listed(ws, "simulate", "population_npz"), "seed": entry["seed"],
        "shapes": {sp.id: section_fingerprint(sp, DECODE_SECTIONS) for sp in species},
        "grammars": folder_hash(grammars, ws), "variants": variants, "unique": unique,
        "version": __version__})


def bake_key(ws: Workspace, species: list) -> str:
    """decode.npz, the population, every species' bake sections and the seed."""
    entry = ws.manifest()["stages"]["simulate"]
    return sha256_json({
        "decoded": _listed(ws, "decode", "decoded"),
        "population": _listed(ws, "simulate", "population_npz"), "seed": entry["seed"],
        "sections": {sp.id: section_fingerprint(sp, BAKE_SECTIONS) for sp in species},
        "version": __version__})


def baked_key(ws: Workspace) -> str:
    """The baked reef as render and package read it: every file the stages list."""
    stages = ws.manifest()["stages"]
    bake = stages["bake"]
    return sha256_json({
        "environment": _listed(ws, "simulate", "environment"),
        "population": _listed(ws, "simulate", "population_npz"),
        "decoded": _listed(ws, "decode", "decoded"),
        "bake": {name: _listed(ws, "bake", name) for name in ("tips", "instances", "batches")},
        "maps": bake.get("written", {}).get("maps"),
        "species": folder_hash(ws.path("inputs", "species"), ws), "version": __version__})


def thumbnails_key(ws: Workspace, shaders: Path, size: str) -> str:
    views = ws.path("views.json")
    return sha256_json({"baked": baked_key(ws), "shaders": folder_hash(shaders, ws),
                        "views": hashes(ws).sha256(views) if views.is_file() else None,
                        "size": size})


def package_key(ws: Workspace, target: Path, usdz: bool) -> str:
    """The baked reef and where the package goes: relative to the workspace when inside it
    (a workspace moved with its package stays built)."""
    target, root = Path(target).resolve(), ws.root.resolve()
    where = str(target.relative_to(root)) if target.is_relative_to(root) else str(target)
    return sha256_json({"baked": baked_key(ws), "target": where, "usdz": usdz})
