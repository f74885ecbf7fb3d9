"""The site file: the physical setting of a reef (waves, bed, water, terrain, model rules)."""

from __future__ import annotations

from pathlib import Path

from pydantic import Field

from reefcli.data import bundled_site, bundled_site_names
from reefcli.errors import ReefError
from reefcli.io.fields import StrictModel
from reefcli.io.yamlfile import load_model


class _Strict(StrictModel):
    """Unknown keys, wrong types and numbers out of range are errors (io.fields)."""


class Waves(_Strict):
    height_m: float = Field(
        1.5, gt=0, le=30,
        description="Offshore (deep-water) wave height H0, m.")
    period_s: float = Field(10.0, ge=1, le=30, description="Wave period T, s.")
    direction_deg: float = Field(
        0.0, ge=-360, le=360,
        description="Direction the waves come from, degrees clockwise from +y (0: from the "
                    "north edge of the map, 90: from the east edge).")
    breaking_index: float = Field(0.78, gt=0, le=1.5,
                                  description="Depth-limited breaking: H <= gamma h.")
    shoaling: bool = Field(True, description="Apply linear shoaling Ks = sqrt(Cg0/Cg).")
    sheltering: bool = Field(
        True, description="Carry breaking losses downwave: a lagoon behind a crest keeps the "
                          "height the crest let through instead of re-growing to 0.78 h.")
    recovery_m: float = Field(
        300.0, gt=0, le=1e6,
        description="Distance over which a sheltered wave regains its unsheltered "
                                 "height (diffraction and local wind), m.")


class Bed(_Strict):
    roughness_m: float = Field(0.1, ge=1e-5, le=10, description="Nikuradse bed roughness r, m.")


class Water(_Strict):
    attenuation_per_m: float = Field(
        0.08, ge=1e-3, le=10,
        description="Diffuse attenuation Kd(PAR), 1/m.")
    surface_irradiance: float = Field(
        1500.0, gt=0, le=5000,
        description="Downwelling PAR just below the surface, umol photons/m2/s.")
    density_kg_m3: float = Field(
        1025.0, ge=900, le=1100,
        description="Sea-water density rho, kg/m3.")


class Terrain(_Strict):
    pixel_size_m: float | None = Field(
        None, ge=1e-3, le=10000,
        description="Depth-map pixel size, m (used when the EXR does not say).")


class Simulation(_Strict):
    step_years: float = Field(
        1.0, ge=0.01, le=100,
        description="Time one growth step stands for, years.")
    overlap_allowed: float = Field(
        0.1, ge=0, lt=1,
        description="Largest overlap two neighbours may keep, as a fraction of r_i + r_j; the "
                    "loser of a closer pair is cut back to it.")
    inhibition: float = Field(
        1.0, ge=0, le=100,
        description="How fast an overlapped loser shrinks, in units of its own growth rate.")
    vigor_memory: float = Field(
        0.8, ge=0, lt=1,
        description="Weight of the past in vigor, the running mean of realised growth.")


class Site(_Strict):
    name: str = Field("unnamed site", description="A label for plots and the manifest.")
    waves: Waves = Waves()
    bed: Bed = Bed()
    water: Water = Water()
    terrain: Terrain = Terrain()
    simulation: Simulation = Simulation()


def resolve_site(spec: str | None) -> tuple[Site, Path | None]:
    """A site from a path, a bundled site name, or the defaults when ``spec`` is None."""
    if spec is None:
        return Site(), None
    path = Path(spec)
    if not path.exists() and not spec.endswith((".yaml", ".yml")):
        bundled = bundled_site(spec)
        if bundled is None:
            raise ReefError(f"--site: {spec!r} is neither a file nor a bundled site "
                            f"(bundled: {', '.join(bundled_site_names())})")
        path = bundled
    from reefcli.io.files import regular_file

    try:
        regular_file(path)
    except ReefError as exc:
        raise ReefError(f"--site: {exc}") from None
    return load_model(path, Site), path
