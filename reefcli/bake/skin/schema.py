"""The ``skin`` section of a species file: map size, how it repeats, and its relief layers.

```yaml
skin:
  resolution: 512        # pixels per side (power of two)
  tile_m: 0.072          # metres of surface one tile spans along a part (v)
  girth_m: 0.144         # typical metres around a part (one unit of u)
  spines: {spacing_m: 0.015, height_m: 0.03, lean_deg: 25}
  tubercles: {spacing_m: 0.002, height_m: 0.0006}
  albedo: {tip_color: "#c8553d", tip_mix: 0.7}
```

Each relief layer is keyed by its pattern's name (the registry ``SKIN_PATTERNS``); a species
lists the layers its skin has and their heights add up. Lengths are metres on an instance of
scale 1 (the decoded representative), as in the base meshes. Errors name the file, line and
field like every species error (``reefcli.io.yamlfile``).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import ClassVar, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
)

from reefcli.errors import ReefError
from reefcli.io.fields import StrictModel

MIN_FEATURE_PX = 4  # a feature narrower than this many pixels cannot be drawn


class _Strict(StrictModel):
    """Unknown keys, wrong types and numbers out of range are errors (io.fields)."""


def _colour(value: str | None) -> str | None:
    if value is not None and not re.fullmatch(r"#[0-9a-fA-F]{6}", value):
        raise ValueError(f"expected a colour as #rrggbb (got {value!r})")
    return value.lower() if value else value


class Layer(_Strict):
    size_field: ClassVar[str]  # the field giving the layer's feature size, metres

    shade: float = Field(1.0, ge=-1, le=1, description=(
        "Weight of this layer in the albedo: its highs paler (tip colour), its lows darker; "
        "negative swaps them, 0 leaves the colour alone."))

    def feature_m(self) -> float:
        """The layer's characteristic size (checked against the tile and the pixels)."""
        return getattr(self, self.size_field)


class _Lean(_Strict):
    lean_deg: float = Field(0.0, ge=0, le=75, description=(
        "Tilt of each feature's offset direction from the surface normal, degrees."))
    lean_azimuth_deg: float = Field(90.0, description=(
        "Direction of the tilt in the tangent plane: 0 = +u (around), 90 = +v (along the "
        "part, towards its tip)."))
    lean_jitter_deg: float = Field(0.0, ge=0, le=90, description=(
        "Spread (1 sigma) of each feature's tilt and azimuth, degrees."))


class Spines(Layer, _Lean):
    """Sharp spines at Poisson-disc spacing: profile (1 - r/R)^sharpness (1 = a cone)."""

    size_field = "spacing_m"

    spacing_m: float = Field(gt=0, description="Minimum distance between spine bases, m.")
    height_m: float = Field(gt=0, description="Mean spine length along its direction, m.")
    height_jitter: float = Field(0.25, ge=0, lt=1, description=(
        "Each spine's length is height_m * (1 + jitter * uniform(-1, 1))."))
    base: float = Field(0.3, gt=0, le=0.5, description="Base radius / spacing_m.")
    sharpness: float = Field(1.5, ge=0.5, le=4, description=(
        "Profile exponent: 1 a straight cone, > 1 a needle with a flared base."))


class Tubercles(Layer, _Lean):
    """Rounded granules or tubercles at Poisson-disc spacing: profile (1 - (r/R)^2)^roundness."""

    size_field = "spacing_m"

    spacing_m: float = Field(gt=0, description="Minimum distance between tubercle centres, m.")
    height_m: float = Field(gt=0, description="Mean tubercle height, m.")
    height_jitter: float = Field(0.2, ge=0, lt=1, description=(
        "Each tubercle's height is height_m * (1 + jitter * uniform(-1, 1))."))
    base: float = Field(0.45, gt=0, le=0.5, description="Base radius / spacing_m.")
    roundness: float = Field(1.0, ge=0.5, le=4, description=(
        "Profile exponent: 0.5 a hemisphere, 1 a paraboloid, 2 a smooth bell."))


class Cups(Layer, _Lean):
    """Polyp cups (corallites, calices) at Poisson-disc spacing: a mound of height rim_m with
    a pit of depth pit_m below the surface at its centre; leaning cups are tubular corallites
    opening towards the branch tip."""

    size_field = "spacing_m"

    spacing_m: float = Field(gt=0, description="Minimum distance between cup centres, m.")
    rim_m: float = Field(0.0, ge=0, description="Height of the cup's wall above the surface, m.")
    pit_m: float = Field(gt=0, description="Depth of the calice below the surface, m.")
    base: float = Field(0.4, gt=0, le=0.5, description="Outer radius / spacing_m.")
    pit: float = Field(0.5, gt=0, lt=1, description="Calice radius / outer radius.")
    height_jitter: float = Field(0.2, ge=0, lt=1, description=(
        "Each cup's rim and pit scale by (1 + jitter * uniform(-1, 1))."))


class Cells(Layer):
    """Cerioid corallites: polygonal calices sharing their walls (Voronoi cells of Poisson-disc
    centres), the wall crests at the surface and the calice floors depth_m below it."""

    size_field = "spacing_m"

    spacing_m: float = Field(gt=0, description="Minimum distance between calice centres "
                                               "(about the corallite diameter), m.")
    depth_m: float = Field(gt=0, description="Depth of the calice floor below the walls, m.")
    wall: float = Field(0.5, gt=0, le=1, description=(
        "Part of each calice's half-width taken by the sloping wall (the rest is floor)."))
    columella_m: float = Field(0.0, ge=0, description=(
        "Height of a central columella knob above the calice floor, m (0: none)."))


class Valleys(Layer):
    """Meandering valleys and walls (meandroid corals) from Gray-Scott reaction-diffusion in
    its labyrinth regime, scaled so that walls repeat every wavelength_m."""

    size_field = "wavelength_m"

    wavelength_m: float = Field(gt=0, description="Wall-to-wall distance across a valley, m.")
    depth_m: float = Field(gt=0, description="Wall crest to valley floor, m.")
    crest: float = Field(1.0, ge=0.25, le=4, description=(
        "Profile exponent: > 1 narrows the walls and widens the valleys, < 1 the opposite."))
    steps: int = Field(3000, ge=500, le=20000, description="Reaction-diffusion time steps.")


class Bumps(Layer):
    """Smooth random bumps (lobes, verrucae, a sponge's knobbly surface) from band-limited
    periodic noise whose dominant wavelength is size_m."""

    size_field = "size_m"

    size_m: float = Field(gt=0, description="Dominant distance between bumps, m.")
    height_m: float = Field(gt=0, description="Highest bump top to lowest trough, m.")
    elongation: float = Field(1.0, ge=0.1, le=50, description=(
        "Stretch along v (along the part): > 1 bumps become streaks along it."))


class Ridges(Bumps):
    """Sharp-crested ridges along the zero lines of band-limited noise (sponge ridges,
    gorgonian and seagrass striations); elongation > 1 runs them along the part."""

    sharpness: float = Field(2.0, ge=1, le=8, description=(
        "Crest profile exponent: higher makes narrower crests over wider troughs."))


class Scales(Layer):
    """Overlapping (imbricate) fish scales in staggered rows; each scale rises towards its
    free edge, which lies over the next scale."""

    size_field = "size_m"

    size_m: float = Field(gt=0, description="Distance between neighbouring scales, m.")
    height_m: float = Field(gt=0, description="Step at a scale's free edge, m.")
    free_edge: Literal["+v", "-v"] = Field("+v", description=(
        "Which way along the part the free (posterior) edges point."))


# The layer models by pattern name; SKIN_PATTERNS (patterns.py) has the same keys.
LAYERS: dict[str, type[Layer]] = {
    "spines": Spines,
    "tubercles": Tubercles,
    "cups": Cups,
    "cells": Cells,
    "valleys": Valleys,
    "bumps": Bumps,
    "ridges": Ridges,
    "scales": Scales,
}


class Albedo(_Strict):
    """The colour map: the species' material colour, darker in the relief's lows, mixed with
    a tip colour on its highs, with a faint periodic mottle."""

    color: str | None = Field(None, description="Base colour #rrggbb (default: "
                                                "material.color).")
    low: float = Field(0.65, ge=0, le=1, description="Brightness factor at the deepest lows.")
    tip_color: str | None = Field(None, description="Colour of the highs #rrggbb "
                                                    "(default: the base colour, paler).")
    tip_mix: float = Field(0.0, ge=0, le=1, description="How far the highest points go "
                                                        "towards tip_color.")
    mottle: float = Field(0.08, ge=0, le=0.5, description="Relative brightness variation.")
    mottle_m: float | None = Field(None, gt=0, description="Size of the mottle patches, m "
                                                           "(default: a quarter tile).")

    @field_validator("color", "tip_color")
    @classmethod
    def _hex(cls, value: str | None) -> str | None:
        return _colour(value)


class Skin(_Strict):
    resolution: int = Field(description="Pixels per side of the square maps (a power of two, "
                                        "32 to 4096).")
    tile_m: float = Field(gt=0, description="Metres of surface one tile spans along a part.")
    girth_m: float = Field(gt=0, description=(
        "Typical metres around a part on a representative individual: one unit of u."))
    albedo: Albedo = Field(default_factory=Albedo)
    spines: Spines | None = None
    tubercles: Tubercles | None = None
    cups: Cups | None = None
    cells: Cells | None = None
    valleys: Valleys | None = None
    bumps: Bumps | None = None
    ridges: Ridges | None = None
    scales: Scales | None = None

    @field_validator("resolution")
    @classmethod
    def _power_of_two(cls, value: int) -> int:
        if not (32 <= value <= 4096 and value & (value - 1) == 0):
            raise ValueError(f"expected a power of two from 32 to 4096 (got {value})")
        return value

    @property
    def uv_repeat(self) -> tuple[float, float]:
        """(ru, rv): a whole number of tiles around (so the u seam is continuous) and
        1 / tile_m tiles per metre along."""
        return float(max(1, round(self.girth_m / self.tile_m))), 1.0 / self.tile_m

    @property
    def tile_size(self) -> tuple[float, float]:
        """Metres (across, along) one tile spans on a representative individual."""
        return self.girth_m / self.uv_repeat[0], self.tile_m

    def layers(self) -> list[tuple[str, Layer]]:
        """The layers present, in registry order."""
        return [(name, getattr(self, name)) for name in LAYERS if getattr(self, name)]

    @field_validator(*LAYERS, mode="after")
    @classmethod
    def _fits(cls, layer: Layer | None, info) -> Layer | None:
        """A layer's features must repeat at least 4 times per tile (Poisson-disc grids and
        spectra need room) and span at least MIN_FEATURE_PX pixels (or they alias)."""
        fields = ("resolution", "tile_m", "girth_m")
        if layer is None or any(k not in info.data for k in fields):
            return layer  # an invalid resolution or tile has its own error
        resolution, tile_m, girth_m = (info.data[k] for k in fields)
        across, along = girth_m / max(1, round(girth_m / tile_m)), tile_m
        pixel = max(across, along) / resolution
        size, key = layer.feature_m(), layer.size_field
        if 4 * size > min(across, along) + 1e-12:
            raise ValueError(f"{key} = {size:g} m does not fit 4 times in the tile "
                             f"({across:.4g} x {along:.4g} m); raise tile_m or lower {key}")
        if size < MIN_FEATURE_PX * pixel:
            raise ValueError(f"{key} = {size:g} m is under {MIN_FEATURE_PX} pixels of the map "
                             f"({pixel:.3g} m each); raise resolution or lower tile_m")
        return layer


class _SpeciesSkin(BaseModel):
    """A species file seen only for its skin (the other sections are the species schema's)."""

    model_config = ConfigDict(extra="ignore")
    skin: Skin


def load_skin(path: str | Path) -> Skin:
    """The skin section of a species file; errors as 'file:line: skin.field: ...'."""
    from reefcli.io.yamlfile import load_model

    return load_model(path, _SpeciesSkin).skin


def skin_section(species, source: str | Path | None = None) -> Skin:
    """Validate ``species.skin``. With the file it came from, errors give its line; without,
    they name ``<id>.yaml`` (the species schema makes the id the file's name)."""
    try:
        return Skin.model_validate(species.skin)
    except ValidationError as exc:
        if source is not None and Path(source).is_file():
            load_skin(source)  # the same validation, raising with the file and line
        from reefcli.io.yamlfile import describe_error

        errors = sorted(exc.errors(include_url=False),
                        key=lambda e: e["type"] != "extra_forbidden")
        first = dict(errors[0], loc=("skin", *errors[0]["loc"]))
        more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
        where = source or f"{species.id}.yaml"
        raise ReefError(f"{where}: {describe_error(first, _SpeciesSkin)}{more}") from None

