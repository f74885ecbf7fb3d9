"""What the renderer draws, as CPU arrays: read from a baked workspace (load_reef) or put
together by a caller (tests, the benchmark). Formats: docs/formats.md and the bake section of
docs/render.md."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from reefcli.errors import ReefError


@dataclass
class Skin:
    """A species' baked maps: param (H, W, 4) f32 (rgb direction, a metres at scale 1),
    albedo (H, W, 3) u8 sRGB, and the uv repeat the shader samples with."""

    param: np.ndarray | None
    albedo: np.ndarray | None
    uv_repeat: tuple[float, float] = (1.0, 1.0)

    @property
    def height_max(self) -> float:
        return float(np.abs(self.param[..., 3]).max()) if self.param is not None else 0.0


@dataclass
class SpeciesLook:
    color: tuple[float, float, float]  # linear rgb of material.color
    roughness: float = 0.6
    name: str = ""


@dataclass
class ReefData:
    decoded: dict[str, dict[str, np.ndarray]]  # decode.npz, per species
    species: list[str]  # decode.npz species order (batches' species index)
    pop: object  # reefcli.formats.population.Population
    species_ids: list[str]  # population species order
    z: np.ndarray  # seabed z per individual
    batches: dict[str, np.ndarray]  # bake/batches.npz
    depth: np.ndarray  # (rows, cols) metres, NaN dry
    pixel_size: float
    skins: dict[str, Skin] = field(default_factory=dict)
    looks: dict[str, SpeciesLook] = field(default_factory=dict)
    atlas: dict[str, np.ndarray] | None = None  # bake/tips.npz
    instances: dict[str, np.ndarray] | None = None  # bake/instances.npz
    source: Path | None = None
    baked: object = None  # the BakedWorkspace it was read from (the dynamics read it too)
    seed: int = 0  # the simulation's seed: each individual's colour is drawn from it
    shear: np.ndarray | None = None  # (rows, cols) bed shear stress (Pa): the seabed's ripples
    wave_dir: tuple[float, float] = (0.0, -1.0)  # unit vector the waves travel along (x, y)
    _tints: np.ndarray | None = field(default=None, repr=False)

    def tints(self) -> np.ndarray:
        """(N, 3) float32: each individual's colour as a linear multiplier of its species'
        (reefcli.colors.individual_tints, from its species file's material.variation, its
        id, vigor and age); 1 for a species without a file (a reef put together in code)."""
        if self._tints is None:
            from reefcli.colors import individual_tints

            pop = self.pop
            out = np.ones((len(pop.x), 3), np.float32)
            by_id = {sp.id: sp for sp in (getattr(self.baked, "species", None) or [])}
            for k, sid in enumerate(self.species_ids):
                sp = by_id.get(sid)
                sel = np.flatnonzero(pop.species == k)
                if sp is None or not len(sel):
                    continue
                m = sp.material
                out[sel] = individual_tints(m.color, m.variation, self.seed, pop.id[sel],
                                            pop.vigor[sel], pop.age[sel])
            self._tints = out
        return self._tints

    # -- per individual ---------------------------------------------------------------------
    def species_members(self, sid: str) -> np.ndarray:
        k = self.species_ids.index(sid)
        return np.flatnonzero(self.pop.species == k)

    def variant_and_scale(self, sid: str) -> tuple[np.ndarray, np.ndarray]:
        """Per population index (full length; only this species' entries set): variant and
        uniform scale."""
        n = len(self.pop.x)
        variant = np.zeros(n, np.int64)
        scale = np.ones(n, np.float32)
        sel = self.species_members(sid)
        arrays = self.decoded[sid]
        if len(arrays["variant"]) != len(sel):
            raise ReefError(f"decode.npz: {sid} has {len(arrays['variant'])} individuals but "
                            f"the population {len(sel)}; re-run decode")
        variant[sel] = arrays["variant"]
        scale[sel] = arrays["scale"]
        return variant, scale

    def batch_members(self, b: int) -> np.ndarray:
        off = self.batches["member_offsets"]
        return self.batches["members"][int(off[b]):int(off[b + 1])].astype(np.int64)

    def species_batches(self, d: int) -> dict[int, np.ndarray]:
        """Batch index -> its members (population indices), for the batches of species
        ``d`` (an index into ``species``, decode.npz's order)."""
        mine = np.flatnonzero(np.asarray(self.batches["species"], np.int64) == d)
        return {int(b): self.batch_members(int(b)) for b in mine}

    def layers(self) -> list[str]:
        """Per species of ``species_ids``: its ``ecology.layer`` (benthic for a species
        without a file: a reef put together in code)."""
        by_id = {sp.id: sp for sp in (getattr(self.baked, "species", None) or [])}
        return [by_id[s].ecology.layer if s in by_id else "benthic" for s in self.species_ids]

    @property
    def n_batches(self) -> int:
        return len(self.batches["species"])

    def clownfish_host(self) -> int | None:
        """Population index of the largest host anemone with a guest: an individual of a
        species another species names as its ``ecology.host`` (Heteractis for Amphiprion;
        hosts drawn by the actiniaria grammar first), with one of that species within its
        radius plus the guest's host distance. Without
        one, the largest Heteractis or Amphiprion individual, if any."""
        best, best_r = None, -1.0
        species = getattr(self.baked, "species", None) or []
        grammar = {sp.id: dict(sp.shape).get("grammar") for sp in species}
        # the anemones' guests first: a damselfish school's staghorn is no clownfish's home
        anemones = [g for g in species if grammar.get(g.ecology.host) == "actiniaria"]
        for guest in anemones or species:
            host = guest.ecology.host
            if host not in self.species_ids or guest.id not in self.species_ids:
                continue
            hosts, guests = self.species_members(host), self.species_members(guest.id)
            if not len(hosts) or not len(guests):
                continue
            from scipy.spatial import cKDTree

            reach = self.pop.radius[hosts] + float(guest.ecology.host_distance_m or 0.0)
            d, _ = cKDTree(np.column_stack([self.pop.x[guests], self.pop.y[guests]])).query(
                np.column_stack([self.pop.x[hosts], self.pop.y[hosts]]))
            hosted = hosts[d <= reach]
            if len(hosted):
                i = int(hosted[int(np.argmax(self.pop.radius[hosted]))])
                if self.pop.radius[i] > best_r:
                    best, best_r = i, float(self.pop.radius[i])
        if best is not None:
            return best
        for sid in (s for s in self.species_ids if s.startswith(("heteractis", "amphiprion"))):
            sel = self.species_members(sid)
            if len(sel):
                i = sel[int(np.argmax(self.pop.radius[sel]))]
                if self.pop.radius[i] > best_r:
                    best, best_r = int(i), float(self.pop.radius[i])
        return best


def load_reef(work: str | Path) -> ReefData:
    """A baked workspace's reef (reefcli/formats/baked.py), with its maps read for the GPU."""
    from reefcli.colors import srgb_to_linear
    from reefcli.formats.baked import load_baked
    from reefcli.formats.skin_maps import read_albedo, read_param_map

    baked = load_baked(work)
    skins, looks = {}, {}
    for sid, maps in baked.maps.items():
        param, repeat = read_param_map(maps.param)
        skins[sid] = Skin(param, read_albedo(maps.albedo), repeat)
    for sp in baked.species:
        looks[sp.id] = SpeciesLook(tuple(srgb_to_linear(sp.material.rgb).tolist()),
                                   sp.material.roughness, sp.name)
    sim = baked.ws.manifest().get("stages", {}).get("simulate") or {}
    seed = sim.get("seed") or 0
    came_from = ((sim.get("parameters") or {}).get("site") or {}).get("waves", {}).get(
        "direction_deg", 0.0)
    theta = np.deg2rad(float(came_from))  # waves from theta travel towards theta + 180
    wave_dir = (float(-np.sin(theta)), float(-np.cos(theta)))
    return ReefData(decoded=baked.decoded, species=sorted(baked.decoded), pop=baked.pop,
                    species_ids=list(baked.species_ids), z=baked.z, source=baked.ws.root,
                    batches=baked.batches, depth=baked.depth, pixel_size=baked.pixel_size,
                    skins=skins, looks=looks, atlas=baked.atlas, instances=baked.instances,
                    baked=baked, seed=int(seed), shear=baked.shear, wave_dir=wave_dir)
