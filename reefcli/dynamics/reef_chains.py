"""A baked workspace's soft parts as one ChainSet: the decoded control chains of every
individual of a soft species (its ``dynamics`` section, or its grammar's defaults), posed in
the world like its base mesh (scaled, turned by its yaw about +z, on the seabed), with the
physical parameters of its species and the ambient surge where it stands.

    baked = load_baked(work)
    soft = reef_chains(baked, region=(x0, y0, x1, y1))
    soft.chains     # the ChainSet
    soft.owner[c]   # the population index of chain c's individual
    soft.anchor[c]  # a soft tip's chain: its tip anchor among its variant's (-1: a branch)

The surge at an individual: the simulate stage's near-bed orbital velocity there
(environment.exr), along the site's wave direction, scaled by 1 - shelter, in phase with the
wave travelling across the reef (k from linear wave theory at that depth).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from reefcli.dynamics.schema import dynamics_section
from reefcli.dynamics.solver import ChainSet, fit_contact
from reefcli.dynamics.surge import surge_velocity


def travel_deg(direction_from_deg: float) -> float:
    """The site's wave direction (where waves come from, clockwise from +y) as the angle
    they travel along, from +x towards +y."""
    d = math.radians(direction_from_deg)
    return math.degrees(math.atan2(-math.cos(d), -math.sin(d)))


@dataclass
class ReefChains:
    chains: ChainSet
    owner: np.ndarray  # (c,) population index of each chain's individual
    anchor: np.ndarray  # (c,) tip chains: the tip anchor's index in the variant; -1: a branch
    height: np.ndarray  # (c,) the chain's tip above its individual's base (m, posed)
    period_s: float  # the site's wave period

    def __iter__(self):  # chains, owner = reef_chains(...)
        return iter((self.chains, self.owner))


def tip_anchors(arrays: dict, variant: int, chains: list[int]) -> list[int]:
    """For each chain of ``variant``, the index of the tip anchor it starts at among the
    variant's anchors (a tentacle's chain runs along its tip from the anchor), or -1."""
    toff = np.asarray(arrays["tip_offsets"], np.int64)
    tips = np.asarray(arrays["tip_position"], np.float32)[toff[variant]:toff[variant + 1]]
    at = {p.tobytes(): k for k, p in enumerate(tips)}
    kind = np.asarray(arrays["chain_kind"])
    pts = np.asarray(arrays["chain_points"], np.float32)
    off = np.asarray(arrays["chain_offsets"], np.int64)
    return [at.get(pts[off[c]].tobytes(), -1) if kind[c] == 1 else -1 for c in chains]


def reef_chains(baked, region: tuple[float, float, float, float] | None = None,
                individuals: np.ndarray | None = None, first_branch: bool = False
                ) -> ReefChains:
    """The soft chains; ``region`` (x0, y0, x1, y1 metres) or ``individuals`` (population
    indices) limit which individuals move; default all soft ones. ``first_branch``: only
    the first branch chain of each (an individual's sway, without its every twig)."""
    from reefcli.ecology.waves import wavenumber
    from reefcli.formats.environment import read_environment
    from reefcli.site import resolve_site

    ws = baked.ws
    site, _path = resolve_site(str(ws.path("inputs", "site.yaml")))
    period, heading = site.waves.period_s, travel_deg(site.waves.direction_deg)
    env = read_environment(ws.path("environment.exr"))
    u_map = np.nan_to_num(env.get("orbital_velocity", np.zeros_like(baked.depth)))
    pop = baked.pop
    chains, owner, params, amps, phases, anchor, height = [], [], [], [], [], [], []
    for sp in baked.species:
        arrays = baked.decoded.get(sp.id)
        if arrays is None or not len(arrays.get("chain_variant", ())):
            continue
        dyn = dynamics_section(sp, ws.species_source(sp.id))
        if not dyn.soft:
            continue
        members = baked.individuals(sp.id)
        keep = np.ones(len(members), bool)
        if region is not None:
            x0, y0, x1, y1 = region
            keep &= (pop.x[members] >= x0) & (pop.x[members] <= x1) \
                & (pop.y[members] >= y0) & (pop.y[members] <= y1)
        if individuals is not None:
            keep &= np.isin(members, individuals)
        off = np.asarray(arrays["chain_offsets"], np.int64)
        pts = np.asarray(arrays["chain_points"], np.float64)
        by_variant: dict[int, list[int]] = {}
        for c, v in enumerate(np.asarray(arrays["chain_variant"]).tolist()):
            by_variant.setdefault(int(v), []).append(c)
        anchors = {v: tip_anchors(arrays, v, cs) for v, cs in by_variant.items()}
        if first_branch:
            by_variant = {v: [c for c, a in zip(cs, anchors[v], strict=True) if a < 0][:1]
                          for v, cs in by_variant.items()}
            anchors = {v: [-1] * len(cs) for v, cs in by_variant.items()}
        for k in np.flatnonzero(keep).tolist():
            i = int(members[k])
            variant, scale = int(arrays["variant"][k]), float(arrays["scale"][k])
            mine = by_variant.get(variant, [])
            if not mine:
                continue
            cos, sin = math.cos(float(pop.yaw[i])), math.sin(float(pop.yaw[i]))
            turn = np.array([[cos, -sin, 0.0], [sin, cos, 0.0], [0.0, 0.0, 1.0]])
            base = np.array([pop.x[i], pop.y[i], baked.z[i]])
            r, cc = _cell(baked, pop.x[i], pop.y[i], u_map.shape)
            depth = max(float(np.nan_to_num(baked.depth[r, cc], nan=0.5)), 0.1)
            amp = surge_velocity(float(u_map[r, cc]), heading, dyn.shelter)
            k_wave = float(wavenumber(depth, period))
            h = math.radians(heading)
            phase = -k_wave * (pop.x[i] * math.cos(h) + pop.y[i] * math.sin(h))
            for c, a in zip(mine, anchors[variant], strict=True):
                chains.append(pts[off[c]:off[c + 1]] * scale @ turn.T + base)
                anchor.append(a)
                height.append(float(pts[off[c + 1] - 1, 2]) * scale)
                owner.append(i)  # the individual is the chain's collision cluster
                params.append((dyn, scale))
                amps.append(amp)
                phases.append(phase)
    if not chains:
        return ReefChains(ChainSet.from_chains([]), np.zeros(0, np.int64),
                          np.zeros(0, np.int64), np.zeros(0), period)
    dyn_rows = [(d.stiffness, d.bending, d.friction, d.point_mass_kg, d.buoyancy,
                 d.contact_m * s) for d, s in params]
    k1, kb, k3, mass, buoy, contact = (np.array(col) for col in zip(*dyn_rows, strict=True))
    owner = np.array(owner, np.int64)
    out = ChainSet.from_chains(chains, owner, k1=k1, kb=kb, k3=k3, mass=mass,
                               buoyancy=buoy, contact=contact, surge_amp=np.array(amps),
                               surge_phase=np.array(phases))
    fit_contact(out)  # no contacts in the rest pose
    return ReefChains(out, owner, np.array(anchor, np.int64), np.array(height), period)


def _cell(baked, x: float, y: float, shape) -> tuple[int, int]:
    rows, cols = shape
    size = baked.pixel_size
    return (int(min(max(y // size, 0), rows - 1)), int(min(max(x // size, 0), cols - 1)))
