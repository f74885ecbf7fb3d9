"""population.npz and population.csv: the simulated population, a structure of arrays with
one entry per living individual (docs/formats.md)."""

from __future__ import annotations

import io
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from reefcli.errors import ReefError
from reefcli.io.npz import write_npz

_DTYPES = {
    "id": np.int64,
    "species": np.int16,  # index into the simulation's species list
    "x": np.float64,
    "y": np.float64,
    "radius": np.float64,
    "age": np.int32,  # growth steps lived
    "growth": np.float32,  # the site's growth factor for this species here, in [-1, 1]
    "vigor": np.float32,  # running mean of realised relative growth, in [0, 1]
    "yaw": np.float32,  # orientation about the up axis, radians (drawn at birth)
}


@dataclass
class Population:
    id: np.ndarray
    species: np.ndarray
    x: np.ndarray
    y: np.ndarray
    radius: np.ndarray
    age: np.ndarray
    growth: np.ndarray
    vigor: np.ndarray
    yaw: np.ndarray

    @classmethod
    def empty(cls) -> Population:
        return cls(**{name: np.empty(0, dtype=dt) for name, dt in _DTYPES.items()})

    @classmethod
    def from_arrays(cls, **arrays) -> Population:
        n = len(arrays["x"])
        out = {}
        for name, dt in _DTYPES.items():
            a = np.asarray(arrays[name], dtype=dt)
            out[name] = np.broadcast_to(a, (n,)).copy() if a.ndim == 0 else a
        return cls(**out)

    def __len__(self) -> int:
        return len(self.id)

    def arrays(self) -> dict[str, np.ndarray]:
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def select(self, mask_or_index) -> Population:
        return Population(**{k: v[mask_or_index] for k, v in self.arrays().items()})

    def extend(self, other: Population) -> Population:
        return Population(**{k: np.concatenate([v, getattr(other, k)])
                             for k, v in self.arrays().items()})

    def sorted_by_id(self) -> Population:
        return self.select(np.argsort(self.id, kind="stable"))


CSV_COLUMNS = ("id", "species", "x", "y", "z", "radius", "vigor", "age", "growth")
POPULATION_NPZ = "population.npz"
POPULATION_CSV = "population.csv"


def population_csv(pop: Population, species_ids: list[str], z: np.ndarray) -> bytes:
    """population.csv, fixed decimals so the same population gives the same bytes."""
    out = io.StringIO()
    out.write(",".join(CSV_COLUMNS) + "\n")
    names = np.array(species_ids, dtype=object)[pop.species.astype(np.int64)]
    rows = zip(pop.id.tolist(), names.tolist(), pop.x.tolist(), pop.y.tolist(), z.tolist(),
               pop.radius.tolist(), pop.vigor.tolist(), pop.age.tolist(), pop.growth.tolist(),
               strict=True)
    out.writelines(f"{i},{s},{x:.4f},{y:.4f},{zz:.4f},{r:.5f},{v:.4f},{a},{g:.4f}\n"
                   for i, s, x, y, zz, r, v, a, g in rows)
    return out.getvalue().encode("ascii")


def write_population(path: Path, pop: Population, species_ids: list[str], z: np.ndarray
                     ) -> None:
    """The population in numpy form for later stages (no pickles: plain arrays only)."""
    write_npz(path, {"z": z, "species_ids": np.array(species_ids, dtype="U64"),
                        **pop.arrays()})


@dataclass(frozen=True)
class PopulationFile:
    """population.npz as read: the population, its species order, the seabed z of each."""

    pop: Population
    species_ids: list[str]
    z: np.ndarray

    def __iter__(self):  # pop, species_ids, z = read_population(path)
        return iter((self.pop, self.species_ids, self.z))


def read_population(path: Path) -> PopulationFile:
    import re

    from reefcli.io.npz import damaged_as

    with damaged_as(path, "simulate"), np.load(path, allow_pickle=False) as data:
        pop = Population.from_arrays(**{k: data[k] for k in Population.empty().arrays()})
        read = PopulationFile(pop, [str(s) for s in data["species_ids"]], data["z"])
    # A hand-edited or foreign file: ids that could name a path, values no simulation makes.
    problem = next((f"species id {s!r}" for s in read.species_ids
                    if not re.fullmatch(r"[a-z][a-z0-9_]*", s)), None)
    if problem is None and len(pop.radius):
        if not (np.all(np.isfinite(pop.radius)) and np.all(pop.radius > 0)
                and np.all(np.isfinite(pop.x)) and np.all(np.isfinite(pop.y))):
            problem = "a radius or position that is not a finite positive number"
        elif pop.species.min() < 0 or pop.species.max() >= len(read.species_ids):
            problem = "a species index outside its species list"
    if problem:
        raise ReefError(f"{path}: damaged or not a reefcli file ({problem}); re-run "
                        f"`reefcli simulate`")
    return read
