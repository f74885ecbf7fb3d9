"""Fish as agents (reefcli/dynamics/fish.py): they keep off the seabed and out of the corals,
a hosted fish keeps to its host, schooling fish stay together, and every step is a pure
function of the seed and the time."""

from __future__ import annotations

import numpy as np
import pytest

from reefcli.dynamics.fish import DT, FishParams, School
from tests.conftest import numba_threads

DEPTH = np.tile(np.linspace(3.0, 8.0, 40)[:, None], (1, 40))  # 20 m square at 0.5 m, a slope
CORALS = np.array([[10.0, 10.0, 1.2, -4.5], [6.0, 13.0, 0.8, -4.8], [14.0, 7.0, 1.0, -3.8]])


def bed(x, y):
    r = np.clip((np.asarray(y) / 0.5).astype(int), 0, 39)
    return -DEPTH[r, 0]


def school(n=24, seed=3, **params):
    gen = np.random.default_rng(seed)
    pos = np.column_stack([gen.uniform(3, 17, n), gen.uniform(3, 17, n), np.zeros(n)])
    pos[:, 2] = bed(pos[:, 0], pos[:, 1]) + 1.0
    return School(pos, [FishParams(**params)] * n, DEPTH, 0.5, CORALS, seed=seed)


def test_fish_keep_off_the_seabed_under_the_surface_and_out_of_corals():
    s = school()
    worst_inside = 0.0
    for step in range(int(40 / DT)):
        s.step()
        if step % 6:
            continue
        x, y, z = s.pos.T
        assert np.all(z >= bed(x, y) + 0.5 * 0.15 - 1e-9)  # the hard floor
        assert np.all(z <= 0.0)
        for cx, cy, r, top in CORALS:
            d = np.hypot(x - cx, y - cy)
            inside = (d < r) & (z < top)
            if inside.any():
                worst_inside = max(worst_inside, float(np.max((r - d[inside]) / r)))
    assert worst_inside < 0.15  # at most grazing a coral's edge, never through it
    assert np.ptp(s.pos[:, :2], axis=0).min() > 2.0  # and they do swim about


def test_a_hosted_fish_keeps_to_its_host():
    n = 6
    pos = np.column_stack([np.full(n, 10.3), np.full(n, 10.0), np.full(n, -4.3)])
    s = School(pos, [FishParams(home_radius=0.6)] * n, DEPTH, 0.5, CORALS,
               host=np.zeros(n, int), seed=1)
    far = 0.0
    for _ in range(int(60 / DT)):
        s.step()
        far = max(far, float(np.max(np.linalg.norm(s.pos - s.home, axis=1))))
    assert far < 1.2  # within twice its home radius of the host's top, for a minute


def test_schooling_fish_stay_together():
    def spread(flag: bool) -> float:
        s = school(n=16, seed=5, school=flag, perception=3.0)
        s.run_to(30.0)
        d = np.linalg.norm(s.pos[:, None] - s.pos[None], axis=2) + np.eye(16) * 1e9
        return float(d.min(axis=1).mean())

    assert spread(True) < 0.6 * spread(False)


def test_the_fish_are_deterministic_whatever_the_frames_and_threads():
    import numba

    def run(threads, frames):
        with numba_threads(threads):
            s = school()
            for t in frames:
                s.run_to(t)
            return s.pos.copy()

    one = run(1, [6.0])
    assert one.tobytes() == run(numba.config.NUMBA_NUM_THREADS, [6.0]).tobytes()
    assert one.tobytes() == run(1, [1.0, 5.0, 8.0, 2.0, 6.0]).tobytes()
    assert not np.array_equal(one, school(seed=4).start)


def test_fish_are_flow_sources_for_the_soft_parts():
    from reefcli.dynamics.solver import ChainSet, Solver

    k = np.arange(6)[:, None]
    tentacle = np.hstack([np.full((6, 1), 10.0), np.full((6, 1), 11.5), -4.5 + 0.02 * k])
    chains = ChainSet.from_chains([tentacle])
    pos = np.array([[10.0, 11.5, -4.4]])  # a fish starting at the tentacle's tip
    fish = School(pos, [FishParams()], DEPTH, 0.5, CORALS, seed=2)
    solver = Solver(chains, sources=fish.sources(radius=0.3))
    solver.run_to(0.5)
    assert np.abs(solver.x - chains.rest).max() > 1e-4
    assert fish.t == pytest.approx(solver.t, abs=DT)
