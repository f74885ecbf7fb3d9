"""The growth forms of the tabular and leather grammars, decoded with their own defaults over
radii and vigors: a table coral is a broad, thin, round table held up on a short foot; a
toadstool leather coral is a mushroom cap, much wider than its stalk, carrying polyps."""

from __future__ import annotations

import itertools
from types import SimpleNamespace

import numpy as np
import pytest

from reefcli.data import data_dir
from reefcli.decode.build import decode_one
from reefcli.decode.shape import Shape, load_grammars
from reefcli.geometry.checks import problems

RADII = (0.02, 0.2, 0.8, 1.5)
VIGORS = (0.0, 0.5, 1.0)


@pytest.fixture(scope="module")
def grammars():
    return load_grammars(data_dir("grammars"))


def decoded(grammar, ids=(1, 2)):
    shape = Shape(SimpleNamespace(id=grammar.name), grammar, {})
    for r, v, i in itertools.product(RADII, VIGORS, ids):
        yield r, decode_one(shape, {"id": i, "radius": r, "vigor": v, "age": 5}, seed=3)


def test_tabular_is_a_round_thin_table_on_a_short_foot(grammars):
    for r, d in decoded(grammars["tabular"]):
        p = d.mesh.points
        assert problems(d.mesh, self_intersection=False) == [], r
        assert len(d.mesh.triangles) <= 1200 and len(d.tip_scale) == 0
        width = np.ptp(p[:, :2], axis=0)
        assert np.all((1.8 * r < width) & (width < 2.35 * r)), (r, width / r)
        assert 0.85 < width[0] / width[1] < 1.18  # round from above, not a strap
        assert abs(p[:, 2].min()) < 1e-6 * r  # standing on the bed
        assert 0.3 * r < np.ptp(p[:, 2]) < 0.7 * r, (r, np.ptp(p[:, 2]) / r)
        # the table is held up: what lies beyond half the radius is well off the bed
        outer = np.hypot(p[:, 0], p[:, 1]) > 0.5 * r
        assert p[outer, 2].min() > 0.15 * r, (r, p[outer, 2].min() / r)
        # and it is thin: under the rim, most of the height is open water
        assert np.percentile(p[outer, 2], 90) - np.percentile(p[outer, 2], 10) < 0.3 * r


def test_leather_is_a_mushroom_cap_on_a_thick_stalk_with_polyps(grammars):
    for r, d in decoded(grammars["leather"]):
        p = d.mesh.points
        assert problems(d.mesh, self_intersection=False) == [], r
        assert len(d.mesh.triangles) <= 1200
        height = np.ptp(p[:, 2])
        assert 0.55 * r < height < 1.0 * r, (r, height / r)
        stalk = p[p[:, 2] < 0.2 * r]
        stalk_width = np.ptp(stalk[:, :2], axis=0).max()
        cap_width = np.ptp(p[:, :2], axis=0).min()
        assert 0.4 * r < stalk_width < 0.85 * r, (r, stalk_width / r)
        assert cap_width > 2 * stalk_width and cap_width < 2.2 * r, (r, cap_width / r)
        # polyps on the cap's upper surface, pointing up and modest in size
        assert len(d.tip_scale) >= 60 and set(d.tip_kind) == {"xenia_polyp"}
        assert np.all(d.tip_position[:, 2] > 0.35 * r) and np.all(d.tip_direction[:, 2] > 0.3)
        assert np.all(d.tip_scale < 0.1 * r)


def test_vigour_grows_more_polyps_and_table_plates(grammars):
    def polyps(vigor):
        shape = Shape(SimpleNamespace(id="leather"), grammars["leather"], {})
        d = decode_one(shape, {"id": 4, "radius": 0.5, "vigor": vigor, "age": 5}, seed=3)
        return len(d.tip_scale)

    def plates(vigor):
        scope = grammars["tabular"].scope({"radius": 0.5, "vigor": vigor},
                                          rng=np.random.default_rng(4))
        return scope["plates"]

    assert polyps(1.0) > polyps(0.0) + 40
    assert plates(1.0) == plates(0.0) + 1 and 6 <= plates(0.0) <= 7
