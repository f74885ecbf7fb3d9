"""The species' ``tips`` section: per decode tip kind, which generator builds its mesh and
that generator's parameters, validated by pydantic with file:line errors.

    tips:
      xenia_polyp:
        mesh: pinnate_polyp
        tentacles: 8
        pinnules: 6

Lengths and radii are fractions of the tip's length (the finished mesh is rescaled so its
LOD 0 reaches z = 1; an instance then scales it to metres). Angles are degrees.
Unknown keys are errors at every level. docs/tips.md describes each generator.
"""

from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, create_model, model_validator

from reefcli.errors import ReefError
from reefcli.io.fields import StrictModel


class _Params(StrictModel):

    irregularity: float = Field(
        0.15, ge=0, le=0.5,
        description="Relative jitter of the parts' angles and lengths (drawn from the seed), "
                    "so the crown of parts does not look machine-made.")


class PinnatePolyp(_Params):
    """An octocoral polyp (Xenia): a stalk flaring to the oral disc, a crown of tentacles
    fringed on both edges with pinnules."""

    mesh: Literal["pinnate_polyp"]
    tentacles: int = Field(8, ge=5, le=12, description="Tentacles (octocorals have 8).")
    stalk_length: float = Field(0.5, ge=0.1, le=0.9, description="Stalk (polyp body) length.")
    stalk_radius: float = Field(0.08, ge=0.02, le=0.2, description="Stalk radius at the base.")
    stalk_flare: float = Field(1.4, ge=0.8, le=2,
                               description="Oral disc radius / stalk base radius.")
    tentacle_length: float = Field(0.5, ge=0.1, le=1)
    tentacle_radius: float = Field(0.022, ge=0.005, le=0.06,
                                   description="At the tentacle base (it tapers to 55 %).")
    spread_deg: float = Field(55, ge=0, le=90, description="Tentacle angle from the axis.")
    curl_deg: float = Field(40, ge=-60, le=90,
                            description="Bend along each tentacle, away from the axis (the "
                                        "open umbrella); negative curls it inwards.")
    pinnules: int = Field(4, ge=2, le=12, description="Pinnules along each tentacle edge.")
    pinnule_length: float = Field(0.07, ge=0.01, le=0.15)
    pinnule_angle_deg: float = Field(55, ge=20, le=90,
                                     description="Pinnule angle from the tentacle's axis.")

    @model_validator(mode="after")
    def _bendable(self) -> PinnatePolyp:
        # A tube bent tighter than its own radius folds over on the inside of the bend.
        if self.curl_deg and self.tentacle_length / math.radians(abs(self.curl_deg)) < \
                3 * self.tentacle_radius:
            raise ValueError(f"curl_deg ({self.curl_deg}) bends a tentacle of length "
                             f"{self.tentacle_length} tighter than 3 x its radius "
                             f"({self.tentacle_radius})")
        # Pinnules are short side-branches; as long as the tentacle they would be tentacles.
        if self.pinnule_length > 0.4 * self.tentacle_length:
            raise ValueError(f"pinnule_length ({self.pinnule_length}) must be <= 0.4 x "
                             f"tentacle_length ({0.4 * self.tentacle_length:g})")
        return self


class TaperingTentacle(_Params):
    """A sea-anemone tentacle: a long finger tapering to a blunt, slightly swollen tip."""

    mesh: Literal["tapering_tentacle"]
    base_radius: float = Field(0.06, ge=0.01, le=0.15)
    tip_radius: float = Field(0.035, ge=0.005, le=0.15,
                              description="Radius before the tip swells.")
    bulb: float = Field(1.25, ge=1, le=1.6, description="Swelling of the tip end (radius ratio).")
    bend_deg: float = Field(20, ge=0, le=60, description="Bend over the whole length.")

    @model_validator(mode="after")
    def _tapers(self) -> TaperingTentacle:
        if self.tip_radius > self.base_radius:
            raise ValueError(f"tip_radius ({self.tip_radius}) must be <= base_radius "
                             f"({self.base_radius})")
        return self


class BandedSpine(_Params):
    """An echinoid spine: a ball-socket collar at the base, a long ribbed shaft banded by
    whorls, tapering to a sharp point."""

    mesh: Literal["banded_spine"]
    base_radius: float = Field(0.012, ge=0.002, le=0.08,
                               description="Shaft radius above the collar.")
    collar: float = Field(1.6, ge=1, le=3, description="Collar (milled ring) / shaft radius.")
    collar_length: float = Field(0.03, ge=0.005, le=0.2)
    ribs: int = Field(6, ge=0, le=16, description="Longitudinal ridges (0: round shaft).")
    rib_depth: float = Field(0.15, ge=0, le=0.5, description="Ridge relief / radius.")
    bands: int = Field(5, ge=0, le=20, description="Whorls (verticils) along the shaft.")
    band_relief: float = Field(0.12, ge=0, le=0.5, description="Whorl swelling / radius.")
    taper_power: float = Field(1.0, ge=0.3, le=3,
                               description="Radius ~ (1 - t)^taper_power along the shaft.")
    curve_deg: float = Field(4, ge=0, le=45, description="Bend over the whole length.")


class CoralliteTip(_Params):
    """A scleractinian branch tip: a dome with an axial corallite cup (septa inside), radial
    corallites around it and, when extended, a ring of polyp tentacles."""

    mesh: Literal["corallite_tip"]
    base_radius: float = Field(0.45, ge=0.2, le=0.6,
                               description="Radius at the base (the branch's end).")
    shaft_length: float = Field(0.3, ge=0, le=0.8,
                                description="The branch carried on before the dome.")
    dome_height: float = Field(0.35, ge=0.1, le=0.8)
    axial_radius: float = Field(0.16, ge=0.04, le=0.3, description="Axial corallite radius.")
    axial_height: float = Field(0.35, ge=0.02, le=0.6, description="Its rise above the dome.")
    calice_depth: float = Field(0.12, ge=0, le=0.3, description="Depth of its cup.")
    septa: int = Field(12, ge=0, le=24,
                       description="Septa ridges in the cup, in cycles of 6 (0: smooth).")
    radials: int = Field(6, ge=0, le=12, description="Radial corallites round the axial.")
    radial_radius: float = Field(0.07, ge=0.02, le=0.15)
    radial_length: float = Field(0.14, ge=0.02, le=0.4)
    radial_angle_deg: float = Field(50, ge=10, le=90,
                                    description="Radial corallite angle from the axis.")
    tentacles: int = Field(0, ge=0, le=24,
                           description="Extended tentacles round the axial mouth (0: "
                                       "retracted; scleractinians have multiples of 6).")
    tentacle_length: float = Field(0.2, ge=0.05, le=0.4)
    tentacle_radius: float = Field(0.025, ge=0.005, le=0.05)

    @model_validator(mode="after")
    def _fits(self) -> CoralliteTip:
        if self.tentacles % 6:
            raise ValueError(f"tentacles must be a multiple of 6 (scleractinian polyps), "
                             f"got {self.tentacles}")
        if self.axial_radius >= self.base_radius:
            raise ValueError(f"axial_radius ({self.axial_radius}) must be < base_radius "
                             f"({self.base_radius})")
        if self.septa % 6:
            raise ValueError(f"septa must be a multiple of 6 (cycles of six), got {self.septa}")
        if self.septa and self.calice_depth == 0:
            raise ValueError("septa need a cup: calice_depth must be > 0")
        # The tentacles stand round the mouth (0.7 of the axial radius) side by side.
        room = 1.2 * math.pi * 0.7 * self.axial_radius / max(self.tentacles, 1)
        if self.tentacles and self.tentacle_radius > room:
            raise ValueError(f"{self.tentacles} tentacles of radius {self.tentacle_radius} do "
                             f"not fit round an axial corallite of radius "
                             f"{self.axial_radius} (tentacle_radius <= {room:.3g})")
        # The cup must end above the axial tube's foot, half-way down the dome.
        if self.calice_depth >= self.axial_height + 0.5 * self.dome_height:
            raise ValueError(f"calice_depth ({self.calice_depth}) must be < axial_height + "
                             f"dome_height / 2 ({self.axial_height + 0.5 * self.dome_height:g})")
        return self


class ForkedTwig(_Params):
    """A gorgonian twig: a thin branchlet forking in one plane (local x-z), studded with low
    polyp mounds."""

    mesh: Literal["forked_twig"]
    radius: float = Field(0.05, ge=0.01, le=0.1, description="Radius at the base.")
    forks: int = Field(2, ge=0, le=3, description="Forking orders.")
    fork_angle_deg: float = Field(35, ge=10, le=80)
    shrink: float = Field(0.7, ge=0.4, le=0.95, description="Child / parent length.")
    taper: float = Field(0.8, ge=0.5, le=1, description="Radius ratio over each segment.")
    polyp_mounds: int = Field(6, ge=0, le=24, description="Polyp mounds over the twig.")
    mound_radius: float = Field(0.03, ge=0.005, le=0.06)


# Generator name -> its parameter model (TIP_MESHES in registry.py: name -> builder).
TIP_PARAMS: dict[str, type[_Params]] = {
    m.model_fields["mesh"].annotation.__args__[0]: m
    for m in (PinnatePolyp, TaperingTentacle, BandedSpine, CoralliteTip, ForkedTwig)
}


class _Pick(BaseModel):
    """First pass: only the ``mesh`` key of each entry, to know which model validates it."""

    model_config = ConfigDict(extra="allow", frozen=True)
    mesh: Literal[tuple(TIP_PARAMS)]  # type: ignore[valid-type]


class _PickSection(BaseModel):
    tips: dict[str, _Pick]


@lru_cache(maxsize=64)
def _section_model(entries: tuple[tuple[str, str], ...]) -> type[BaseModel]:
    """A model with one field per tip kind, typed by its generator's parameters, so errors
    locate as tips.<kind>.<field> and unknown keys get suggestions."""
    kinds = create_model("Tips", __base__=StrictModel,
                         **{kind: (TIP_PARAMS[mesh], ...) for kind, mesh in entries})
    return create_model("TipsSection", tips=(kinds, ...))


def species_file(species, source: str | Path | None) -> Path:
    return Path(source) if source is not None else Path(f"{species.id}.yaml")


def validate_tips(species, source: str | Path | None = None) -> dict[str, _Params]:
    """The species' tips section as {kind: parameters}. ``source`` is its file; when it
    can be read, errors carry the line (file:line: tips.kind.field: what is wrong)."""
    from reefcli.io.yamlfile import load_yaml_mapping, validate_mapping

    path = species_file(species, source)
    root = None
    if path.is_file():
        _data, root = load_yaml_mapping(path)
    data = {"tips": dict(species.tips)}
    picked = validate_mapping(path, data, root, _PickSection)
    entries = tuple((kind, entry.mesh) for kind, entry in picked.tips.items())
    section = validate_mapping(path, data, root, _section_model(entries))
    return {kind: getattr(section.tips, kind) for kind, _mesh in entries}


def require_kinds(species, params: dict, kinds, source: str | Path | None = None,
                  grammar: str | None = None) -> None:
    """Every tip kind in ``kinds`` has an entry; with ``grammar`` (the kinds it emits), no
    entry names a kind the grammar never emits (a typo would go unnoticed)."""
    path = species_file(species, source)
    grammar_name = grammar or species.shape.get("grammar", "?")
    for kind in kinds:
        if kind not in params:
            raise ReefError(f"{path}: tips.{kind}: missing; species {species.id!r} has tips of "
                            f"kind {kind!r} (grammar {grammar_name!r}): add tips.{kind} with "
                            f"mesh: one of {', '.join(TIP_PARAMS)}")
    if grammar is not None:
        for kind in params:
            if kind not in kinds:
                emits = ", ".join(kinds) if kinds else "none"
                raise ReefError(f"{path}: tips.{kind}: grammar {grammar!r} emits no tip kind "
                                f"{kind!r} (it emits: {emits})")
