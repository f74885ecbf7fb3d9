"""The estimate that chooses the paper's views before any mesh exists
(reefcli/render/view_estimate.py): rays onto discs and domes, against hand-computed frames
and against the rendered ID pass."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from reefcli.render import view_estimate as ve


def flat_reef(discs, depth_m: float = 10.0, size: int = 40, pixel: float = 1.0):
    """A level bed ``depth_m`` deep and the individuals ``discs``: (x, y, radius, species
    index) with the species' layers benthic, substrate and mobile (0, 1, 2)."""
    x, y, r, k = (np.array(c, dtype=float) for c in zip(*discs, strict=True))
    species = [SimpleNamespace(id=name, ecology=SimpleNamespace(layer=layer))
               for name, layer in (("coral", "benthic"), ("turf", "substrate"),
                                   ("fish", "mobile"))]
    from reefcli.render.scene import ReefData

    return ReefData(
        decoded={}, species=[], batches={}, z=np.full(len(x), -depth_m),
        pop=SimpleNamespace(x=x, y=y, radius=r, species=k.astype(np.int64)),
        depth=np.full((size, size), depth_m, np.float32), pixel_size=pixel,
        species_ids=[s.id for s in species], baked=SimpleNamespace(species=species))


def shown(est, view) -> np.ndarray:
    """Per ray: the species index it meets, -1 for bare bed or nothing."""
    seen = est.seen(view)
    return np.where(seen >= 0, est.species[np.maximum(seen, 0)], -1)


def down(x: float, y: float, z: float, fov: float = 60.0) -> dict:
    return {"position": [x, y, z], "yaw": 0.0, "pitch": -90.0, "fov": fov}


def test_a_colony_seen_from_above_covers_its_footprint():
    reef = flat_reef([(20.0, 20.0, 1.5, 0)])
    est = ve.ViewEstimate.of_reef(reef)
    height = 4.0  # eye over the bed
    fig = est.figures(down(20.0, 20.0, -10.0 + height))
    # The frame's footprint on the bed: 2 h tan(fov/2) high, 16/9 of that wide. Seen from
    # above the dome covers its base, FOOTPRINT of the disc's radius.
    half_h = height * math.tan(math.radians(30.0))
    frame = (2 * half_h) * (2 * half_h * 16 / 9)
    expected = math.pi * (ve.FOOTPRINT * 1.5) ** 2 / frame
    assert fig["cover"] == pytest.approx(expected, rel=0.08)
    assert fig["species"] == 1 and fig["largest_share"] == 1.0


def test_colonies_stand_over_substrate_and_fish_are_not_counted():
    reef = flat_reef([(20.0, 20.0, 3.0, 1),  # a turf patch
                      (20.0, 20.0, 1.0, 0),  # a colony inside it
                      (20.0, 20.0, 0.5, 2)])  # a fish over both
    est = ve.ViewEstimate.of_reef(reef)
    assert set(shown(est, down(20.0, 20.0, -4.0, fov=6.0)).tolist()) == {0}  # the middle
    fig = est.figures(down(20.0, 20.0, -4.0, fov=90.0))
    assert fig["species"] == 2 and 0 < fig["largest_share"] < 1
    assert set(shown(est, down(20.0, 22.6, -4.0, fov=5.0)).tolist()) == {1}  # the rim


def test_a_dome_hides_what_stands_behind_it():
    """Seen from low down, a colony fills more of the frame than its footprint would: the
    turf behind it is hidden."""
    reef = flat_reef([(20.0, 20.0, 6.0, 1), (18.0, 20.0, 1.2, 0)])
    est = ve.ViewEstimate.of_reef(reef)
    view = {"position": [15.0, 20.0, -9.4], "yaw": 0.0, "pitch": -10.0, "fov": 60.0}
    colony = (shown(est, view) == 0).mean()
    assert colony > 0.04
    flat = ve.ViewEstimate.of_reef(reef)
    flat.height[:] = 0.0
    assert (shown(flat, view) == 0).mean() < 0.5 * colony


def test_off_the_map_and_open_water_are_not_ground():
    reef = flat_reef([(20.0, 20.0, 1.0, 0)])
    est = ve.ViewEstimate.of_reef(reef)
    up = {"position": [20.0, 20.0, -5.0], "yaw": 0.0, "pitch": 60.0, "fov": 30.0}
    assert est.figures(up) == {"cover": 0.0, "species": 0, "largest_share": 0.0,
                               "score": 0.0}
    assert (est.seen(up) == -2).all()


def test_the_estimate_ranks_views_as_the_id_pass_does(gl_ctx, small_baked_reef):
    """On a baked crop of the bundled reef: views towards its middle and away from it,
    ranked by cover, come out in the same order from the estimate and from the rendered ID
    pass."""
    from reefcli.render.frame import Renderer
    from reefcli.render.ids import ids_figures, render_ids
    from reefcli.render.look import Look
    from reefcli.render.scene import load_reef
    from reefcli.render.views import _seabed, camera_from_view

    reef = load_reef(small_baked_reef)
    renderer = Renderer(gl_ctx, reef)
    est = ve.ViewEstimate.of_reef(reef)
    x, y = float(np.median(reef.pop.x)), float(np.median(reef.pop.y))
    views = []
    for back, yaw in ((2.0, 0.0), (3.0, 90.0), (2.0, 180.0)):
        ex = x - back * math.cos(math.radians(yaw)) + (0.0 if yaw != 180.0 else 6.0)
        ey = y - back * math.sin(math.radians(yaw))
        views.append({"position": [ex, ey, _seabed(reef, ex, ey) + 1.0], "yaw": yaw,
                      "pitch": -30.0, "fov": 60.0})
    estimated = [est.figures(v)["cover"] for v in views]
    rendered = [ids_figures(render_ids(renderer, camera_from_view(v, 320, 180), Look()))
                ["cover"] for v in views]
    renderer.release()
    assert gl_ctx.error == "GL_NO_ERROR"
    assert np.argsort(estimated).tolist() == np.argsort(rendered).tolist()
    assert max(rendered) > 2 * min(rendered)


def test_the_python_api_chooses_the_views_before_decode(simulated_reef, tmp_path):
    """reefcli.pipeline with ``views``: the paper's views are chosen on the simulated reef,
    and decode gives the individuals near them meshes of their own, as `reefcli build`
    does."""
    from reefcli.formats.manifest import Workspace
    from reefcli.formats.views import read_views
    from reefcli.pipeline import Reef, run_until
    from reefcli.report import Reporter
    from tests.conftest import copy_workspace

    work = copy_workspace(simulated_reef, tmp_path / "reef")
    assert not read_views(work)
    run_until(Reef(work=work, variants=6, jobs=2, views=True, unique_within_m=4.0), "decode",
              Reporter(quiet=True), first="decode")
    views = read_views(work)
    entry = Workspace(work).require("decode")
    assert sorted(entry["parameters"]["views"]) == sorted(
        v["position"][:2] for v in views.values())
    assert entry["parameters"]["unique_within_m"] == 4.0
    assert entry["stats"]["near_views"] > 0
