"""A baked reef's fish as a School (reefcli/dynamics/fish.py): every individual of a fish
species (grammar ``fish``) starts where the simulation left it, a hosted one (its species'
``ecology.host``, an anemonefish) kept to the nearest host individual within its reach; the
other individuals are the corals' cylinders the fish keep out of (radius, and the top of
their posed base mesh).

    school, fish = reef_school(baked, seed=1)   # fish[k]: population index of agent k
"""

from __future__ import annotations

import numpy as np

from reefcli.dynamics.fish import FishParams, School

FISH_GRAMMARS = ("fish",)


def coral_cylinders(baked) -> tuple[np.ndarray, np.ndarray]:
    """(K, 4) x, y, radius, top z of every individual that is not a fish, and their
    population indices."""
    pop = baked.pop
    rows, index = [], []
    for sp in baked.species:
        if dict(sp.shape).get("grammar") in FISH_GRAMMARS:
            continue
        members = baked.individuals(sp.id)
        arrays = baked.decoded.get(sp.id)
        if arrays is None or not len(members):
            continue
        poff = np.asarray(arrays["point_offsets"], np.int64)
        pts = np.asarray(arrays["points"], np.float64)
        top = np.maximum.reduceat(pts[:, 2], poff[:-1]) if len(pts) else np.zeros(1)
        height = top[np.asarray(arrays["variant"], np.int64)] * np.asarray(arrays["scale"])
        rows.append(np.column_stack([pop.x[members], pop.y[members], pop.radius[members],
                                     baked.z[members] + height]))
        index.append(members)
    if not rows:
        return np.zeros((0, 4)), np.zeros(0, np.int64)
    return np.concatenate(rows), np.concatenate(index)


def reef_school(baked, seed: int = 0) -> tuple[School, np.ndarray]:
    pop = baked.pop
    coral, coral_index = coral_cylinders(baked)
    start, params, host, group, fish = [], [], [], [], []
    for g, sp in enumerate(baked.species):
        if dict(sp.shape).get("grammar") not in FISH_GRAMMARS:
            continue
        members = baked.individuals(sp.id)
        hosts = np.zeros(0, np.int64)
        if sp.ecology.host is not None and sp.ecology.host in baked.species_ids:
            mine = np.isin(coral_index, baked.individuals(sp.ecology.host))
            hosts = np.flatnonzero(mine)
        reach = float(sp.ecology.host_distance_m or 0.0)
        for i in members.tolist():
            k = -1
            if len(hosts):
                d = np.hypot(coral[hosts, 0] - pop.x[i], coral[hosts, 1] - pop.y[i])
                best = int(np.argmin(d))
                if d[best] <= coral[hosts[best], 2] + max(reach, 0.5):
                    k = int(hosts[best])
            size = max(float(pop.radius[i]), 0.01)
            home = coral[k, 2] + reach if k >= 0 else 0.5
            params.append(FishParams(speed=(2 * size, 12 * size), separation=3 * size,
                                     clearance=max(size, 0.05), home_radius=home))
            z = coral[k, 3] + size if k >= 0 else baked.z[i] + 0.3
            start.append((pop.x[i], pop.y[i], z))
            host.append(k)
            group.append(g)
            fish.append(i)
    school = School(np.array(start, np.float64).reshape(-1, 3), params, baked.depth,
                    baked.pixel_size, coral, group=np.array(group, np.int64),
                    host=np.array(host, np.int64), seed=seed)
    return school, np.array(fish, np.int64)
