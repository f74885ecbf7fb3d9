"""The species file schema (one YAML file per species, validated by pydantic).

Units: metres, years, Pa, and PAR in umol photons m^-2 s^-1 (the unit of the site's
``water.surface_irradiance``). ``shape``, ``skin``, ``tips`` and ``dynamics`` are read by the
decode, bake and dynamics stages; each of those stages validates its own section.
"""

from __future__ import annotations

import re
from typing import Any, Literal

from pydantic import Field, field_validator, model_validator

from reefcli.errors import ReefError
from reefcli.io.fields import StrictModel

_SLUG = re.compile(r"^[a-z][a-z0-9_]*$")


class _Strict(StrictModel):
    """Unknown keys, wrong types and numbers out of range are errors (io.fields)."""


class Ecology(_Strict):
    """How the species lives: where it can, how fast it grows, how it dies and spreads."""

    depth_min_m: float = Field(ge=0, le=11000, description="Shallowest depth it lives at, m.")
    depth_max_m: float = Field(gt=0, le=11000, description="Deepest depth it lives at, m.")
    depth_preferred_m: float = Field(gt=0, le=11000, description="Depth of best growth, m.")
    depth_tolerance_m: float = Field(
        gt=0, le=11000,
        description="Distance from depth_preferred_m at which the depth response falls "
                          "to zero (no net growth); beyond it the colony shrinks, m.")

    light_saturation: float = Field(
        gt=0, le=10000, description="Saturation irradiance Ik of the P-I curve tanh(I/Ik), PAR.")
    light_compensation: float = Field(
        ge=0, le=10000,
        description="Irradiance where production equals respiration (no net growth), PAR.")
    light_inhibition: float | None = Field(
        None, gt=0, le=10000,
        description="Irradiance above which photoinhibition sets in, PAR (optional).")

    shear_tolerance_pa: float = Field(
        gt=0, le=10000, description="Peak bed shear stress at which growth stops (breakage, "
                          "dislodgement), Pa.")
    shear_exponent: float = Field(
        2.0, gt=0, le=100, description="Shape of the shear response 1 - (tau/tolerance)^exponent.")

    growth_rate_m_per_year: float = Field(
        gt=0, le=10, description="Radial extension rate under ideal conditions, m/year.")
    max_radius_m: float = Field(gt=0, le=100, description="Largest radius a colony reaches, m.")
    recruit_radius_m: float = Field(gt=0, le=100, description="Radius of a new recruit, m.")
    min_radius_m: float = Field(
        gt=0, le=100,
        description="Below this radius the individual dies, m.")

    lifespan_years: float = Field(
        gt=0, le=100000,
        description="Age at which the individual dies, years.")
    mortality_per_year: float = Field(
        ge=0, lt=1, description="Background yearly chance of death (storms, disease, predation).")

    recruitment_rate_per_year: float = Field(
        ge=0, le=100000,
        description="Recruits a full-size adult produces per year that settle nearby.")
    maturity_years: float = Field(
        ge=0, le=100000,
        description="Age at which it starts to reproduce, years.")
    dispersal_m: float = Field(
        gt=0, le=100000,
        description="Mean distance of settlement from the parent (exponential kernel), m.")
    larval_supply_per_ha_year: float = Field(
        0.0, ge=0, le=100000,
        description="Recruits arriving from outside the map per hectare per year.")

    competitive_strength: float = Field(
        1.0, gt=0, le=1000, description="Multiplier of the competitive score growth x radius "
                               "(overtopping, sweeper tentacles, allelopathy).")
    layer: Literal["benthic", "mobile", "substrate"] = Field(
        "benthic", description="Individuals compete for space only within their layer: sessile "
                               "benthos, mobile grazers and predators that roam over it, or "
                               "the substrate between colonies (turf, crustose coralline "
                               "algae), whose patches fuse and which a benthic colony at "
                               "least as large overgrows.")
    host: str | None = Field(
        None, description="Species id of the host it lives with (an anemonefish's sea "
                          "anemone): it settles only within host_distance_m of a living host "
                          "individual and dies when none is left there (optional).")
    host_distance_m: float | None = Field(
        None, gt=0, le=100,
        description="How far beyond a host individual's edge (its radius) it lives, "
                                "m; required with host.")
    host_capacity: int | None = Field(
        None, ge=1, le=10000,
        description="Most individuals one host individual keeps (an anemonefish "
                                "group); later settlers are driven off (optional, with host; "
                                "no limit when absent).")

    @model_validator(mode="after")
    def _ordered(self) -> Ecology:
        if not self.depth_min_m < self.depth_max_m:
            raise ValueError(f"depth_min_m ({self.depth_min_m}) must be < depth_max_m "
                             f"({self.depth_max_m})")
        if not self.depth_min_m <= self.depth_preferred_m <= self.depth_max_m:
            raise ValueError(f"depth_preferred_m ({self.depth_preferred_m}) must lie in "
                             f"[depth_min_m, depth_max_m] = [{self.depth_min_m}, "
                             f"{self.depth_max_m}]")
        if not self.light_compensation < self.light_saturation:
            raise ValueError(f"light_compensation ({self.light_compensation}) must be < "
                             f"light_saturation ({self.light_saturation})")
        if self.host is not None and not _SLUG.match(self.host):
            raise ValueError(f"host: expected a species id of lower-case letters, digits and _ "
                             f"(got {self.host!r})")
        if (self.host is None) != (self.host_distance_m is None):
            raise ValueError("host and host_distance_m go together: a hosted species names its "
                             "host and how far from it it lives")
        if self.host is None and self.host_capacity is not None:
            raise ValueError("host_capacity needs a host")
        if not self.min_radius_m < self.recruit_radius_m < self.max_radius_m:
            raise ValueError(f"radii must satisfy min_radius_m < recruit_radius_m < max_radius_m "
                             f"(got {self.min_radius_m}, {self.recruit_radius_m}, "
                             f"{self.max_radius_m})")
        return self


class ColorVariation(_Strict):
    """How far one colony's colour strays from the species' (each drawn uniformly in
    +-range per individual, from the seed and its id), and how much paler a stressed or a
    young colony is (docs/species.md#colour)."""

    hue_deg: float = Field(6.0, ge=0, le=180, description="Hue range, degrees either way.")
    saturation: float = Field(0.15, ge=0, le=1,
                              description="Saturation range, a share either way.")
    value: float = Field(0.12, ge=0, le=1, description="Value range, a share either way.")
    stress_pale: float = Field(0.35, ge=0, le=1, description=(
        "Share of the way to a bleached white at vigor 0 (none from vigor 0.5 up)."))
    young_pale: float = Field(0.15, ge=0, le=1, description=(
        "Share of the way to white of a new recruit, fading over its first 10 steps."))


class Material(_Strict):
    """Look of the species in plots and previews (the bake stage adds textures)."""

    color: str = Field(description="Base colour as #rrggbb.")
    roughness: float = Field(0.6, ge=0, le=1)
    variation: ColorVariation = Field(default_factory=ColorVariation,
                                      description="Colour from colony to colony.")

    @property
    def rgb(self) -> tuple[float, float, float]:
        return tuple(int(self.color[i:i + 2], 16) / 255.0 for i in (1, 3, 5))

    @field_validator("color")
    @classmethod
    def _hex(cls, value: str) -> str:
        if not re.fullmatch(r"#[0-9a-fA-F]{6}", value):
            raise ValueError(f"expected a colour as #rrggbb (got {value!r})")
        return value.lower()


class Species(_Strict):
    id: str = Field(description="Identifier: lower-case, digits and _, equal to the file name.")
    name: str = Field(description="Scientific name, e.g. 'Montipora capitata'.")
    common_name: str = Field("", description="Common name.")
    phylum: str = Field(description="Phylum, e.g. Cnidaria, Echinodermata, Porifera.")
    taxon_class: str = Field("", description="Class, e.g. Anthozoa, Asteroidea.")
    ecology: Ecology
    material: Material
    shape: dict[str, Any] = Field(default_factory=dict, description="Read by decode.")
    skin: dict[str, Any] = Field(default_factory=dict, description="Read by bake.")
    tips: dict[str, Any] = Field(default_factory=dict, description="Read by bake.")
    dynamics: dict[str, Any] = Field(default_factory=dict, description="Read by animate.")

    @field_validator("id")
    @classmethod
    def _slug(cls, value: str, info) -> str:
        if not _SLUG.match(value):
            raise ValueError(f"expected lower-case letters, digits and _ (got {value!r})")
        stem = (info.context or {}).get("file_stem")
        if stem is not None and value != stem:
            raise ValueError(f"must equal the file name {stem!r} (got {value!r})")
        return value

    @model_validator(mode="after")
    def _not_own_host(self) -> Species:
        if self.ecology.host == self.id:
            raise ValueError(f"ecology.host: {self.id!r} cannot be its own host")
        return self


def check_hosts(species: list[tuple[object, Species]]) -> None:
    """Every ``ecology.host`` names a species of the same set (``(source, species)`` pairs,
    the source naming the file in the message)."""
    known = {sp.id for _src, sp in species}
    for source, sp in species:
        host = sp.ecology.host
        if host is not None and host not in known:
            raise ReefError(f"{source}: ecology.host: unknown host species {host!r} (the "
                            f"species are {', '.join(sorted(known))})")
