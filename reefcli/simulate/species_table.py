"""The species' parameters as arrays indexed by species, for the vectorised model step."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from reefcli.errors import ReefError
from reefcli.species.schema import Species

LAYERS = {"benthic": 0, "mobile": 1, "substrate": 2}  # kernels.BENTHIC, MOBILE, SUBSTRATE


@dataclass(frozen=True)
class SpeciesTable:
    """Per-species parameters as arrays indexed by species index, for vectorised lookups."""

    ids: list[str]
    rate: np.ndarray
    max_radius: np.ndarray
    recruit_radius: np.ndarray
    min_radius: np.ndarray
    lifespan: np.ndarray
    mortality: np.ndarray
    fecundity: np.ndarray
    maturity: np.ndarray
    dispersal: np.ndarray
    supply: np.ndarray
    strength: np.ndarray
    layer: np.ndarray
    host: np.ndarray  # species index of each species' host, -1 for none
    host_reach: np.ndarray  # host_distance_m (0 for none)
    host_capacity: np.ndarray  # most guests per host individual (a huge number: no limit)

    @property
    def hosted(self) -> bool:
        return bool(np.any(self.host >= 0))

    @property
    def is_host(self) -> np.ndarray:
        """Per species: does any species live on it."""
        out = np.zeros(len(self.ids), dtype=bool)
        out[self.host[self.host >= 0]] = True
        return out

    @classmethod
    def from_species(cls, species: list[Species]) -> SpeciesTable:
        def col(attr):
            return np.array([getattr(s.ecology, attr) for s in species], dtype=np.float64)

        ids = [s.id for s in species]
        for s in species:
            if s.ecology.host is not None and s.ecology.host not in ids:
                raise ReefError(f"{s.id}: ecology.host: host species {s.ecology.host!r} is not "
                                f"among the simulated species ({', '.join(ids)})")
        return cls(
            ids=[s.id for s in species],
            rate=col("growth_rate_m_per_year"), max_radius=col("max_radius_m"),
            recruit_radius=col("recruit_radius_m"), min_radius=col("min_radius_m"),
            lifespan=col("lifespan_years"), mortality=col("mortality_per_year"),
            fecundity=col("recruitment_rate_per_year"), maturity=col("maturity_years"),
            dispersal=col("dispersal_m"), supply=col("larval_supply_per_ha_year"),
            strength=col("competitive_strength"),
            layer=np.array([LAYERS[s.ecology.layer] for s in species], dtype=np.int8),
            host=np.array([ids.index(s.ecology.host) if s.ecology.host else -1
                           for s in species], dtype=np.int64),
            host_reach=np.array([s.ecology.host_distance_m or 0.0 for s in species]),
            host_capacity=np.array([s.ecology.host_capacity or 2**40 for s in species],
                                   dtype=np.int64))
