"""The base of every input file's pydantic models: unknown keys are errors, values keep their
YAML type (``true`` is not the number 1, ``"3"`` is not 3), and every number is finite and
within ``LARGEST`` unless its field says tighter. A value of ``.inf`` or ``1e300`` would pass
``gt=0`` and come back later as NaN maps, 1e270 m radii or a failed allocation."""

from __future__ import annotations

import math

from pydantic import BaseModel, ConfigDict, field_validator

LARGEST = 1e9  # no length, rate, count or period of a reef comes near it


class StrictModel(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)

    @field_validator("*", mode="after")
    @classmethod
    def _bounded(cls, value):
        if isinstance(value, int | float) and not isinstance(value, bool):
            if not math.isfinite(value) or abs(value) > LARGEST:
                raise ValueError(f"expected a number within +-{LARGEST:g} (got {value!r})")
        return value
