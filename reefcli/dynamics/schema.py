"""The ``dynamics`` section of a species file: how its soft parts move. Optional: a species
without one takes the defaults of its grammar (``GRAMMAR_DEFAULTS``), and a grammar without
defaults has no soft parts (its chains stay still: corals, sponges, sea stars, urchins).

```yaml
dynamics:
  soft: true              # its control chains move
  stiffness: 40.0         # k1, N/m: the spring between neighbouring points (eq. 1)
  bending: 4.0            # kb, N/m: the pull toward the rest pose
  friction: 0.05          # k3, N s/m: against the water (eq. 3)
  point_mass_kg: 0.001    # per control point, with the water it carries
  buoyancy: 0.0           # m/s^2 upward (0: neutrally buoyant)
  contact_m: 0.004        # points of one individual keep this far apart
  shelter: 0.0            # 0..1: how much of the ambient surge the colony shields
```

Values are for a part of scale 1 (the decoded representative); an instance's chains scale
with it. Errors name the file, line and field like every species error.
"""

from __future__ import annotations

from pathlib import Path

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from reefcli.errors import ReefError
from reefcli.io.fields import StrictModel


class Dynamics(StrictModel):

    soft: bool = Field(False, description="Whether the species' control chains move.")
    stiffness: float = Field(40.0, gt=0, le=1e5, description="k1, N/m (eq. 1).")
    bending: float = Field(4.0, ge=0, le=1e5, description="kb, N/m: pull to the rest pose.")
    friction: float = Field(0.05, ge=0, le=1e3, description="k3, N s/m (eq. 3).")
    point_mass_kg: float = Field(1e-3, gt=0, le=10.0, description="Per control point.")
    buoyancy: float = Field(0.0, ge=-20.0, le=20.0, description="Upward, m/s^2.")
    contact_m: float = Field(0.004, ge=0, le=1.0, description="Contact distance, metres.")
    shelter: float = Field(0.0, ge=0, le=1, description="Share of the surge shielded.")


# Soft parts by grammar: tentacles (actiniaria), blades and segments (algae, seagrass),
# twigs (gorgonian sea fans, stiffer), pulsing polyp stalks (xenia).
GRAMMAR_DEFAULTS: dict[str, dict] = {
    # A tentacle segment (about 3 x 7 mm) drags 0.5 rho Cd A u, about 0.012 N per m/s near
    # 1 m/s: so the friction. Bending holds it within about 40 degrees in a 1 m/s surge.
    "actiniaria": {"soft": True, "stiffness": 30.0, "bending": 6.0, "friction": 0.012,
                   "point_mass_kg": 5e-4, "contact_m": 0.004},
    "algae": {"soft": True, "stiffness": 60.0, "bending": 1.5, "friction": 0.04,
              "point_mass_kg": 4e-4, "buoyancy": 0.3, "contact_m": 0.003},
    "gorgonian": {"soft": True, "stiffness": 200.0, "bending": 25.0, "friction": 0.08,
                  "point_mass_kg": 2e-3, "contact_m": 0.005},
    "xenia": {"soft": True, "stiffness": 40.0, "bending": 3.0, "friction": 0.05,
              "point_mass_kg": 3e-4, "contact_m": 0.003},
}


class _SpeciesDynamics(BaseModel):
    """A species file seen only for its dynamics section."""

    model_config = ConfigDict(extra="ignore")
    dynamics: Dynamics


def dynamics_section(species, source: str | Path | None = None) -> Dynamics:
    """``species.dynamics`` over its grammar's defaults, validated. With the file it came
    from, an error gives its line."""
    grammar = dict(species.shape).get("grammar")
    values = {**GRAMMAR_DEFAULTS.get(grammar, {}), **dict(species.dynamics)}
    try:
        return Dynamics.model_validate(values)
    except ValidationError as exc:
        from reefcli.io.yamlfile import describe_error, load_model

        if source is not None and Path(source).is_file():
            load_model(source, _SpeciesDynamics)  # the same check, raising with file:line
        errors = sorted(exc.errors(include_url=False),
                        key=lambda e: e["type"] != "extra_forbidden")
        first = dict(errors[0], loc=("dynamics", *errors[0]["loc"]))
        more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
        raise ReefError(f"{source or f'{species.id}.yaml'}: "
                        f"{describe_error(first, _SpeciesDynamics)}{more}") from None
