"""Meshes of their own near the preview's camera (reefcli/preview/near.py): the individuals
near where the camera rests that share a mesh get the one `decode --unique` gives them, and
the window swaps them in.

The reef: 90 colonies of two bundled species on a gentle slope, decoded into 2 variants a
species (so nearly everyone shares), and the same reef decoded with --unique to compare.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from tests.conftest import slope_inputs

SPECIES = ("porites_lobata", "montipora_capitata")
EYE = (12.0, 12.0, -3.0)
WITHIN_M = 5.0


def _build(root, unique: bool):
    from reefcli.pipeline import Reef, run_until
    from reefcli.report import Reporter

    work = root / ("unique" if unique else "shared")
    run_until(Reef(work=work, depth=root / "depth.exr", species=root / "species", steps=0,
                   initial=root / "initial.csv", seed=5, variants=2, unique=unique, jobs=1),
              "bake", Reporter(quiet=True))
    return work


@pytest.fixture(scope="module")
def reefs(tmp_path_factory):
    gen = np.random.default_rng(4)
    rows = ["x,y,species,radius,age"] + [
        f"{gen.uniform(2, 22):.3f},{gen.uniform(2, 22):.3f},{SPECIES[i % 2]},"
        f"{gen.uniform(0.2, 0.45):.3f},8" for i in range(90)]
    root = slope_inputs(tmp_path_factory.mktemp("near"), SPECIES, rows, (3.0, 6.0))
    return _build(root, False), _build(root, True)


def _near(reef, eye, within):
    pop = reef.pop
    return np.flatnonzero(np.hypot(pop.x - eye[0], pop.y - eye[1]) < within)


def _mesh(reef, sid, index):
    """The base mesh (points, triangles) population index ``index`` of ``sid`` draws."""
    arrays = reef.decoded[sid]
    v = int(arrays["variant"][np.searchsorted(reef.species_members(sid), index)])
    p, t = arrays["point_offsets"], arrays["triangle_offsets"]
    return arrays["points"][p[v]:p[v + 1]], arrays["triangles"][t[v]:t[v + 1]]


def test_own_meshes_near_the_eye_are_decode_uniques(reefs):
    from reefcli.data import data_dir
    from reefcli.preview import near
    from reefcli.render.scene import load_reef

    shared, unique = load_reef(reefs[0]), load_reef(reefs[1])
    chosen = near.sharing_near(shared, EYE, WITHIN_M)
    close = _near(shared, EYE, WITHIN_M)
    assert sum(len(v) for v in chosen.values()) > 5
    assert all(np.isin(v, close).all() for v in chosen.values())
    folders = (str(reefs[0] / "inputs" / "species"), str(data_dir("grammars")))
    from reefcli.decode.run import decode_individuals

    done = [decode_individuals(*folders, shared.seed, sid, part)
            for sid, part in near.chunks(near.requests(shared, chosen), 3)]
    packed = near.pack(done, list(shared.baked.tip_kinds))
    patched = near.with_own_meshes(shared, chosen, packed)
    # No two individuals near the eye share a mesh now (they did before).
    def keys(reef):
        return [(int(reef.pop.species[i]),
                 int(reef.decoded[reef.species_ids[reef.pop.species[i]]]["variant"][
                     np.searchsorted(reef.species_members(
                         reef.species_ids[reef.pop.species[i]]), i)])) for i in close]
    assert len(set(keys(shared))) < len(close)
    assert len(set(keys(patched))) == len(close)
    # Each one's mesh is the one `decode --unique` gives it, at scale 1.
    for sid, idx in chosen.items():
        for i in idx.tolist():
            mine, theirs = _mesh(patched, sid, i), _mesh(unique, sid, i)
            assert np.array_equal(mine[0], theirs[0]) and np.array_equal(mine[1], theirs[1])
        pos = np.searchsorted(patched.species_members(sid), idx)
        assert (patched.decoded[sid]["scale"][pos] == 1.0).all()
    # Everyone else keeps its variant and scale, and its tips.
    for sid in shared.species_ids:
        old, new = shared.decoded[sid], patched.decoded[sid]
        keep = ~np.isin(shared.species_members(sid), chosen.get(sid, []))
        assert np.array_equal(old["variant"][keep], new["variant"][keep])
        assert np.array_equal(old["scale"][keep], new["scale"][keep])

    def tips_of(reef, i):
        rows = np.flatnonzero(reef.instances["individual"] == i)
        return np.sort(reef.instances["position"][rows], axis=0)

    others = [i for i in range(len(shared.pop.x))
              if not any(i in v for v in chosen.values())][:20]
    for i in others:
        assert np.array_equal(tips_of(shared, i), tips_of(patched, i))
    # The batches still hold every individual once; the workspace is untouched.
    assert sorted(patched.batches["members"].tolist()) == list(range(len(shared.pop.x)))
    assert load_reef(reefs[0]).decoded[SPECIES[0]]["variant"].max() <= 1


def test_the_window_swaps_in_own_meshes_where_the_camera_rests(reefs, x_display, tmp_path):
    from reefcli.formats.views import read_views, stored_population, write_views
    from reefcli.preview.near import sharing_near
    from reefcli.render.scene import load_reef
    from tests.test_preview_window import differs, image, preview, still

    work = reefs[0]
    views = read_views(work)
    views["near"] = {"position": list(EYE), "yaw": 60.0, "pitch": -35.0, "fov": 60.0}
    write_views(work, stored_population(work), views)
    script = ("0 view near\n" + still(0) + "0.1 screenshot before.png\n0.1 stats before.json\n"
              "20 screenshot after.png\n20 stats after.json\n20 quit\n")
    preview(work, x_display, script, tmp_path, "--unique-within", WITHIN_M)
    before = json.loads((tmp_path / "before.json").read_text())
    after = json.loads((tmp_path / "after.json").read_text())
    expected = sum(len(v) for v in sharing_near(load_reef(work), EYE, WITHIN_M).values())
    assert before["own_meshes"]["within_m"] == WITHIN_M
    assert after["own_meshes"] == {"within_m": WITHIN_M, "decoded": expected,
                                   "decoding": False, "error": None}
    assert after["errors"] == {}
    # The same camera, the clock paused: what changed is the meshes near the eye.
    assert differs(image(tmp_path / "before.png"), image(tmp_path / "after.png")).mean() > 0.01
    assert after["primitives"] != before["primitives"]
