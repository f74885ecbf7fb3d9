"""The substrate layer (algal turf, crustose coralline algae): colonies overgrow it, coral
larvae settle on it, and it fills the rock between colonies (docs/model.md, Competition)."""

from __future__ import annotations

import numpy as np
import pytest

from reefcli.simulate import kernels
from reefcli.simulate.species_table import LAYERS

BENTHIC, MOBILE, SUBSTRATE = LAYERS["benthic"], LAYERS["mobile"], LAYERS["substrate"]
ALLOWED = 0.1


def compete(x, r, layer, score=None):
    """kernels.compete on individuals along y = 5: (inhibited, cap) in input order."""
    x = np.asarray(x, float)
    r = np.asarray(r, float)
    y = np.full_like(x, 5.0)
    score = np.ones_like(x) if score is None else np.asarray(score, float)
    grid = kernels.Grid(x, y, (10.0, 10.0), 1.0)
    o = grid.order
    inh, cap, _ = kernels.compete(x[o], y[o], r[o], score[o], np.asarray(layer, np.int8)[o],
                                  np.arange(len(x), dtype=np.int64)[o],
                                  np.ones(len(x), bool)[o], grid.start, grid.cell, grid.ncx,
                                  grid.ncy, grid.ox, grid.oy, ALLOWED)
    return grid.unsorted(inh), grid.unsorted(cap)


def test_a_colony_overgrows_a_smaller_patch_without_inhibiting_it():
    # a 1 m coral and a 0.5 m turf patch 1.2 m apart: they overlap by 0.3 m
    inhibited, cap = compete([3.0, 4.2], [1.0, 0.5], [BENTHIC, SUBSTRATE], score=[0.1, 9.0])
    assert not inhibited.any()  # overgrown, not weakened
    assert cap[0] == 1.0  # the colony keeps its ground, whatever the scores
    assert cap[1] == pytest.approx(1.2 / (1 - ALLOWED) - 1.0)  # the patch is cut back


def test_a_recruit_inside_a_larger_patch_takes_nothing_from_it():
    inhibited, cap = compete([3.0, 3.3], [0.01, 0.8], [BENTHIC, SUBSTRATE])
    assert not inhibited.any()
    assert cap.tolist() == [0.01, 0.8]


def test_substrate_patches_fuse_and_do_not_meet_fish():
    inhibited, cap = compete([3.0, 3.9], [0.6, 0.5], [SUBSTRATE, SUBSTRATE], score=[2.0, 1.0])
    assert not inhibited.any() and cap.tolist() == [0.6, 0.5]
    inhibited, cap = compete([3.0, 3.2], [0.6, 0.05], [SUBSTRATE, MOBILE])
    assert not inhibited.any() and cap.tolist() == [0.6, 0.05]
    # colonies still fight among themselves
    inhibited, cap = compete([3.0, 3.9], [0.6, 0.5], [BENTHIC, BENTHIC], score=[2.0, 1.0])
    assert inhibited.tolist() == [False, True]
    assert cap[1] == pytest.approx(0.9 / (1 - ALLOWED) - 0.6)


def test_coral_larvae_settle_on_substrate_and_substrate_not_on_corals():
    # residents: a turf patch at x = 2 and a coral at x = 6; candidates over each
    rx, ry, rr = np.array([2.0, 6.0]), np.array([5.0, 5.0]), np.array([0.5, 0.5])
    rlayer = np.array([SUBSTRATE, BENTHIC], np.int8)
    px, py = np.array([2.0, 2.5, 6.0, 6.1, 2.1]), np.array([5.0, 6.5, 5.0, 6.5, 5.1])
    player = np.array([BENTHIC, SUBSTRATE, SUBSTRATE, BENTHIC, SUBSTRATE], np.int8)
    free = kernels.settle(px, py, np.full(5, 0.01), player, np.arange(5), rx, ry, rr, rlayer,
                          (10.0, 10.0), (0.0, 0.0), 0.04, ALLOWED)
    # a coral larva on the turf settles; a turf spore on the coral, or on the turf, does not;
    # the two on free rock beside them settle
    assert free.tolist() == [True, True, False, True, False]


def test_the_bundled_reef_has_turf_and_crusts_between_colonies(simulation, bundled_species):
    pop = simulation.population
    layer = simulation.table.layer[pop.species]
    ids = [s.id for s in bundled_species]
    for sid in ("algal_turf", "porolithon_onkodes"):
        assert (pop.species == ids.index(sid)).sum() >= 30, sid
    # hardly any substrate patch lies under a larger colony beyond the overlap rule (one that
    # was the larger when they met, then lost ground to another patch, may, for a step)
    sub, ben = np.flatnonzero(layer == SUBSTRATE), np.flatnonzero(layer == BENTHIC)
    from scipy.spatial import cKDTree

    tree = cKDTree(np.column_stack([pop.x[ben], pop.y[ben]]))
    under = 0
    for i in sub.tolist():
        for j in tree.query_ball_point((pop.x[i], pop.y[i]), pop.radius[i] + 5.0):
            k = ben[j]
            if pop.radius[k] >= pop.radius[i]:
                s = pop.radius[i] + pop.radius[k]
                d = np.hypot(pop.x[i] - pop.x[k], pop.y[i] - pop.y[k])
                if (s - d) / s > ALLOWED + 1e-6:
                    under += 1
                    break
    print(f"{under} of {len(sub)} patches under a larger colony")
    assert under <= 0.02 * len(sub)
