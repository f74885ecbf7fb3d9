"""The bake stage's archives (docs/formats.md): bake/tips.npz (the tip atlas),
bake/instances.npz (every tip instance in world space) and bake/batches.npz (the draw
batches, reefcli/formats/batches.py), plain-array .npz files, plus the stage's USD layer."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from reefcli.errors import ReefError
from reefcli.io.npz import read_npz, write_npz

ARCHIVES = {"tips": "bake/tips.npz", "instances": "bake/instances.npz",
            "batches": "bake/batches.npz"}
OUTPUTS = {**ARCHIVES, "layer": "layers/bake.usdc"}


def read_archive(path: Path) -> dict[str, np.ndarray]:
    """Every array of a bake archive, or an error saying which stage writes it."""
    if not Path(path).is_file():
        raise ReefError(f"{path}: missing (run `reefcli bake` first)")
    return read_npz(path, "bake")


def write_archive(path: Path, arrays: dict[str, np.ndarray]) -> None:
    write_npz(path, arrays)
