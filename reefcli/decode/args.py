"""What a decode is asked for: light to import, so a build decides whether to decode
without loading the stage."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

DEFAULT_VARIANTS = 256  # prototype variants per species (reefcli/decode/pool.py)
UNIQUE_WITHIN_M = 15.0  # individuals this close to a named view decode from their own seed


@dataclass
class DecodeArgs:
    work: Path
    species: list[str] | None = None
    variants: int | None = DEFAULT_VARIANTS
    unique: bool = False
    # Individuals within this many metres (horizontally) of a named view of WORK/views.json
    # get meshes of their own: no clone stands near the eye. 0: none.
    unique_within_m: float = UNIQUE_WITHIN_M
    jobs: int = 0  # 0: one per core
    sheet: bool = False
    grammars: Path | None = None
    # Keep a species' prototypes from the last decode when its inputs are the same (its
    # individuals, shape section and grammar, the variants and the seed): see fingerprint().
    reuse: bool = False
