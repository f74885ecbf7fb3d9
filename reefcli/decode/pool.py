"""Which individuals get their own mesh.

A species of n individuals gets k = min(variants, n) prototype variants (default 256, or n
with --unique). Individuals are sorted by radius (then id) and split into k groups of
consecutive sizes; each group's median individual is decoded as its variant, and every
member is drawn with that mesh scaled by r / r_representative -- within a group radii are
close, so the scale stays near 1 and detail that depends on size stays right. Variants also
differ by seed, vigor and age, and every instance has its own yaw, so no clone shows at a
glance. Individuals marked ``own`` (those near a named view: decode/run.py) are left out of the
groups and each decodes from its own seed, so no two near the eye share a mesh.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Plan:
    representatives: np.ndarray  # (k,) index into the species' individuals
    variant: np.ndarray  # (n,) variant index of each individual
    scale: np.ndarray  # (n,) r / r_representative


def plan(radius: np.ndarray, ids: np.ndarray, variants: int | None,
         own: np.ndarray | None = None) -> Plan:
    """Variants ``0 .. k-1`` for the groups of the individuals not ``own`` (k as above),
    then one variant each, in their order, for the ``own`` individuals (scale 1)."""
    n = len(radius)
    if n == 0:
        return Plan(np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, np.float32))
    own = np.zeros(n, bool) if own is None else np.asarray(own, bool)
    rest, mine = np.flatnonzero(~own), np.flatnonzero(own)
    k = len(rest) if variants is None else min(max(1, int(variants)), len(rest))
    order = rest[np.lexsort((ids[rest], radius[rest]))]
    groups = (np.array_split(order, k) if k else []) + [mine[i:i + 1] for i in range(len(mine))]
    reps = np.array([g[len(g) // 2] for g in groups], dtype=np.int64)
    variant = np.empty(n, dtype=np.int64)
    for v, g in enumerate(groups):
        variant[g] = v
    scale = (radius / radius[reps][variant]).astype(np.float32)
    return Plan(reps, variant, scale)
