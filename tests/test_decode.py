"""The decode stage: every grammar gives valid base meshes over many seeds; control chains
and tip anchors sit where they should; determinism and variety; the workspace output."""

from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace

import manifold3d
import numpy as np
import pytest

from reefcli.cli.app import app
from reefcli.data import data_dir
from reefcli.decode.build import decode_one
from reefcli.decode.run import load_shapes
from reefcli.decode.shape import Shape, load_grammars
from reefcli.geometry.checks import problems
from tests.conftest import copy_workspace, run_cli

SEEDS = 1000
GRAMMARS = sorted(p.stem for p in data_dir("grammars").glob("*.grammar"))


@pytest.fixture(scope="module")
def grammars():
    return load_grammars(data_dir("grammars"))


@pytest.fixture(scope="module")
def shapes():
    return load_shapes(data_dir("species"), data_dir("grammars"))


def bare_shape(grammar) -> Shape:
    """A grammar with its own defaults (no species file)."""
    return Shape(SimpleNamespace(id=grammar.name), grammar, {})


def individual(seed: int, rmax: float = 1.0) -> dict:
    gen = np.random.default_rng(seed)
    return {"id": seed, "radius": float(np.exp(gen.uniform(np.log(0.03), np.log(rmax)))),
            "vigor": float(gen.uniform()), "age": int(gen.integers(0, 60))}


def test_there_are_at_least_nine_grammars_and_fourteen_species(grammars, shapes):
    assert len(grammars) >= 9
    assert len(shapes) >= 14
    assert {s.grammar.name for s in shapes.values()} >= set(GRAMMARS)  # fish: the clownfish


@pytest.mark.parametrize("name", GRAMMARS)
def test_every_grammar_gives_valid_meshes_over_many_seeds(grammars, name):
    grammar = grammars[name]
    shape = bare_shape(grammar)
    bad = []
    for seed in range(SEEDS):
        d = decode_one(shape, individual(seed), seed=3)
        mesh = d.mesh
        assert np.isfinite(mesh.points).all() and np.isfinite(mesh.uv).all()
        status = mesh.manifold_status()
        if status != manifold3d.Error.NoError:
            bad.append((seed, status.name))
            continue
        tm = mesh.to_trimesh()
        if not (tm.is_watertight and tm.is_winding_consistent and tm.volume > 0):
            bad.append((seed, "not watertight/consistent/positive"))
    assert bad == []


@pytest.mark.parametrize("name", GRAMMARS)
def test_meshes_pass_the_full_checks_including_self_intersection(grammars, name):
    shape = bare_shape(grammars[name])
    for seed in range(0, SEEDS, 50):
        d = decode_one(shape, individual(seed), seed=3)
        assert problems(d.mesh, self_intersection=True) == [], (name, seed)


def test_every_species_decodes_within_its_budget(shapes):
    for sid, shape in shapes.items():
        budget_scope = shape.grammar.scope({"radius": 1.0})
        budget = shape.grammar.budgets(budget_scope)["triangles"]
        rmax = shape.species.ecology.max_radius_m
        for seed in range(60):
            d = decode_one(shape, individual(seed, rmax), seed=1)
            assert 12 <= len(d.mesh.triangles) <= budget, sid
            assert problems(d.mesh, self_intersection=False) == [], (sid, seed)


def _inside_or_on(mesh, points, tol):
    import trimesh

    d = trimesh.proximity.signed_distance(mesh.to_trimesh(), points)
    return d >= -tol  # trimesh: positive inside


def test_control_chains_lie_in_their_branch_base_to_tip(shapes):
    for sid, shape in shapes.items():
        for seed in range(8):
            ind = individual(seed, shape.species.ecology.max_radius_m)
            d = decode_one(shape, ind, seed=2)
            for chain, kind in zip(d.chains, d.chain_kinds, strict=True):
                assert len(chain) >= 2
                steps = np.linalg.norm(np.diff(chain, axis=0), axis=1)
                assert np.all(steps > 0), sid  # strictly advancing
                if kind == "branch":
                    tol = 0.02 * ind["radius"]
                    assert _inside_or_on(d.mesh, chain, tol).all(), (sid, seed)
                    # from the base towards the tip: the root is nearer the colony's origin
                    assert np.linalg.norm(chain[0]) <= np.linalg.norm(chain[-1]) + 1e-9, sid


def test_tip_anchors_lie_on_the_surface_pointing_out(shapes):
    import trimesh

    for sid, shape in shapes.items():
        outside, total = 0, 0
        for seed in range(6):
            ind = individual(seed, shape.species.ecology.max_radius_m)
            d = decode_one(shape, ind, seed=2)
            if not len(d.tip_scale):
                continue
            tm = d.mesh.to_trimesh()
            np.testing.assert_allclose(np.linalg.norm(d.tip_direction, axis=1), 1.0, atol=1e-5)
            dist = np.abs(trimesh.proximity.signed_distance(tm, d.tip_position))
            assert np.all(dist <= 0.06 * ind["radius"]), (sid, dist.max() / ind["radius"])
            # a short step along the tip's direction leaves the body (a branch tip may end
            # against a neighbouring branch, so count over the species)
            out = d.tip_position + 0.03 * ind["radius"] * d.tip_direction
            outside += int(np.sum(trimesh.proximity.signed_distance(tm, out) < 0))
            total += len(out)
            assert np.all(d.tip_scale > 0)
        if total:
            assert outside / total > 0.9, (sid, outside, total)


def test_same_seed_same_bytes(grammars):
    for name in GRAMMARS:
        shape = bare_shape(grammars[name])
        a = decode_one(shape, individual(5), seed=9)
        b = decode_one(shape, individual(5), seed=9)
        assert a.mesh.points.tobytes() == b.mesh.points.tobytes(), name
        assert a.mesh.triangles.tobytes() == b.mesh.triangles.tobytes(), name
        assert a.tip_position.tobytes() == b.tip_position.tobytes(), name


def _shape_distance(a, b) -> float:
    """Symmetric mean distance from points sampled on each surface to the other surface
    (exact point-to-surface distances, so identical shapes give 0 whatever the sampling)."""
    import trimesh

    ta, tb = a.to_trimesh(), b.to_trimesh()
    da = np.abs(trimesh.proximity.signed_distance(tb, ta.sample(400, seed=1)))
    db = np.abs(trimesh.proximity.signed_distance(ta, tb.sample(400, seed=1)))
    return 0.5 * (da.mean() + db.mean())


def test_different_seeds_give_visibly_different_individuals(grammars):
    for name in GRAMMARS:
        shape = bare_shape(grammars[name])
        ind = {"id": 0, "radius": 0.5, "vigor": 0.6, "age": 10}
        meshes = [decode_one(shape, {**ind, "id": i}, seed=4).mesh for i in range(6)]
        distances = [_shape_distance(meshes[i], meshes[j]) for i in range(6)
                     for j in range(i + 1, 6)]
        # at least 0.5 % of the radius apart on average, for every pair
        assert min(distances) > 0.005 * ind["radius"], (name, min(distances))


def test_vigor_and_radius_drive_size_and_detail(shapes):
    shape = shapes["pocillopora_meandrina"]
    small = decode_one(shape, {"id": 1, "radius": 0.1, "vigor": 0.1, "age": 3}, 1)
    big = decode_one(shape, {"id": 1, "radius": 0.25, "vigor": 1.0, "age": 20}, 1)
    extent = lambda m: np.ptp(m.points, axis=0).max()  # noqa: E731
    assert extent(big.mesh) > 2 * extent(small.mesh)
    assert len(big.mesh.triangles) > len(small.mesh.triangles)


# -- the command on a workspace ---------------------------------------------------------------
@pytest.fixture(scope="module")
def decoded_workspace(simulated_reef, tmp_path_factory):
    ws = copy_workspace(simulated_reef, tmp_path_factory.mktemp("decode") / "reef")
    r = run_cli("decode", ws, "--variants", "12", "--jobs", "2", "--sheet", "--json")
    return ws, json.loads(r.stdout)


def test_decode_workspace_stage_shows_every_individual(decoded_workspace):
    from pxr import Usd, UsdGeom

    ws, summary = decoded_workspace
    stage = Usd.Stage.Open(str(ws / "reef.usda"))
    assert stage.GetRootLayer().subLayerPaths[0] == "./layers/decode.usdc"
    population = np.load(ws / "population.npz")
    for k, sid in enumerate(population["species_ids"]):
        n = int(np.sum(population["species"] == k))
        inst = UsdGeom.PointInstancer(stage.GetPrimAtPath(f"/Reef/Population/{sid}"))
        protos = inst.GetPrototypesRel().GetTargets()
        indices = np.array(inst.GetProtoIndicesAttr().Get())
        assert len(indices) == n
        if n == 0:
            continue
        assert len(protos) == min(12, n) == summary["species"][sid]
        assert indices.min() >= 0 and indices.max() < len(protos)
        mesh = UsdGeom.Mesh(stage.GetPrimAtPath(protos[0].AppendChild("mesh")))
        points = np.array(mesh.GetPointsAttr().Get())
        faces = np.array(mesh.GetFaceVertexIndicesAttr().Get()).reshape(-1, 3)
        import trimesh

        assert trimesh.Trimesh(points, faces, process=False).is_watertight
        st = UsdGeom.PrimvarsAPI(mesh).GetPrimvar("st")
        assert st.GetInterpolation() == "faceVarying" and len(st.Get()) == 3 * len(faces)


def test_decode_manifest_and_sheet(decoded_workspace):
    import matplotlib.image as mpimg

    ws, summary = decoded_workspace
    entry = json.loads((ws / "manifest.json").read_text())["stages"]["decode"]
    assert entry["inputs"]["population"]["sha256"]
    assert set(entry["inputs"]["grammars"]) == set(GRAMMARS)
    assert (ws / entry["outputs"]["decoded"]).is_file()
    img = mpimg.imread(ws / entry["outputs"]["sheet"])
    assert img.shape[0] > 500 and img[..., :3].std() > 0.05
    assert summary["meshes"] == sum(summary["species"].values())


def test_unique_gives_every_individual_its_own_mesh(decoded_workspace, runner):
    from reefcli.formats import decoded as store

    ws, _ = decoded_workspace
    r = runner.invoke(app, ["decode", str(ws), "--unique", "--species", "porites_lobata",
                            "--jobs", "1", "-q"])
    assert r.exit_code == 0, r.output
    data, _kinds = store.read(ws / "decode.npz")
    porites = data["porites_lobata"]
    n = len(porites["variant"])
    assert len(porites["point_offsets"]) - 1 == n
    assert np.array_equal(np.sort(porites["variant"]), np.arange(n))
    np.testing.assert_allclose(porites["scale"], 1.0)
    # the other species kept their earlier (pooled) decode
    assert len(data["montipora_capitata"]["point_offsets"]) - 1 == 12


def test_decode_errors(runner, tmp_path, decoded_workspace):
    r = runner.invoke(app, ["decode", str(tmp_path)])
    assert r.exit_code == 2
    assert "stage 'simulate' has not run" in r.output
    ws, _ = decoded_workspace
    r = runner.invoke(app, ["decode", str(ws), "--species", "nemo"])
    assert r.exit_code == 2 and "nemo not in this workspace" in r.output


def test_shape_section_errors(tmp_path, grammars):
    from reefcli.decode.shape import resolve_shape
    from reefcli.errors import ReefError
    from reefcli.species.load import load_species

    src = (data_dir("species") / "linckia_laevigata.yaml").read_text()
    path = tmp_path / "linckia_laevigata.yaml"
    path.write_text(src.replace("  arms: 5", "  armz: 5"))
    with pytest.raises(ReefError, match=r"shape.armz: not a parameter of grammar 'asteroidea' "
                                        r"\(did you mean 'arms'\?\)"):
        resolve_shape(load_species(path), path, grammars)
    path.write_text(src.replace("grammar: asteroidea", "grammar: starfish"))
    with pytest.raises(ReefError, match="unknown grammar 'starfish'"):
        resolve_shape(load_species(path), path, grammars)


def test_grammar_files_ship_with_the_package():
    assert Path(data_dir("grammars")).name == "grammars"
    assert len(GRAMMARS) >= 9


def test_individuals_near_a_view_get_meshes_of_their_own(simulated_reef, tmp_path):
    """No clone within 15 m of a named view: those individuals decode from their own seed
    (scale 1), the others share the species' variants; --unique-within 0 pools them all."""
    from reefcli.decode.args import UNIQUE_WITHIN_M
    from reefcli.formats import decoded as store
    from reefcli.formats.views import write_views

    ws = copy_workspace(simulated_reef, tmp_path / "reef")
    pop = np.load(ws / "population.npz")
    k = list(pop["species_ids"]).index("montipora_capitata")
    mine = np.flatnonzero(pop["species"] == k)
    eye = (float(pop["x"][mine[0]]), float(pop["y"][mine[0]]))
    write_views(ws, None, {"mine": {"position": [*eye, -1.0], "yaw": 0.0, "pitch": -20.0,
                                    "fov": 60.0}})
    run_cli("decode", ws, "--variants", "4", "--species", "montipora_capitata", "--jobs", "1",
            "-q")
    data, _kinds = store.read(ws / "decode.npz")
    arrays = data["montipora_capitata"]
    near = np.hypot(pop["x"][mine] - eye[0], pop["y"][mine] - eye[1]) < UNIQUE_WITHIN_M
    assert 2 <= near.sum() < len(mine)
    variant = arrays["variant"]
    assert len(np.unique(variant[near])) == near.sum()  # one mesh each
    assert not np.isin(variant[near], variant[~near]).any()  # shared with nobody
    np.testing.assert_allclose(arrays["scale"][near], 1.0)
    assert len(np.unique(variant[~near])) == 4
    np.testing.assert_array_equal(arrays["representative_id"][variant[near]],
                                  pop["id"][mine][near])
    run_cli("decode", ws, "--variants", "4", "--species", "montipora_capitata", "--jobs", "1",
            "--unique-within", "0", "-q")
    data, _kinds = store.read(ws / "decode.npz")
    assert len(np.unique(data["montipora_capitata"]["variant"])) == 4
