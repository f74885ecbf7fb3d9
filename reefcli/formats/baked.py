"""A baked workspace, loaded: what render, package and the preview read, read in one place.

``load_baked(work)`` reads the manifest's simulate, decode and bake entries and every file
they list: population.npz, decode.npz, environment.exr (the depth), the species files copied
into inputs/, the skin map files of every decoded species and the bake archives. Each
stage's files must be the ones its entry recorded (``Workspace.require``: a truncated
layers/bake.usdc is refused too, though nothing here reads it), and they must belong
together (every species has a file and as many decoded individuals as the population has),
so each reader can trust them. The pixel size is the simulate stage's
parameter as recorded (the EXR header holds it only to float32 precision).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from reefcli.errors import ReefError
from reefcli.formats import decoded as decoded_file
from reefcli.formats.bake_archives import ARCHIVES, read_archive
from reefcli.formats.environment import read_environment
from reefcli.formats.manifest import Workspace
from reefcli.formats.population import Population, read_population
from reefcli.formats.skin_maps import read_uv_repeat

# Stages whose own layer goes into a package as it is (their opinions are time samples on
# prims the package authors: the dynamics' animation). Listed, not special-cased in code.
CARRIED_STAGES = ("animate",)


@dataclass
class SpeciesMaps:
    param: Path  # bake/maps/<sid>.param.exr
    albedo: Path  # bake/maps/<sid>.albedo.png
    uv_repeat: tuple[float, float]


@dataclass
class BakedWorkspace:
    ws: Workspace
    species: list  # Species models in population order (species_ids)
    species_ids: list[str]
    pop: Population  # sorted by id
    z: np.ndarray  # seabed z per individual
    decoded: dict[str, dict[str, np.ndarray]]  # decode.npz, per species
    tip_kinds: list[str]
    depth: np.ndarray  # (rows, cols) metres, NaN dry
    pixel_size: float
    maps: dict[str, SpeciesMaps] = field(default_factory=dict)  # decoded species with members
    batches: dict[str, np.ndarray] = field(default_factory=dict)
    atlas: dict[str, np.ndarray] = field(default_factory=dict)
    instances: dict[str, np.ndarray] = field(default_factory=dict)
    carried: dict[str, Path] = field(default_factory=dict)
    population_sha256: str = ""  # the population decode read
    shear: np.ndarray | None = None  # (rows, cols) bed shear stress (Pa), NaN dry

    def individuals(self, sid: str) -> np.ndarray:
        """Population indices of a species' individuals (decode's order)."""
        return np.flatnonzero(self.pop.species == self.species_ids.index(sid))


def load_baked(work: str | Path, carry: bool = True) -> BakedWorkspace:
    """The baked workspace at ``work``; with ``carry``, the carried stages' layers too (not
    for animate, which writes its own again: a damaged one must not stop it)."""
    from reefcli.species.load import load_species_dir

    ws = Workspace(work)
    sim = ws.require("simulate")
    dec = ws.require("decode")
    bake = ws.require("bake")
    pop, species_ids, z = read_population(_listed(ws, sim["outputs"]["population_npz"]))
    decoded, tip_kinds = decoded_file.read(_listed(ws, dec["outputs"]["decoded"]))
    by_id = {sp.id: sp for _p, sp in load_species_dir(ws.path("inputs", "species"))}
    missing = [sid for sid in species_ids if sid not in by_id]
    if missing:
        raise ReefError(f"{ws.path('inputs', 'species')}: no species file for "
                        f"{', '.join(missing)} (the population has them)")
    for k, sid in enumerate(species_ids):
        n = int(np.sum(pop.species == k))
        got = len(decoded[sid]["variant"]) if sid in decoded else 0
        if got != n:
            raise ReefError(f"{ws.path(dec['outputs']['decoded'])}: {sid} has {got} decoded "
                            f"individuals, the population {n}; re-run `reefcli decode`")
    env = read_environment(_listed(ws, sim["outputs"]["environment"]))
    depth = env["depth"]
    baked = BakedWorkspace(
        ws=ws, species=[by_id[s] for s in species_ids], species_ids=species_ids, pop=pop,
        z=np.asarray(z), decoded=decoded, tip_kinds=tip_kinds,
        depth=np.asarray(depth, dtype=np.float32),
        pixel_size=float(sim["parameters"]["pixel_size_m"]),
        population_sha256=dec["inputs"]["population"]["sha256"],
        shear=env.get("shear_stress"))
    outputs = bake.get("outputs", {})
    listed_maps = outputs.get("maps", {})
    for sid in sorted(decoded):
        if not len(decoded[sid]["variant"]):
            continue
        if sid not in listed_maps:
            raise ReefError(f"{ws.manifest_path}: the bake stage lists no maps for {sid}; "
                            f"re-run `reefcli bake`")
        param = _listed(ws, listed_maps[sid]["param"])
        baked.maps[sid] = SpeciesMaps(param=param,
                                      albedo=_listed(ws, listed_maps[sid]["albedo"]),
                                      uv_repeat=read_uv_repeat(param))
    for name, default in ARCHIVES.items():
        setattr(baked, "atlas" if name == "tips" else name,
                read_archive(_listed(ws, outputs.get(name, default))))
    stages = ws.manifest().get("stages", {})
    for stage in CARRIED_STAGES if carry else ():
        if stage in stages:
            entry = ws.require(stage)  # its layer as it recorded it
            baked.carried[stage] = _listed(ws, entry.get("outputs", {}).get(
                "layer", f"layers/{stage}.usdc"))
    return baked


def _listed(ws: Workspace, rel: str) -> Path:
    """A file the manifest lists, which must lie inside the workspace and exist."""
    path = ws.path(rel)
    if not path.resolve().is_relative_to(ws.root.resolve()):
        raise ReefError(f"{ws.manifest_path}: {rel!r} points outside the workspace; a "
                        f"workspace's files are inside its folder")
    if not path.is_file():
        raise ReefError(f"{path}: missing (listed in {ws.manifest_path}); re-run the stage "
                        f"that writes it")
    return path
