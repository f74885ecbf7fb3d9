"""Tip meshes and the tip atlas (reefcli.bake.tips): every LOD a closed outward 2-manifold
with strictly fewer triangles, the atlas a lossless packing of them, the species' tips
sections validated with exact errors, everything deterministic."""

from __future__ import annotations

import itertools
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from reefcli.bake.tips import LOD_COUNT, TIP_MESHES, build_tip_meshes, pack_atlas, plot_tips
from reefcli.bake.tips.atlas import TRIANGLE_PIXELS
from reefcli.bake.tips.kinds import grammar_tip_kinds, species_grammar_kinds
from reefcli.bake.tips.mesh import LENGTH, MAX_TRIANGLES, TipMesh, decimate, finish_lods
from reefcli.bake.tips.schema import TIP_PARAMS, require_kinds, validate_tips
from reefcli.errors import ReefError
from reefcli.species.load import load_species, load_species_dir

REPO = Path(__file__).resolve().parent.parent
SEED = 11
# Species with tips and the kinds their grammars emit (checked against the grammars below).
WITH_TIPS = {
    "acropora_cervicornis": ["coral_polyp"], "annella_mollis": ["gorgonian_twig"],
    "diadema_setosum": ["urchin_spine"], "heteractis_magnifica": ["anemone_tentacle"],
    "pocillopora_meandrina": ["coral_polyp"], "sarcophyton_glaucum": ["xenia_polyp"],
    "xenia_umbellata": ["xenia_polyp"],
}


@pytest.fixture(scope="module")
def species():
    return {sp.id: (path, sp) for path, sp in load_species_dir()}


@pytest.fixture(scope="module")
def meshes(species):
    """{"sid:kind": LODs} for every bundled species with tips."""
    out = {}
    for sid, kinds in WITH_TIPS.items():
        path, sp = species[sid]
        for kind, lods in build_tip_meshes(sp, kinds, SEED, source=path).items():
            out[f"{sid}:{kind}"] = lods
    return out


@pytest.fixture(scope="module")
def atlas(meshes):
    return pack_atlas(meshes)


def _all_lods(meshes):
    return [(name, lod, m) for name, lods in meshes.items() for lod, m in enumerate(lods)]


# -- the meshes -------------------------------------------------------------------------------
def test_every_lod_is_a_closed_outward_2_manifold(meshes):
    import manifold3d

    from reefcli.geometry.checks import problems

    for name, lod, m in _all_lods(meshes):
        assert m.points.dtype == np.float32 and m.normals.dtype == np.float32
        assert m.uv.dtype == np.float32 and m.triangles.dtype == np.int32
        for a in (m.points, m.normals, m.uv):
            assert np.isfinite(a).all(), (name, lod)
        assert m.manifold_status() == manifold3d.Error.NoError, (name, lod)
        tm = m.to_trimesh()
        assert tm.is_watertight and tm.is_winding_consistent, (name, lod)
        assert tm.volume > 0 and m.volume > 0, (name, lod)
        assert np.isclose(tm.volume, m.volume, rtol=1e-5)
        # the decode kernel's checks too: no degenerate face, no self-intersection (pymeshlab)
        assert problems(m.to_base_mesh(), self_intersection=True) == [], (name, lod)


def test_lods_are_at_least_three_with_strictly_fewer_triangles(meshes):
    for name, lods in meshes.items():
        counts = [m.triangle_count for m in lods]
        assert len(lods) == LOD_COUNT >= 3, name
        assert all(b < a for a, b in itertools.pairwise(counts)), (name, counts)
        # "dozens to hundreds of polygons" (paper, section 5.1.2)
        assert 24 <= counts[0] <= 1000, (name, counts)


def test_normals_are_unit_and_point_out(meshes):
    from reefcli.geometry.mesh import BaseMesh

    for name, lod, m in _all_lods(meshes):
        assert np.allclose(np.linalg.norm(m.normals, axis=1), 1.0, atol=1e-5), (name, lod)
        # A point a hair outside along each vertex normal is outside the solid (winding
        # number ~0), a hair inside is inside, at least where the part is thicker than that.
        base = BaseMesh(m.points, m.triangles, m.normals, m.uv[m.triangles])
        eps = 1e-4
        outside = base.winding_number(m.points + eps * m.normals)
        assert np.all(outside < 0.5), (name, lod, np.mean(outside < 0.5))
        inside = base.winding_number(m.points - eps * m.normals)
        assert np.mean(inside > 0.5) > 0.99, (name, lod, np.mean(inside > 0.5))


def test_tips_stand_on_their_base_and_reach_length_one(meshes):
    for name, lods in meshes.items():
        assert lods[0].points[:, 2].max() == pytest.approx(LENGTH, abs=1e-6), name
        for lod, m in enumerate(lods):
            z = m.points[:, 2]
            assert z.min() == 0.0, (name, lod)
            # a flat base: a face lies in z = 0 (the parent's surface)
            assert np.any(np.all(z[m.triangles] == 0.0, axis=1)), (name, lod)
            assert z.max() <= 1.05 * LENGTH, (name, lod)
            # uv: mirrored azimuth and height, both in [0, 1]
            u = np.abs(np.arctan2(m.points[:, 1], m.points[:, 0])) / np.pi
            np.testing.assert_allclose(m.uv[:, 0], u, atol=1e-6)
            np.testing.assert_allclose(m.uv[:, 1], np.clip(z, 0, 1), atol=1e-7)


def test_every_generator_over_its_parameter_range():
    """Extremes of each generator's schema (each field at its low and at its high end, the
    rest at defaults) still give closed meshes with strictly shrinking LODs."""
    import annotated_types as at
    import manifold3d

    rng = np.random.default_rng(3)
    for name, model in TIP_PARAMS.items():
        for end in (0, 1):
            for field, info in model.model_fields.items():
                if field == "mesh":
                    continue
                low = next((m.ge if isinstance(m, at.Ge) else m.gt for m in info.metadata
                            if isinstance(m, at.Ge | at.Gt)), None)
                high = next((m.le for m in info.metadata if isinstance(m, at.Le)), None)
                value = (low, high)[end]
                if value is None:
                    continue
                try:
                    params = model(mesh=name, **{field: value})
                except ValueError:
                    continue  # a cross-field rule rejects it: not a buildable set
                try:
                    lods = TIP_MESHES[name](params, rng)
                except ValueError as exc:
                    assert "more than the" in str(exc), (name, field, value, exc)
                    continue
                counts = [m.triangle_count for m in lods]
                assert all(b < a for a, b in itertools.pairwise(counts)), \
                    (name, field, value, counts)
                for m in lods:
                    assert m.manifold_status() == manifold3d.Error.NoError
                    assert m.volume > 0, (name, field, value)


def test_decimation_fallback_keeps_the_mesh_closed():
    """A generator whose candidates run out gets its missing levels by quadric collapse."""
    import manifold3d

    from reefcli.bake.tips.parts import strand

    solid = strand(np.array([[0, 0, -0.02], [0, 0, 0.5], [0.1, 0, 1.0]]), [0.1, 0.08, 0.06],
                   12, "round")
    lods = finish_lods(iter([solid]), "test")
    counts = [m.triangle_count for m in lods]
    assert len(lods) == LOD_COUNT, counts
    assert all(b < a for a, b in itertools.pairwise(counts)), counts
    for m in lods:
        assert m.manifold_status() == manifold3d.Error.NoError and m.volume > 0
        assert m.to_trimesh().is_watertight
        assert m.points[:, 2].min() == 0.0  # collapses land on existing vertices
    assert decimate(lods[-1], 2) is None or decimate(lods[-1], 2).triangle_count >= 4


def test_too_many_triangles_is_an_error_naming_the_field(species, tmp_path):
    path, _sp = species["xenia_umbellata"]
    text = path.read_text().replace("    tentacles: 8\n", "    tentacles: 12\n", 1)
    text = text.replace("    pinnules: 4\n", "    pinnules: 12\n", 1)
    bad = tmp_path / "xenia_umbellata.yaml"
    bad.write_text(text)
    with pytest.raises(ReefError) as exc:
        build_tip_meshes(load_species(bad), ["xenia_polyp"], SEED, source=bad)
    message = str(exc.value)
    assert message.startswith(f"{bad}: tips.xenia_polyp: these pinnate_polyp parameters do not "
                              f"make a closed mesh (pinnate_polyp: LOD 0 has ")
    assert message.endswith(f"triangles, more than the {MAX_TRIANGLES} a tip mesh may have "
                            f"(fewer or smaller parts))")


# -- the atlas --------------------------------------------------------------------------------
def test_atlas_arrays_have_the_documented_types(atlas, meshes):
    T = len(meshes)
    assert atlas["tip_types"].dtype == np.dtype("<U64")
    assert atlas["tip_types"].tolist() == sorted(meshes)
    assert atlas["vertices"].dtype == np.float32 and atlas["vertices"].shape[1] == 8
    assert atlas["indices"].dtype == np.uint32
    assert atlas["ranges"].dtype == np.int64 and atlas["ranges"].shape == (T, LOD_COUNT, 3)
    assert atlas["bound_radius"].dtype == np.float32 and atlas["bound_radius"].shape == (T,)
    assert atlas["lod_pixels"].dtype == np.float32
    assert atlas["lod_pixels"].shape == (LOD_COUNT - 1,)


def test_atlas_ranges_cover_every_tip_mesh_exactly_once(atlas, meshes):
    ranges = atlas["ranges"].reshape(-1, 3)
    first, count = ranges[:, 0], ranges[:, 1]
    # index ranges tile the index buffer: no gap, no overlap
    order = np.argsort(first)
    assert first[order][0] == 0
    np.testing.assert_array_equal(first[order][1:], (first + count)[order][:-1])
    assert (first + count).max() == len(atlas["indices"])
    assert np.all(count % 3 == 0) and np.all(count > 0)
    # vertex ranges likewise: every vertex belongs to exactly one (type, LOD)
    used = np.zeros(len(atlas["vertices"]), dtype=np.int64)
    for f, c, b in ranges.tolist():
        local = atlas["indices"][f:f + c].astype(np.int64)
        n = int(local.max()) + 1
        assert local.min() == 0 and len(np.unique(local)) == n  # every vertex is used
        used[b:b + n] += 1
    assert np.all(used == 1)


def test_atlas_gathers_back_to_the_source_meshes(atlas, meshes):
    for t, name in enumerate(atlas["tip_types"].tolist()):
        for lod, m in enumerate(meshes[name]):
            f, c, b = atlas["ranges"][t, lod].tolist()
            tri = atlas["indices"][f:f + c].astype(np.int64).reshape(-1, 3)
            np.testing.assert_array_equal(tri, m.triangles)
            v = atlas["vertices"][b:b + len(m.points)]
            np.testing.assert_array_equal(v[:, 0:3], m.points)
            np.testing.assert_array_equal(v[:, 3:6], m.normals)
            np.testing.assert_array_equal(v[:, 6:8], m.uv)
            # the same triangles in space, through base_vertex, as a renderer reads them
            np.testing.assert_array_equal(atlas["vertices"][tri + b, 0:3],
                                          m.points[m.triangles])


def test_bound_radius_bounds_every_vertex(atlas, meshes):
    centre = np.array([0.0, 0.0, 0.5], dtype=np.float32)
    for t, name in enumerate(atlas["tip_types"].tolist()):
        r = atlas["bound_radius"][t]
        reach = [np.linalg.norm(m.points - centre, axis=1).max() for m in meshes[name]]
        assert max(reach) <= r, name  # float32 arithmetic, as a shader does it
        assert max(reach) == pytest.approx(float(r), rel=1e-6)  # and tight
        assert reach[0] <= r  # LOD 0's sphere, as the format says


def test_lod_pixels_follow_the_triangle_size_rule(atlas):
    px = atlas["lod_pixels"].astype(np.float64)
    assert np.all(px > 0) and np.all(np.diff(px) < 0)
    counts = atlas["ranges"][:, :, 1] // 3
    expected = np.sqrt(4 / math.pi * TRIANGLE_PIXELS * counts.max(axis=0)[:-1])
    np.testing.assert_allclose(px, expected, rtol=1e-6)
    # at the switch, LOD l's densest type has TRIANGLE_PIXELS of its bounding disc per triangle
    for lod in range(LOD_COUNT - 1):
        disc = math.pi * px[lod] ** 2 / 4
        assert disc / counts[:, lod].max() == pytest.approx(TRIANGLE_PIXELS, rel=1e-5)


def test_pack_atlas_rejects_inconsistent_input(meshes):
    name = sorted(meshes)[0]
    with pytest.raises(ValueError, match="same number"):
        pack_atlas({name: meshes[name], "b:c": meshes[name][:3]})
    with pytest.raises(ValueError, match="is not 'species:kind'"):
        pack_atlas({"nokind": meshes[name]})
    empty = pack_atlas({})
    assert empty["vertices"].shape == (0, 8) and empty["ranges"].shape == (0, LOD_COUNT, 3)


# -- determinism ------------------------------------------------------------------------------
def _atlas_bytes(species, seed, order=1):
    out = {}
    for sid in list(WITH_TIPS)[::order]:
        path, sp = species[sid]
        for kind, lods in build_tip_meshes(sp, WITH_TIPS[sid], seed, source=path).items():
            out[f"{sid}:{kind}"] = lods
    return {k: v.tobytes() for k, v in pack_atlas(out).items()}


def test_same_seed_same_bytes_in_any_order(species, atlas):
    again = _atlas_bytes(species, SEED, order=-1)  # built in the other order
    assert again == {k: v.tobytes() for k, v in atlas.items()}


def test_the_seed_draws_the_irregularities(species, atlas):
    other = _atlas_bytes(species, SEED + 1)
    assert other["vertices"] != atlas["vertices"].tobytes()
    assert other["tip_types"] == atlas["tip_types"].tobytes()


def test_no_global_random_state_in_the_package():
    for path in (REPO / "reefcli" / "bake" / "tips").glob("*.py"):
        text = path.read_text()
        for bad in ("np.random.seed", "np.random.rand", "np.random.uniform", "import random",
                    "np.random.normal", "time.time()", "default_rng("):
            assert bad not in text, (path.name, bad)


# -- the tips section -------------------------------------------------------------------------
def test_bundled_tips_sections_validate_and_cover_their_grammars(species):
    for sid, (path, sp) in species.items():
        grammar, kinds = species_grammar_kinds(sp)
        params = validate_tips(sp, path)
        assert sorted(params) == sorted(kinds) == sorted(WITH_TIPS.get(sid, [])), sid
        require_kinds(sp, params, kinds, path, grammar=grammar)
        assert all(p.mesh in TIP_MESHES for p in params.values())


def test_grammar_tip_kinds_from_every_emitting_operation():
    from reefcli.grammar.expand import load_grammar

    grammars = REPO / "grammars"
    # tip(), scatter() and ring(), tentacles(): all carry the kind as a literal
    assert grammar_tip_kinds(load_grammar(grammars / "branching.grammar")) == ["coral_polyp"]
    assert grammar_tip_kinds(load_grammar(grammars / "echinoidea.grammar")) == ["urchin_spine"]
    assert grammar_tip_kinds(load_grammar(grammars / "actiniaria.grammar")) == \
        ["anemone_tentacle"]
    assert grammar_tip_kinds(load_grammar(grammars / "massive.grammar")) == []


def test_a_missing_tip_kind_names_the_species_file_and_the_kind(species):
    path, sp = species["xenia_umbellata"]
    bare = sp.model_copy(update={"tips": {}})
    with pytest.raises(ReefError) as exc:
        build_tip_meshes(bare, ["xenia_polyp"], SEED, source=path)
    assert str(exc.value) == (
        f"{path}: tips.xenia_polyp: missing; species 'xenia_umbellata' has tips of kind "
        f"'xenia_polyp' (grammar 'xenia'): add tips.xenia_polyp with mesh: one of "
        f"pinnate_polyp, tapering_tentacle, banded_spine, corallite_tip, forked_twig")
    # without a path the file is still named
    with pytest.raises(ReefError, match=r"^xenia_umbellata\.yaml: tips\.xenia_polyp: missing"):
        build_tip_meshes(bare, ["xenia_polyp"], SEED)


def test_an_entry_for_a_kind_the_grammar_never_emits_is_an_error(species):
    path, sp = species["xenia_umbellata"]
    params = validate_tips(sp, path)
    with pytest.raises(ReefError) as exc:
        require_kinds(sp, params, [], path, grammar="xenia")
    assert str(exc.value) == (f"{path}: tips.xenia_polyp: grammar 'xenia' emits no tip kind "
                              f"'xenia_polyp' (it emits: none)")


BAD_SECTIONS = [
    # (old line, new text, message after "file:line: "; the line is old's, or for a rule
    # across fields the entry's first line)
    ("    tentacles: 8", "    tentacles: 2",
     "tips.xenia_polyp.tentacles: must be >= 5 (got 2)"),
    ("    tentacles: 8", "    tentacls: 8",
     "tips.xenia_polyp.tentacls: unknown key; did you mean 'tentacles'?"),
    ("    mesh: pinnate_polyp", "    mesh: pinnate",
     "tips.xenia_polyp.mesh: expected 'pinnate_polyp', 'tapering_tentacle', 'banded_spine', "
     "'corallite_tip' or 'forked_twig' (got 'pinnate')"),
    ("    spread_deg: 55", "    spread_deg: wide",
     "tips.xenia_polyp.spread_deg: expected a number (got 'wide')"),
    ("    tentacle_length: 0.5", "    tentacle_length: 0.15",
     "tips.xenia_polyp: pinnule_length (0.07) must be <= 0.4 x tentacle_length (0.06)"),
    ("    curl_deg: 40", "    curl_deg: -61",
     "tips.xenia_polyp.curl_deg: must be >= -60 (got -61)"),
]


@pytest.mark.parametrize("old, new, message", BAD_SECTIONS)
def test_a_bad_tips_section_gives_the_exact_error(species, tmp_path, old, new, message):
    path, _sp = species["xenia_umbellata"]
    text = path.read_text()
    lines = text.splitlines()
    assert old in lines
    bad = tmp_path / "xenia_umbellata.yaml"
    bad.write_text(text.replace(old + "\n", new + "\n", 1))
    line = lines.index(old) + 1
    if message.startswith("tips.xenia_polyp: "):
        line = lines.index("  xenia_polyp:") + 2
    with pytest.raises(ReefError) as exc:
        build_tip_meshes(load_species(bad), ["xenia_polyp"], SEED, source=bad)
    assert str(exc.value) == f"{bad}:{line}: {message}"


def test_an_entry_without_a_mesh_or_not_a_mapping(species, tmp_path):
    path, _sp = species["xenia_umbellata"]
    text = path.read_text()
    lines = text.splitlines()
    bad = tmp_path / "xenia_umbellata.yaml"
    bad.write_text(text.replace("    mesh: pinnate_polyp\n", "", 1))
    with pytest.raises(ReefError) as exc:
        validate_tips(load_species(bad), bad)
    assert str(exc.value) == (f"{bad}:{lines.index('  xenia_polyp:') + 2}: "
                              f"tips.xenia_polyp.mesh: required field is missing")
    head = text[:text.index("\ntips:") + 1]
    bad.write_text(head + "tips:\n  xenia_polyp: 3\n")
    with pytest.raises(ReefError) as exc:
        validate_tips(load_species(bad), bad)
    assert str(exc.value) == (f"{bad}:{head.count(chr(10)) + 2}: tips.xenia_polyp: expected a "
                              f"mapping of keys (got 3)")


# -- registry, docs, plot, imports ------------------------------------------------------------
def test_registry_schema_and_docs_agree():
    assert list(TIP_MESHES) == list(TIP_PARAMS)
    doc = (REPO / "docs" / "tips.md").read_text()
    for name, model in TIP_PARAMS.items():
        assert f"`{name}`" in doc, name
        for field in model.model_fields:
            assert f"`{field}`" in doc, (name, field)
        assert TIP_MESHES[name].__doc__, name


def test_plot_tips_writes_a_png(meshes, tmp_path):
    name = "heteractis_magnifica:anemone_tentacle"
    out = tmp_path / "plots" / "tips.png"
    plot_tips({name: meshes[name]}, out, {name: (0.8, 0.3, 0.4)})
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000
    with pytest.raises(ValueError, match="no tip meshes"):
        plot_tips({}, tmp_path / "none.png")
    assert not (tmp_path / "none.png").exists()


def test_schema_import_does_not_load_the_geometry_kernel():
    code = ("import sys, reefcli.bake.tips, reefcli.bake.tips.schema; "
            "print(any(m in sys.modules for m in ('manifold3d', 'trimesh', 'pymeshlab', "
            "'matplotlib')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "False"


def test_tip_mesh_is_the_contract_dataclass(meshes):
    m = next(iter(meshes.values()))[0]
    assert isinstance(m, TipMesh)
    with pytest.raises(AttributeError):
        m.points = m.points  # frozen
