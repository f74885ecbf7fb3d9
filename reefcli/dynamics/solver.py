"""The soft branches in motion: a ChainSet (control chains in world space with their
physical parameters) and the Solver that steps it (reefcli/dynamics/kernels.py).

    chains = ChainSet.from_chains([points_a, points_b], cluster=[0, 0], k1=40.0, ...)
    solver = Solver(chains, period_s=10.0)
    solver.run_to(2.5)                  # the state at t = 2.5 s, whatever ran before
    solver.x                            # (N, 3) positions

Time advances in fixed substeps of ``solver.h`` (semi-implicit Euler, "euler": at most
``max_step(chains)``; "xpbd": any step, a frame by default), so the state
at a time is the same however it was reached: ``run_to`` goes back to t = 0 (or the last
checkpoint at or before t) when asked for an earlier time. Flow sources (fish) are given per
substep by a callable of the time, so they too are a pure function of t.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from reefcli.errors import ReefError

SAFETY = 0.5  # of the stability limit of semi-implicit Euler
COLLISION_ITERATIONS = 4  # passes per substep while contacts remain
NO_SOURCES = (np.zeros((0, 3)), np.zeros(0), np.zeros(0))

Sources = Callable[[float], tuple[np.ndarray, np.ndarray, np.ndarray]]


@dataclass
class ChainSet:
    """Chains of control points, root first, stored one after another."""

    rest: np.ndarray  # (N, 3) rest positions, world metres
    chain_start: np.ndarray  # (c + 1,) first point of each chain
    cluster: np.ndarray  # (N,) the individual of each point (collisions stay inside one);
    # a cluster's chains are stored together
    k1: np.ndarray  # (N,) spring to the parent, N/m (eq. 1)
    kb: np.ndarray  # (N,) pull toward the rest pose, N/m
    k3: np.ndarray  # (N,) friction against the water, N s/m (eq. 3)
    mass: np.ndarray  # (N,) kg
    buoyancy: np.ndarray  # (N,) net upward acceleration, m/s^2 (0: neutral)
    contact: np.ndarray  # (N,) contact distance, m
    surge_amp: np.ndarray  # (N, 3) amplitude of the ambient surge's velocity there, m/s
    surge_phase: np.ndarray  # (N,) its phase, radians
    length: np.ndarray = field(init=False)  # (N,) rest distance to the parent (0 at roots)
    chain_of: np.ndarray = field(init=False)  # (N,) chain of each point
    pinned: np.ndarray = field(init=False)  # (N,) roots
    cluster_start: np.ndarray = field(init=False)  # first point of each cluster

    def __post_init__(self):
        n = len(self.rest)
        self.rest = np.ascontiguousarray(self.rest, np.float64)
        self.chain_start = np.asarray(self.chain_start, np.int64)
        if self.chain_start[0] != 0 or self.chain_start[-1] != n or np.any(
                np.diff(self.chain_start) < 1):
            raise ReefError(f"chains: chain_start must rise from 0 to {n} (the points)")
        for name in ("cluster", "k1", "kb", "k3", "mass", "buoyancy", "contact",
                     "surge_phase"):
            a = np.ascontiguousarray(getattr(self, name),
                                     np.int64 if name == "cluster" else np.float64)
            if a.shape != (n,):
                raise ReefError(f"chains: {name} must have one value per point ({n})")
            setattr(self, name, a)
        if np.any(self.mass <= 0) or np.any(self.k1 < 0) or np.any(self.kb < 0) \
                or np.any(self.k3 < 0) or np.any(self.contact < 0):
            raise ReefError("chains: mass must be > 0 and k1, kb, k3, contact >= 0")
        self.surge_amp = np.ascontiguousarray(np.broadcast_to(self.surge_amp, (n, 3)),
                                              np.float64)
        heads = np.flatnonzero(np.r_[True, self.cluster[1:] != self.cluster[:-1]]) if n \
            else np.zeros(0, np.int64)
        if len(np.unique(self.cluster)) != len(heads):
            raise ReefError("chains: the chains of one cluster must be stored together")
        self.cluster_start = np.r_[heads, n].astype(np.int64)
        self.chain_of = np.repeat(np.arange(len(self.chain_start) - 1),
                                  np.diff(self.chain_start))
        self.pinned = np.zeros(n, np.bool_)
        self.pinned[self.chain_start[:-1]] = True
        d = np.zeros(n)
        inner = ~self.pinned
        d[inner] = np.linalg.norm(self.rest[inner] - self.rest[np.flatnonzero(inner) - 1],
                                  axis=1)
        self.length = d

    def __len__(self) -> int:
        return len(self.rest)

    @classmethod
    def from_chains(cls, chains: list[np.ndarray], cluster=None, *, k1=40.0, kb=4.0,
                    k3=0.05, mass=1e-3, buoyancy=0.0, contact=0.0, surge_amp=(0.0, 0.0, 0.0),
                    surge_phase=0.0) -> ChainSet:
        """Chains from a list of (n_i, 3) point arrays; every parameter a scalar, one value
        per chain, or one per point."""
        counts = np.array([len(c) for c in chains], np.int64)
        start = np.concatenate([[0], np.cumsum(counts)])
        n = int(start[-1])

        def per_point(value, width=None):
            a = np.asarray(value, np.float64)
            if width is None:
                if a.ndim == 0:
                    return np.full(n, float(a))
                return np.repeat(a, counts) if len(a) == len(chains) else a
            if a.ndim == 1:
                return np.tile(a, (n, 1))
            return np.repeat(a, counts, axis=0) if len(a) == len(chains) else a

        cluster = np.arange(len(chains)) if cluster is None else np.asarray(cluster)
        return cls(np.concatenate(chains) if chains else np.zeros((0, 3)), start,
                   np.repeat(cluster, counts), per_point(k1), per_point(kb), per_point(k3),
                   per_point(mass), per_point(buoyancy), per_point(contact),
                   per_point(surge_amp, 3), per_point(surge_phase))


def max_step(chains: ChainSet) -> float:
    """The largest substep that keeps semi-implicit Euler stable for every point, with a
    margin (SAFETY): below 2 / omega for the stiffest mode (a point between two links, each
    a spring and a rest-pose pull: omega^2 = 4 (k1 + kb) / m) and below m / k3 for the
    friction."""
    if not len(chains):
        return 1.0
    omega2 = 4.0 * (chains.k1 + chains.kb) / chains.mass
    limit = np.full(len(chains), np.inf)
    stiff = omega2 > 0
    limit[stiff] = 2.0 / np.sqrt(omega2[stiff])
    damped = chains.k3 > 0
    limit[damped] = np.minimum(limit[damped], chains.mass[damped] / chains.k3[damped])
    return float(SAFETY * limit.min()) if np.isfinite(limit.min()) else 1.0


# Integrators by name: "euler" (semi-implicit Euler, substeps under max_step) and "xpbd"
# (position-based, stable at any step: frame-sized steps, XPBD_STEP by default).
INTEGRATORS = ("euler", "xpbd")
XPBD_STEP = 1.0 / 60.0
XPBD_ITERATIONS = 4


class Solver:
    def __init__(self, chains: ChainSet, *, period_s: float = 10.0,
                 current=(0.0, 0.0, 0.0), h: float | None = None,
                 sources: Sources | None = None, collisions: bool = True,
                 checkpoint_every: int = 0, method: str = "euler",
                 iterations: int = XPBD_ITERATIONS):
        if not period_s > 0:
            raise ReefError(f"dynamics: wave period {period_s} s must be > 0")
        if method not in INTEGRATORS:
            raise ReefError(f"dynamics: integrator {method!r}: expected one of "
                            f"{', '.join(INTEGRATORS)}")
        if h is not None and not h > 0:
            raise ReefError(f"dynamics: time step {h} s must be > 0")
        self.chains = chains
        self.method, self.iterations = method, int(iterations)
        if method == "euler":
            limit = max_step(chains)
            if h is not None and h > limit * (1 + 1e-12):
                raise ReefError(f"dynamics: time step {h:g} s is over the stable limit "
                                f"{limit:g} s for these chains' stiffness and mass")
            self.h = float(h if h is not None else limit)
        else:
            self.h = float(h if h is not None else XPBD_STEP)
        self.omega = 2.0 * math.pi / period_s
        self.current = np.asarray(current, np.float64)
        self.sources = sources
        self.collisions = collisions
        self.checkpoint_every = int(checkpoint_every)
        self.checkpoints: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        # Flow sources farther from every chain than their radius are dropped before the
        # step: a reef's fish swim everywhere, a region's chains are in one place.
        reach = np.bincount(chains.chain_of, chains.length).max(initial=0.0) * 1.2
        self._box = ((chains.rest.min(0) - reach, chains.rest.max(0) + reach)
                     if len(chains) else (np.zeros(3), np.zeros(3)))
        self.reset()

    def reset(self) -> None:
        self.x = self.chains.rest.copy()
        self.v = np.zeros_like(self.x)
        self.steps = 0

    @property
    def t(self) -> float:
        return self.steps * self.h

    def run_to(self, t: float) -> None:
        """The state at time ``t`` (rounded to a whole substep)."""
        target = round(t / self.h)
        if target < self.steps:
            known = [k for k in self.checkpoints if k <= target]
            if known:
                k = max(known)
                self.x, self.v = (a.copy() for a in self.checkpoints[k])
                self.steps = k
            else:
                self.reset()
        self.advance(target - self.steps)

    def advance(self, substeps: int) -> None:
        from reefcli.dynamics import kernels

        c = self.chains
        for _ in range(int(substeps)):
            t = self.t
            src, k2, radius = self.sources(t) if self.sources is not None else NO_SOURCES
            src = np.ascontiguousarray(src, np.float64).reshape(-1, 3)
            k2 = np.ascontiguousarray(k2, np.float64)
            radius = np.ascontiguousarray(radius, np.float64)
            if len(src):
                lo, hi = self._box
                near = np.all((src > lo - radius[:, None]) & (src < hi + radius[:, None]), 1)
                src, k2, radius = src[near], k2[near], radius[near]
            if self.method == "euler":
                kernels.step(self.x, self.v, c.rest, c.chain_start, c.k1, c.kb, c.k3, c.mass,
                             c.buoyancy, c.length, self.current, c.surge_amp, c.surge_phase,
                             self.omega, t, src, k2, radius, c.contact, self.h)
            else:
                kernels.xpbd_step(self.x, self.v, c.rest, c.chain_start, c.k1, c.kb, c.k3,
                                  c.mass, c.buoyancy, self.current, c.surge_amp,
                                  c.surge_phase, self.omega, t, src, k2, radius, c.contact,
                                  c.length, self.h, self.iterations)
            if self.collisions and np.any(c.contact > 0):
                kernels.collide(self.x, self.v, c.cluster_start, c.chain_of, c.pinned,
                                c.contact, COLLISION_ITERATIONS)
            self.steps += 1
            if self.checkpoint_every and self.steps % self.checkpoint_every == 0:
                self.checkpoints[self.steps] = (self.x.copy(), self.v.copy())

    def energy(self) -> float:
        from reefcli.dynamics import kernels

        c = self.chains
        return float(kernels.energy(self.x, self.v, c.rest, c.chain_start, c.k1, c.kb,
                                    c.mass, c.length))


def fit_contact(chains: ChainSet, share: float = 0.9, neighbours: int = 8) -> None:
    """Lower each point's contact distance to ``share`` of its rest distance to the nearest
    point it can collide with (same cluster, not its chain neighbour), so the rest pose
    has no contacts: a decoded anemone's tentacles start closer together than a fixed
    contact distance, and would otherwise be pushed apart at rest. Exact where that point
    is among the ``neighbours`` nearest; beyond them the bound is the farthest of those."""
    from scipy.spatial import cKDTree

    n = len(chains)
    if n < 2:
        return
    k = min(neighbours, n)
    dist, j = cKDTree(chains.rest).query(chains.rest, k=k)
    i = np.arange(n)[:, None]
    same = chains.cluster[j] == chains.cluster[i]
    adjacent = (chains.chain_of[j] == chains.chain_of[i]) & (np.abs(j - i) <= 1)
    candidate = np.where(same & ~adjacent, dist, np.inf).min(axis=1)
    nearest = np.where(np.isfinite(candidate), candidate, dist[:, -1])
    chains.contact = np.minimum(chains.contact, share * nearest)
