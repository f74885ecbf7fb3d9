"""The soft branches' solver (reefcli/dynamics): rest shape, currents, flow sources,
stability, collisions, the bounce rule and determinism, against known values."""

from __future__ import annotations

import numpy as np
import pytest

from reefcli.dynamics import kernels
from reefcli.dynamics.solver import ChainSet, Solver, max_step
from reefcli.errors import ReefError
from tests.conftest import numba_threads


def tentacle(x0: float, y0: float = 0.0, points: int = 6, spacing: float = 0.02,
             lean: float = 0.0) -> np.ndarray:
    """A chain standing up from (x0, y0, 0), leaning towards +y by ``lean`` per segment."""
    k = np.arange(points)[:, None]
    return np.hstack([np.full((points, 1), x0), y0 + lean * k, spacing * k]).astype(float)


METHODS = ("euler", "xpbd")


@pytest.mark.parametrize("method", METHODS)
def test_a_chain_keeps_its_rest_shape_without_flow(method):
    chains = ChainSet.from_chains([tentacle(0.0), tentacle(0.1, lean=0.01)])
    solver = Solver(chains, method=method)
    solver.advance(10_000)
    assert np.abs(solver.x - chains.rest).max() < 1e-9
    step = max_step(chains) if method == "euler" else 1 / 60
    assert solver.t == pytest.approx(10_000 * step)


@pytest.mark.parametrize("method", METHODS)
def test_a_current_bends_it_downstream_and_it_returns(method):
    chains = ChainSet.from_chains([tentacle(0.0)])
    solver = Solver(chains, current=(0.2, 0.0, 0.0), collisions=False, method=method)
    solver.run_to(40.0)
    shift = solver.x - chains.rest
    assert shift[-1, 0] > 0.005  # the tip goes with the current (+x), metres
    assert np.all(np.diff(shift[:, 0]) > 0)  # more the further from the root
    assert abs(shift[-1, 1]) < 1e-12 and shift[-1, 2] < 0  # it bends over, not sideways
    # The drag balances the springs: k3 (u - v) = the restoring force, v = 0 at rest.
    solver.current[:] = 0.0
    solver.run_to(120.0)
    assert np.abs(solver.x - chains.rest).max() < 1e-6


@pytest.mark.parametrize("method", METHODS)
def test_a_fish_deflects_only_the_tentacles_it_passes_and_they_recover(method):
    near, far = tentacle(0.0), tentacle(1.0)
    chains = ChainSet.from_chains([near, far], cluster=[0, 1])

    def fish(t: float):  # swims along +y past the first tentacle, 3 cm beside its tip
        return np.array([[0.03, -0.5 + 0.5 * t, 0.1]]), np.array([2e-5]), np.array([0.15])

    solver = Solver(chains, sources=fish, method=method)
    solver.run_to(1.0)  # the fish is level with the near tentacle
    moved = np.linalg.norm(solver.x - chains.rest, axis=1)
    assert moved[:6].max() > 1e-3  # the near one is pushed
    assert moved[6:].max() == 0.0  # the far one, 1 m away (radius 0.15 m), does not move
    solver.sources = None  # the fish has gone
    solver.run_to(60.0)
    assert np.abs(solver.x - chains.rest).max() < 1e-5


def energy_peak(solver: Solver, gen, steps: int, rounds: int = 100) -> tuple[float, float]:
    """Every free point moved off its rest place by ~4 mm, then ``rounds`` runs of ``steps``
    steps: (the energy at the start, the largest seen after a run)."""
    free = ~solver.chains.pinned
    solver.x[free] += gen.normal(0, 0.004, (int(free.sum()), 3))
    start = peak = solver.energy()
    for _ in range(rounds):
        solver.advance(steps)
        peak = max(peak, solver.energy())
    return start, peak


def test_energy_stays_bounded_at_the_largest_step():
    gen = np.random.default_rng(4)
    chains = ChainSet.from_chains([tentacle(0.05 * i, points=8) for i in range(6)], k3=0.0)
    solver = Solver(chains, h=max_step(chains), collisions=False)
    start, peak = energy_peak(solver, gen, 1000)
    assert solver.steps == 100_000
    # Undamped semi-implicit Euler conserves a shadow energy: it oscillates, never grows.
    assert peak < 1.5 * start
    with pytest.raises(ReefError, match="over the stable limit"):
        Solver(chains, h=2 * max_step(chains))


def test_position_based_steps_are_stable_a_frame_long_and_agree_with_euler():
    gen = np.random.default_rng(9)
    chains = ChainSet.from_chains([tentacle(0.05 * i, points=8) for i in range(6)])
    xpbd = Solver(chains, method="xpbd", collisions=False)  # 1/60 s: ~7x Euler's limit
    assert xpbd.h > 6 * max_step(chains)
    start, peak = energy_peak(xpbd, gen, 100)
    assert peak <= start * (1 + 1e-9) and xpbd.energy() < 1e-6 * start  # it settles
    bends = []
    for method in METHODS:
        solver = Solver(ChainSet.from_chains([tentacle(0.0)]), current=(0.2, 0.0, 0.0),
                        collisions=False, method=method)
        solver.run_to(40.0)
        bends.append(solver.x[-1, 0] - solver.chains.rest[-1, 0])
    assert bends[1] == pytest.approx(bends[0], rel=0.05)  # the same steady bend


def test_after_collisions_no_two_points_are_closer_than_contact():
    gen = np.random.default_rng(7)
    # Forty short chains crowded into a 6 cm box, contact 1 cm.
    chains = [np.cumsum(np.vstack([gen.uniform(0, 0.06, 3), gen.normal(0, 0.004, (3, 3))]),
                        axis=0) for _ in range(40)]
    cs = ChainSet.from_chains(chains, cluster=np.zeros(40, int), contact=0.01)
    x, v = cs.rest.copy(), gen.normal(0, 0.1, cs.rest.shape)
    handled = kernels.collide(x, v, cs.cluster_start, cs.chain_of, cs.pinned, cs.contact, 200)
    assert handled > 0
    d = np.linalg.norm(x[:, None] - x[None], axis=2)
    i, j = np.triu_indices(len(x), 1)
    neighbours = (cs.chain_of[i] == cs.chain_of[j]) & (j - i == 1)
    pinned_pair = cs.pinned[i] & cs.pinned[j]
    close = d[i, j] < 0.01 - 1e-9
    assert not np.any(close & ~neighbours & ~pinned_pair), d[i, j][close & ~neighbours].min()
    assert np.all(x[cs.pinned] == cs.rest[cs.pinned])  # roots stay on the body


def test_the_bounce_is_v_minus_2s_on_two_points():
    x = np.array([[0.0, 0.0, 0.0], [0.008, 0.0, 0.0]])
    v = np.array([[1.0, 0.5, 0.0], [-0.25, 0.0, 0.3]])
    pinned = np.zeros(2, np.bool_)
    expected = v.copy()
    n = np.array([1.0, 0.0, 0.0])
    for p, towards in ((0, n), (1, -n)):
        s = max(v[p] @ towards, 0.0) * towards  # the part moving towards the other point
        expected[p] = v[p] - 2 * s
    handled = kernels.collide(x, v, np.array([0, 2]), np.array([0, 1]), pinned,
                              np.full(2, 0.01), 1)
    assert handled == 1
    assert v == pytest.approx(expected)
    assert v[0] == pytest.approx([-1.0, 0.5, 0.0]) and v[1] == pytest.approx([0.25, 0.0, 0.3])
    assert np.linalg.norm(x[1] - x[0]) == pytest.approx(0.01)  # pushed apart to contact
    assert x[0] + x[1] == pytest.approx([0.008, 0.0, 0.0])  # symmetrically


def test_points_of_different_individuals_do_not_collide():
    x = np.array([[0.0, 0.0, 0.0], [0.005, 0.0, 0.0]])
    v = np.zeros((2, 3))
    assert kernels.collide(x, v, np.array([0, 1, 2]), np.array([0, 1]),
                           np.zeros(2, np.bool_), np.full(2, 0.01), 3) == 0


def test_shallow_individuals_sway_more_than_deep_ones():
    from reefcli.dynamics.surge import surge_velocity
    from reefcli.ecology.waves import orbital_velocity, wavenumber

    shallow, deep = (float(orbital_velocity(1.5, wavenumber(d, 10.0), d, 10.0))
                     for d in (3.0, 15.0))
    assert shallow > deep > 0
    amp = np.array([surge_velocity(u, 0.0, 0.0) for u in (shallow, deep)])
    chains = ChainSet.from_chains([tentacle(0.0), tentacle(1.0)], surge_amp=amp)
    solver = Solver(chains, period_s=10.0, collisions=False)
    reach = np.zeros(2)
    for _ in range(200):
        solver.advance(int(0.1 / solver.h))
        reach = np.maximum(reach, np.abs(solver.x[[5, 11], 0] - chains.rest[[5, 11], 0]))
    assert reach[0] > 1.3 * reach[1] > 0  # (a 10 cm tentacle: the shallow one bends far over)
    sheltered = surge_velocity(shallow, 0.0, 1.0)
    assert np.allclose(sheltered, 0.0)


@pytest.mark.parametrize("method", METHODS)
def test_the_motion_is_deterministic_and_independent_of_the_frames_drawn(method):
    import numba

    gen = np.random.default_rng(2)
    chains = ChainSet.from_chains([tentacle(0.02 * i, lean=0.004) for i in range(20)],
                                  cluster=np.zeros(20, int), contact=0.012,
                                  surge_amp=(0.05, 0.02, 0.0),
                                  surge_phase=gen.uniform(0, 6, 20))

    def run(threads: int, frames: list[float]) -> np.ndarray:
        with numba_threads(threads):
            solver = Solver(chains, period_s=4.0, checkpoint_every=200, method=method)
            for t in frames:
                solver.run_to(t)
            return solver.x.copy()

    one = run(1, [3.0])
    assert one.tobytes() == run(numba.config.NUMBA_NUM_THREADS, [3.0]).tobytes()
    # Frames drawn in any order, backwards included, leave the state of t = 3 s.
    assert one.tobytes() == run(1, [0.5, 2.0, 4.0, 1.0, 3.0]).tobytes()
    assert np.abs(one - chains.rest).max() > 1e-4  # it did move


def test_a_cluster_is_stored_together():
    with pytest.raises(ReefError, match="the chains of one cluster must be stored together"):
        ChainSet.from_chains([tentacle(0.0), tentacle(0.1), tentacle(0.2)], cluster=[0, 1, 0])


def test_an_unknown_integrator_is_refused():
    with pytest.raises(ReefError, match="integrator 'rk4': expected one of euler, xpbd"):
        Solver(ChainSet.from_chains([tentacle(0.0)]), method="rk4")


@pytest.mark.parametrize("field, value, message", [
    ("mass", 0.0, "mass must be > 0"),
    ("k1", -1.0, "k1, kb, k3, contact >= 0"),
])
def test_bad_parameters_are_refused(field, value, message):
    with pytest.raises(ReefError, match=message):
        ChainSet.from_chains([tentacle(0.0)], **{field: value})
