"""Environment maps of a reef: depth, wave height, near-bed velocity, shear stress, light and
each species' growth factor, per depth-map cell."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from reefcli.ecology import waves
from reefcli.ecology.growth import growth_factor
from reefcli.ecology.light import irradiance
from reefcli.site import Site
from reefcli.species.schema import Species
from reefcli.terrain.depth import wet_depth


@dataclass
class Environment:
    depth: np.ndarray  # m, NaN where dry or no data
    pixel_size: float  # m
    wave_height: np.ndarray  # m
    orbital_velocity: np.ndarray  # m/s
    shear_stress: np.ndarray  # Pa
    light: np.ndarray  # PAR
    growth: dict[str, np.ndarray] = field(default_factory=dict)  # species id -> factor

    @property
    def wet(self) -> np.ndarray:
        return np.isfinite(self.depth)

    def channels(self) -> dict[str, np.ndarray]:
        """The EXR channels of environment.exr (documented in docs/formats.md)."""
        out = {"depth": self.depth, "wave_height": self.wave_height,
               "orbital_velocity": self.orbital_velocity, "shear_stress": self.shear_stress,
               "light": self.light}
        out.update({f"growth.{sid}": g for sid, g in self.growth.items()})
        return out


def shelter(cap: np.ndarray, free: np.ndarray, direction_deg: float, pixel_size: float,
            recovery_m: float) -> np.ndarray:
    """Carry breaking losses downwave.

    Marches line by line along the wave direction. A cell's height is the smaller of its own
    cap and the height arriving from upwave, which regrows toward the unsheltered ``free``
    height over ``recovery_m`` and is smoothed sideways (diffraction). Land (cap 0) casts a lee.
    """
    theta = np.deg2rad(direction_deg)
    # Unit vector of propagation in (x, y): waves coming *from* theta travel toward theta + 180.
    px, py = -np.sin(theta), -np.cos(theta)
    transposed = abs(px) > abs(py)
    c, f = (cap.T, free.T) if transposed else (cap, free)
    along, across = (px, py) if transposed else (py, px)
    rows = range(c.shape[0]) if along > 0 else range(c.shape[0] - 1, -1, -1)
    shift = across / abs(along)  # sideways pixels per line
    step_m = pixel_size / abs(along)
    regrow = min(1.0, step_m / recovery_m)
    cols = np.arange(c.shape[1], dtype=np.float64)
    out = np.empty_like(c)
    prev = None
    for r in rows:
        if prev is None:
            out[r] = c[r]
        else:
            arriving = np.interp(cols - shift, cols, ndimage.uniform_filter1d(prev, 3))
            arriving += (f[r] - arriving) * regrow
            out[r] = np.minimum(c[r], arriving)
        prev = out[r]
    return out.T if transposed else out


def compute_environment(depth: np.ndarray, pixel_size: float, site: Site,
                        species: list[Species]) -> Environment:
    depth, height = wave_field(depth, pixel_size, site)
    return local_environment(depth, height, pixel_size, site, species)


def wave_field(depth: np.ndarray, pixel_size: float, site: Site) -> tuple[np.ndarray,
                                                                          np.ndarray]:
    """The wet depth (NaN where dry) and the wave height of every cell: the one part of the
    environment that reads the whole map, marching downwave (``shelter``)."""
    depth = wet_depth(depth)
    wet = np.isfinite(depth)
    h = np.where(wet, depth, 1.0).astype(np.float64)
    wv = site.waves
    free = wv.height_m * (waves.shoaling_by_depth(h, wv.period_s) if wv.shoaling else 1.0)
    cap = np.where(wet, np.minimum(free, wv.breaking_index * h), 0.0)
    height = shelter(cap, free, wv.direction_deg, pixel_size, wv.recovery_m) if wv.sheltering \
        else cap
    return depth, height


def local_environment(depth: np.ndarray, height: np.ndarray, pixel_size: float, site: Site,
                      species: list[Species]) -> Environment:
    """Everything else, cell by cell from the depth and the wave height: a crop of the map
    gives the same values as the whole map (a tiled build computes each tile's on its
    worker)."""
    wet = np.isfinite(depth)
    h = np.where(wet, depth, 1.0).astype(np.float64)
    wv = site.waves
    k = waves.wavenumber(h, wv.period_s)
    u_b = waves.orbital_velocity(height, k, h, wv.period_s)
    fw = waves.friction_factor(site.bed.roughness_m, waves.excursion_amplitude(u_b, wv.period_s))
    tau = waves.bed_shear_stress(u_b, fw, site.water.density_kg_m3)
    light = irradiance(h, site.water.surface_irradiance, site.water.attenuation_per_m)

    def masked(a):
        return np.where(wet, a, np.nan).astype(np.float32)

    env = Environment(depth=depth, pixel_size=pixel_size, wave_height=masked(height),
                      orbital_velocity=masked(u_b), shear_stress=masked(tau), light=masked(light))
    for sp in species:
        env.growth[sp.id] = masked(growth_factor(sp.ecology, h, light, tau))
    return env


def depth_profile(site: Site, species: list[Species], depths: np.ndarray) -> dict:
    """Unsheltered environment against depth (for the Fig. 3-style plot and docs)."""
    wv = site.waves
    k = waves.wavenumber(depths, wv.period_s)
    height = waves.local_wave_height(wv.height_m, k, depths, wv.period_s, wv.breaking_index,
                                     wv.shoaling)
    u_b = waves.orbital_velocity(height, k, depths, wv.period_s)
    fw = waves.friction_factor(site.bed.roughness_m, waves.excursion_amplitude(u_b, wv.period_s))
    tau = waves.bed_shear_stress(u_b, fw, site.water.density_kg_m3)
    light = irradiance(depths, site.water.surface_irradiance, site.water.attenuation_per_m)
    return {"depth": depths, "wave_height": height, "shear_stress": tau, "light": light,
            "growth": {sp.id: growth_factor(sp.ecology, depths, light, tau) for sp in species}}


@dataclass
class MapFields:
    """A map's depth and wave height, from which any part of its environment is computed
    where it is needed (a tiled build keeps only these two on the client)."""

    depth: np.ndarray  # wet depth, NaN where dry
    height: np.ndarray  # wave height (wave_field)
    pixel_size: float
    site: Site
    species: list[Species]

    @property
    def wet(self) -> np.ndarray:
        return np.isfinite(self.depth)

    def environment(self, rows=slice(None), cols=slice(None)) -> Environment:
        return local_environment(np.ascontiguousarray(self.depth[rows, cols]),
                                 np.ascontiguousarray(self.height[rows, cols]),
                                 self.pixel_size, self.site, self.species)

    def growth_stack_at(self, row: np.ndarray, col: np.ndarray) -> np.ndarray:
        """(species, points) growth factors of the cells (row, col)."""
        env = local_environment(self.depth[row, col][None, :], self.height[row, col][None, :],
                                self.pixel_size, self.site, self.species)
        return np.stack([env.growth[s.id][0] for s in self.species])
