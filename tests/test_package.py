"""The package stage: a self-contained USD scene package that validates clean, reads back as
the workspace's reef, opens lazily, zips into a usdz, and is the same bytes every run."""

from __future__ import annotations

import filecmp
import json
import shutil
import zipfile
from pathlib import Path

import numpy as np
import pytest

from reefcli.cli.app import app
from tests.conftest import copy_workspace, run_cli


@pytest.fixture(scope="module")
def workspace(decoded_reef, tmp_path_factory):
    """A small reef with every bundled species, decoded and baked."""
    ws = copy_workspace(decoded_reef, tmp_path_factory.mktemp("package") / "reef")
    run_cli("bake", ws, "--jobs", "2", "-q")
    return ws


@pytest.fixture(scope="module")
def packaged(workspace):
    """The same package written twice as a folder and twice as a usdz."""
    from typer.testing import CliRunner

    runner = CliRunner()
    root = workspace.parent
    out = {}
    for name, args in (("pkg", ["--out", str(root / "pkg")]),
                       ("pkg2", ["--out", str(root / "pkg2")]),
                       ("usdz", ["--usdz", str(root / "reef.usdz")]),
                       ("usdz2", ["--usdz", str(root / "again.usdz")])):
        r = runner.invoke(app, ["package", str(workspace), *args, "--json"])
        assert r.exit_code == 0, r.output
        out[name] = json.loads(r.stdout)
    return {"pkg": root / "pkg", "pkg2": root / "pkg2", "usdz": root / "reef.usdz",
            "usdz2": root / "again.usdz", "summary": out["pkg"]}


@pytest.fixture(scope="module")
def reef(workspace):
    from reefcli.formats import decoded as store
    from reefcli.formats.population import read_population

    pop, species_ids, z = read_population(workspace / "population.npz")
    data, _kinds = store.read(workspace / "decode.npz")
    with np.load(workspace / "bake/instances.npz") as f:
        instances = {k: f[k] for k in f.files}
    with np.load(workspace / "bake/tips.npz") as f:
        atlas = {k: f[k] for k in f.files}
    return {"pop": pop, "species_ids": species_ids, "z": z, "data": data,
            "instances": instances, "atlas": atlas}


def _open(path, load_all=True):
    from pxr import Usd

    path = Path(path)
    if path.is_dir():
        path = path / "reef.usda"
    return Usd.Stage.Open(str(path), Usd.Stage.LoadAll if load_all else Usd.Stage.LoadNone)


def _all_prims(stage):
    from pxr import Usd

    return list(stage.Traverse(Usd.TraverseInstanceProxies(Usd.PrimAllPrimsPredicate)))


# -- validation -------------------------------------------------------------------------------
def test_package_validates_with_zero_problems_from_every_validator(packaged, runner):
    from pxr import UsdValidation

    from reefcli.package.validate import validate

    problems, names = validate(packaged["pkg"])
    assert [p.line() for p in problems] == []
    every = {v.GetMetadata().name
             for v in UsdValidation.ValidationRegistry().GetOrLoadAllValidators()}
    assert every <= set(names) and len(every) >= 25
    r = runner.invoke(app, ["validate", str(packaged["pkg"]), "--json"])
    assert r.exit_code == 0, r.output
    data = json.loads(r.stdout)
    assert data["errors"] == 0 and data["warnings"] == 0 and data["problems"] == []


def test_usdz_validates_opens_and_is_a_proper_usdz(packaged, workspace):
    from reefcli.package.validate import validate

    problems, _ = validate(packaged["usdz"])
    assert [p.line() for p in problems] == []
    stage = _open(packaged["usdz"])
    folder = _open(packaged["pkg"])
    assert [str(p.GetPath()) for p in _all_prims(stage)] == \
        [str(p.GetPath()) for p in _all_prims(folder)]
    with zipfile.ZipFile(packaged["usdz"]) as zf:
        infos = zf.infolist()
        assert infos[0].filename == "reef.usda"  # the first file is the root layer
        assert {i.compress_type for i in infos} == {zipfile.ZIP_STORED}
        with open(packaged["usdz"], "rb") as fh:
            raw = fh.read()
        for info in infos:
            name_len, extra_len = (int(x) for x in np.frombuffer(
                raw[info.header_offset + 26:info.header_offset + 30], "<u2"))
            assert (info.header_offset + 30 + name_len + extra_len) % 64 == 0, info.filename
            assert info.date_time == (1980, 1, 1, 0, 0, 0)
        names = sorted(i.filename for i in infos)
    on_disk = sorted(str(p.relative_to(packaged["pkg"])) for p in packaged["pkg"].rglob("*")
                     if p.is_file())
    assert names == on_disk


def test_validate_exits_2_naming_the_prim_of_each_error(packaged, workspace, runner,
                                                        tmp_path):
    from pxr import Sdf, Vt

    broken = tmp_path / "broken"
    shutil.copytree(packaged["pkg"], broken)
    sid = "porites_lobata"
    layer = Sdf.Layer.FindOrOpen(str(broken / f"payloads/{sid}.usdc"))
    counts = layer.GetAttributeAtPath("/Prototypes/v00001/mesh.faceVertexCounts")
    value = list(counts.default)
    value[0] = 4
    counts.default = Vt.IntArray(value)
    layer.Save()
    looks = Sdf.Layer.FindOrOpen(str(broken / "layers/looks.usda"))
    file = looks.GetAttributeAtPath(f"/Reef/Looks/{sid}/albedo.inputs:file")
    outside = workspace / f"bake/maps/{sid}.albedo.png"  # exists, but is not in the package
    file.default = Sdf.AssetPath(str(outside))
    looks.Save()
    r = runner.invoke(app, ["validate", str(broken)])
    assert r.exit_code == 2
    lines = [ln for ln in r.output.splitlines() if ln.startswith("error:")]
    assert lines == [
        f"error: /Reef/Population/{sid}/Prototypes/v00001/mesh: bad topology: Sum of "
        f"faceVertexCounts [{sum(value)}] != size of faceVertexIndices [{sum(value) - 1}]. "
        f"[reefcli:mesh-topology]",
        f"error: /Reef/Looks/{sid}/albedo.inputs:file: asset @{outside}@ resolves outside the "
        f"package ({outside}) [reefcli:assets-inside]"], r.output
    r = runner.invoke(app, ["validate", str(tmp_path / "nothing")])
    assert r.exit_code == 2
    assert r.output.strip() == (f"error: {tmp_path / 'nothing'}: no such package (expected a "
                                f"package folder, its reef.usda, or a .usdz file)")


# -- what the package holds ------------------------------------------------------------------
def test_root_layer_is_small_text_with_the_stage_metadata(packaged):
    from pxr import Kind, Usd, UsdGeom

    root = packaged["pkg"] / "reef.usda"
    text = root.read_text()
    assert text.startswith("#usda 1.0") and len(text) < 4000
    stage = _open(root, load_all=False)
    assert stage.GetDefaultPrim().GetPath() == "/Reef"
    assert Usd.ModelAPI(stage.GetDefaultPrim()).GetKind() == Kind.Tokens.assembly
    assert UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.z
    assert UsdGeom.GetStageMetersPerUnit(stage) == 1.0
    assert not stage.GetRootLayer().HasStartTimeCode()  # nothing is animated here
    assert stage.GetRootLayer().subLayerPaths == ["./layers/looks.usda", "./layers/scene.usdc"]


def test_payloads_make_the_reef_open_lazily(packaged):
    from pxr import UsdGeom

    stage = _open(packaged["pkg"] / "reef.usda", load_all=False)
    loadable = sorted(str(p) for p in stage.FindLoadable())
    assert "/Reef/Seabed" in loadable and "/Reef/Population/porites_lobata/Prototypes" in loadable
    assert not any(p.IsA(UsdGeom.Mesh) for p in _all_prims(stage))
    used = {Path(layer.realPath).name for layer in stage.GetUsedLayers()}
    assert not any(name.endswith(".usdc") and name != "scene.usdc" for name in used)
    # loaded, a plain traversal still skips the prototypes (they sit under an `over`)
    loaded = _open(packaged["pkg"] / "reef.usda")
    assert not any("/Prototypes" in str(p.GetPath()) for p in loaded.Traverse())
    assert any(p.IsA(UsdGeom.Mesh) and "/Prototypes/" in str(p.GetPath())
               for p in _all_prims(loaded))


def test_instancers_read_back_as_the_population(packaged, reef, workspace):
    from pxr import UsdGeom

    stage = _open(packaged["pkg"] / "reef.usda")
    ws_stage = _open(workspace / "reef.usda")
    pop, data = reef["pop"], reef["data"]
    for k, sid in enumerate(reef["species_ids"]):
        sel = np.flatnonzero(pop.species == k)
        inst = UsdGeom.PointInstancer(stage.GetPrimAtPath(f"/Reef/Population/{sid}"))
        assert inst, sid
        ids = np.array(inst.GetIdsAttr().Get(), dtype=np.int64)
        np.testing.assert_array_equal(ids, pop.id[sel])
        if not len(sel):
            continue
        positions = np.array(inst.GetPositionsAttr().Get())
        want = np.stack([pop.x[sel], pop.y[sel], reef["z"][sel]], 1).astype(np.float32)
        np.testing.assert_array_equal(positions, want)
        quats = inst.GetOrientationsAttr().Get()
        half = 0.5 * pop.yaw[sel].astype(np.float64)
        # Gf.Quath(real, imaginary): the real part is cos(yaw/2), the turn is about +z, each
        # rounded once to half precision (Gf.Vec3h rounds a double through a float, which
        # can differ from a direct rounding by one half-precision step)
        for q, h in zip(quats[:50], half[:50], strict=False):
            assert q.GetReal() == float(np.float16(np.cos(h)))
            assert tuple(q.GetImaginary()) == (0.0, 0.0, float(np.float16(np.sin(h))))
        real = np.array([q.GetReal() for q in quats])
        imag = np.array([tuple(q.GetImaginary()) for q in quats])
        np.testing.assert_allclose(real, np.cos(half), atol=1e-3)
        np.testing.assert_allclose(imag[:, 2], np.sin(half), atol=1e-3)
        assert not imag[:, :2].any()
        theirs = UsdGeom.PointInstancer(ws_stage.GetPrimAtPath(f"/Reef/Population/{sid}"))
        assert list(quats) == list(theirs.GetOrientationsAttr().Get())
        np.testing.assert_array_equal(positions, np.array(theirs.GetPositionsAttr().Get()))
        np.testing.assert_array_equal(np.array(inst.GetProtoIndicesAttr().Get()),
                                      data[sid]["variant"])
        np.testing.assert_allclose(np.array(inst.GetScalesAttr().Get())[:, 0],
                                   data[sid]["scale"])
        assert len(inst.GetPrototypesRel().GetTargets()) == len(data[sid]["point_offsets"]) - 1
        pv = UsdGeom.PrimvarsAPI(inst)
        for name in ("vigor", "age", "growth"):
            np.testing.assert_allclose(np.array(pv.GetPrimvar(name).Get()),
                                       getattr(pop, name)[sel], rtol=1e-6)


def test_every_prototype_is_watertight_with_uvs_normals_and_its_material(packaged, reef):
    import trimesh
    from pxr import UsdGeom, UsdShade

    stage = _open(packaged["pkg"] / "reef.usda")
    checked = 0
    for sid in reef["species_ids"]:
        inst = UsdGeom.PointInstancer(stage.GetPrimAtPath(f"/Reef/Population/{sid}"))
        for target in inst.GetPrototypesRel().GetTargets():
            mesh = UsdGeom.Mesh(stage.GetPrimAtPath(target.AppendChild("mesh")))
            points = np.array(mesh.GetPointsAttr().Get())
            faces = np.array(mesh.GetFaceVertexIndicesAttr().Get()).reshape(-1, 3)
            assert set(mesh.GetFaceVertexCountsAttr().Get()) == {3}
            tm = trimesh.Trimesh(points, faces, process=False)
            assert tm.is_watertight and tm.is_winding_consistent and tm.volume > 0, target
            assert len(mesh.GetNormalsAttr().Get()) == len(points)
            st = UsdGeom.PrimvarsAPI(mesh).GetPrimvar("st")
            assert st.GetInterpolation() == "faceVarying" and len(st.Get()) == 3 * len(faces)
            extent = np.array(mesh.GetExtentAttr().Get())
            np.testing.assert_allclose(extent, [points.min(0), points.max(0)])
            prim = mesh.GetPrim()
            assert "MaterialBindingAPI" in prim.GetAppliedSchemas()
            bound, _ = UsdShade.MaterialBindingAPI(prim).ComputeBoundMaterial()
            assert str(bound.GetPath()) == f"/Reef/Looks/{sid}"
            checked += 1
    assert checked == sum(len(d["point_offsets"]) - 1 for d in reef["data"].values())


def test_materials_read_the_baked_maps_copied_into_the_package(packaged, workspace):
    from pxr import Sdf, UsdShade, UsdUtils

    stage = _open(packaged["pkg"] / "reef.usda")
    sid = "porites_lobata"
    mat = UsdShade.Material(stage.GetPrimAtPath(f"/Reef/Looks/{sid}"))
    surface = mat.ComputeSurfaceSource()[0]
    assert surface.GetIdAttr().Get() == "UsdPreviewSurface"
    disp = mat.ComputeDisplacementSource()[0]
    assert disp.GetPath() == surface.GetPath()
    src = surface.GetInput("displacement").GetConnectedSources()[0][0]
    assert src.source.GetPrim().GetName() == "param" and src.sourceName == "a"
    param = UsdShade.Shader(src.source.GetPrim())
    assert param.GetIdAttr().Get() == "UsdUVTexture"
    assert param.GetInput("sourceColorSpace").Get() == "raw"
    assert param.GetInput("file").Get().path == f"../textures/{sid}.param.exr"
    for kind in ("param.exr", "albedo.png"):
        assert filecmp.cmp(packaged["pkg"] / f"textures/{sid}.{kind}",
                           workspace / f"bake/maps/{sid}.{kind}", shallow=False)
    # every layer and asset resolves, inside the package folder
    layers, assets, unresolved = UsdUtils.ComputeAllDependencies(
        str(packaged["pkg"] / "reef.usda"))
    assert unresolved == []
    inside = str(packaged["pkg"].resolve()) + "/"
    assert all(str(Path(x.realPath).resolve()).startswith(inside) for x in layers)
    assert assets and all(str(Path(a).resolve()).startswith(inside) for a in assets)
    texture_paths = [a.Get() for p in _all_prims(stage) for a in p.GetAttributes()
                     if a.GetTypeName() == Sdf.ValueTypeNames.Asset and a.Get() is not None]
    assert texture_paths and all(t.resolvedPath.startswith(inside) for t in texture_paths)


def test_tips_are_nested_instancers_that_put_the_bakes_tips_in_place(packaged, reef):
    """The representative individual of each variant, drawn through the nested instancer,
    has its tips exactly where bake/instances.npz has them."""
    from pxr import Usd, UsdGeom

    stage = _open(packaged["pkg"] / "reef.usda")
    pop, data, instances = reef["pop"], reef["data"], reef["instances"]
    checked = 0
    for k, sid in enumerate(reef["species_ids"]):
        arrays = data[sid]
        sel = np.flatnonzero(pop.species == k)
        for v, rep in enumerate(arrays["representative_id"]):
            p = int(np.searchsorted(pop.id, rep))
            rows = np.flatnonzero(instances["individual"] == p)
            tips = stage.GetPrimAtPath(f"/Reef/Population/{sid}/Prototypes/v{v:05d}/tips")
            if not len(rows):
                assert not tips.IsValid()
                continue
            inst = UsdGeom.PointInstancer(tips)
            xforms = inst.ComputeInstanceTransformsAtTime(Usd.TimeCode.Default(),
                                                          Usd.TimeCode.Default())
            local = np.array([np.array(m) for m in xforms])  # row vectors: p' = p M
            j = int(np.flatnonzero(sel == p)[0])
            s, yaw = float(arrays["scale"][j]), float(pop.yaw[p])
            c, si = np.cos(yaw), np.sin(yaw)
            outer = np.array([[c * s, si * s, 0, 0], [-si * s, c * s, 0, 0], [0, 0, s, 0],
                              [pop.x[p], pop.y[p], reef["z"][p], 1]])
            world = local @ outer
            np.testing.assert_allclose(world[:, 3, :3], instances["position"][rows], atol=2e-4)
            tip_axis = world[:, 2, :3]  # where +z of the tip mesh goes, times its scale
            np.testing.assert_allclose(np.linalg.norm(tip_axis, axis=1),
                                       instances["scale"][rows], rtol=2e-3)
            q = instances["orientation"][rows].astype(np.float64)
            x, y, z, w = q.T
            want_axis = np.stack([2 * (x * z + w * y), 2 * (y * z - w * x),
                                  1 - 2 * (x * x + y * y)], 1)
            np.testing.assert_allclose(tip_axis / instances["scale"][rows][:, None],
                                       want_axis, atol=3e-3)
            checked += 1
    assert checked > 0


def test_tip_meshes_are_the_atlas_lod_asked_for(workspace, reef, runner, tmp_path):
    from pxr import UsdGeom

    atlas = reef["atlas"]
    levels = atlas["ranges"].shape[1]
    out = tmp_path / "lod"
    r = runner.invoke(app, ["package", str(workspace), "--out", str(out), "--lod",
                            str(levels - 1), "-q"])
    assert r.exit_code == 0, r.output
    stage = _open(out / "reef.usda")
    for t, name in enumerate(str(n) for n in atlas["tip_types"]):
        sid, kind = name.split(":")
        if not len(reef["data"][sid]["variant"]):
            continue
        mesh = UsdGeom.Mesh(stage.GetPrimAtPath(
            f"/Reef/Population/{sid}/Prototypes/TipMeshes/{kind}/mesh"))
        assert len(mesh.GetFaceVertexCountsAttr().Get()) * 3 == atlas["ranges"][t, -1, 1]
    r = runner.invoke(app, ["package", str(workspace), "--out", str(out), "--lod",
                            str(levels)])
    assert r.exit_code == 2
    assert r.output.strip() == (f"error: --lod {levels}: the tip atlas bake/tips.npz has "
                                f"{levels} LODs (0 to {levels - 1})")


def test_baked_detail_stores_the_expanded_watertight_meshes(workspace, reef, runner, tmp_path):
    import trimesh
    from pxr import UsdGeom, UsdShade

    from reefcli.gl.expand import expanded_triangle_count
    from reefcli.package.validate import validate

    out = tmp_path / "baked"
    r = runner.invoke(app, ["package", str(workspace), "--out", str(out), "--detail", "baked",
                            "--level", "2", "--json"])
    assert r.exit_code == 0, r.output
    summary = json.loads(r.stdout)
    assert summary["detail"] == "baked" and summary["level"] == 2
    assert [p.line() for p in validate(out)[0]] == []
    stage = _open(out)
    total = 0
    for sid in reef["species_ids"]:
        toff = reef["data"][sid]["triangle_offsets"]
        for v in range(len(toff) - 1):
            mesh = UsdGeom.Mesh(stage.GetPrimAtPath(
                f"/Reef/Population/{sid}/Prototypes/v{v:05d}/mesh"))
            faces = np.array(mesh.GetFaceVertexIndicesAttr().Get()).reshape(-1, 3)
            assert len(faces) == expanded_triangle_count(int(toff[v + 1] - toff[v]), 2)
            tm = trimesh.Trimesh(np.array(mesh.GetPointsAttr().Get()), faces, process=False)
            assert tm.is_watertight and tm.is_winding_consistent, (sid, v)
            total += len(faces)
    assert summary["triangles"] == total
    again = tmp_path / "baked-again"  # the GPU's output is the same bytes too
    r = runner.invoke(app, ["package", str(workspace), "--out", str(again), "--detail", "baked",
                            "--level", "2", "-q"])
    assert r.exit_code == 0, r.output
    files = sorted(str(p.relative_to(out)) for p in out.rglob("*") if p.is_file())
    assert filecmp.cmpfiles(out, again, files, shallow=False)[1:] == ([], [])
    # the points carry the displacement: the material must not displace them again
    mat = UsdShade.Material(stage.GetPrimAtPath("/Reef/Looks/porites_lobata"))
    assert not mat.GetDisplacementOutput().HasConnectedSource()
    assert mat.ComputeSurfaceSource()[0]


# -- determinism, atomic writes, errors -----------------------------------------------------
def test_the_same_workspace_gives_the_same_bytes(packaged):
    a, b = packaged["pkg"], packaged["pkg2"]
    files = sorted(str(p.relative_to(a)) for p in a.rglob("*") if p.is_file())
    assert files == sorted(str(p.relative_to(b)) for p in b.rglob("*") if p.is_file())
    _match, mismatch, errors = filecmp.cmpfiles(a, b, files, shallow=False)
    assert mismatch == [] and errors == []
    assert filecmp.cmp(packaged["usdz"], packaged["usdz2"], shallow=False)
    for path in a.rglob("*.usd?"):  # nothing names the folder it was built in
        assert str(a.parent).encode() not in path.read_bytes()


def test_package_replaces_an_earlier_package_and_refuses_other_folders(workspace, packaged,
                                                                        runner, tmp_path):
    out = tmp_path / "again"
    shutil.copytree(packaged["pkg"], out)
    (out / "payloads" / "stale.usdc").write_bytes(b"old")
    r = runner.invoke(app, ["package", str(workspace), "--out", str(out), "-q"])
    assert r.exit_code == 0, r.output
    assert not (out / "payloads" / "stale.usdc").exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temp left
    other = tmp_path / "mine"
    other.mkdir()
    (other / "notes.txt").write_text("keep me")
    r = runner.invoke(app, ["package", str(workspace), "--out", str(other)])
    assert r.exit_code == 2
    assert r.output.strip() == (f"error: --out {other}: a non-empty folder that is not a "
                                f"reefcli package (no reef.usda written by reefcli package); "
                                f"refusing to replace it")
    assert (other / "notes.txt").read_text() == "keep me"
    r = runner.invoke(app, ["package", str(workspace)])
    assert r.exit_code == 2 and "give exactly one of --out DIR and --usdz FILE" in r.output


def test_package_requires_bake(workspace, runner, tmp_path):
    ws = tmp_path / "unbaked"
    shutil.copytree(workspace, ws)
    manifest = json.loads((ws / "manifest.json").read_text())
    del manifest["stages"]["bake"]
    (ws / "manifest.json").write_text(json.dumps(manifest))
    r = runner.invoke(app, ["package", str(ws), "--out", str(tmp_path / "p")])
    assert r.exit_code == 2
    assert r.output.strip() == (f"error: {ws}: stage 'bake' has not run in this workspace "
                                f"(run `reefcli bake` first)")
    assert not (tmp_path / "p").exists()


# -- animation: a later stage's layer is carried with its time codes ---------------------------
def test_an_animate_layer_is_carried_with_its_time_codes(workspace, runner, tmp_path):
    """There is no animate stage yet: a hand-made layer of time samples stands in for it."""
    from pxr import Sdf, Usd, UsdGeom, Vt

    ws = tmp_path / "animated"
    shutil.copytree(workspace, ws)
    sid = "porites_lobata"
    stage = Usd.Stage.CreateNew(str(ws / "layers/animate.usdc"))
    stage.SetStartTimeCode(1)
    stage.SetEndTimeCode(24)
    stage.SetTimeCodesPerSecond(24)
    inst = UsdGeom.PointInstancer(stage.OverridePrim(f"/Reef/Population/{sid}"))
    workspace_stage = Usd.Stage.Open(str(ws / "reef.usda"))
    base = np.array(UsdGeom.PointInstancer(workspace_stage.GetPrimAtPath(
        f"/Reef/Population/{sid}")).GetPositionsAttr().Get())
    attr = inst.CreatePositionsAttr()
    for frame in (1, 24):
        attr.Set(Vt.Vec3fArray.FromNumpy(base + np.float32(0.01 * frame)), frame)
    stage.GetRootLayer().Save()
    manifest = json.loads((ws / "manifest.json").read_text())
    manifest["stages"]["animate"] = {"outputs": {"layer": "layers/animate.usdc"}}
    (ws / "manifest.json").write_text(json.dumps(manifest))
    out = tmp_path / "pkg"
    r = runner.invoke(app, ["package", str(ws), "--out", str(out), "-q"])
    assert r.exit_code == 0, r.output
    root = Sdf.Layer.FindOrOpen(str(out / "reef.usda"))
    assert root.subLayerPaths[0] == "./layers/animate.usdc"
    assert (root.startTimeCode, root.endTimeCode, root.timeCodesPerSecond) == (1, 24, 24)
    assert filecmp.cmp(out / "layers/animate.usdc", ws / "layers/animate.usdc", shallow=False)
    pkg = Usd.Stage.Open(str(out / "reef.usda"))
    positions = UsdGeom.PointInstancer(pkg.GetPrimAtPath(f"/Reef/Population/{sid}")) \
        .GetPositionsAttr()
    assert positions.GetTimeSamples() == [1.0, 24.0]
    np.testing.assert_allclose(np.array(positions.Get(24)), base + 0.24, atol=1e-5)
    from reefcli.package.validate import validate

    assert [p.line() for p in validate(out)[0]] == []


def test_a_carried_layer_that_points_outside_is_refused(workspace, runner, tmp_path):
    from pxr import Usd

    ws = tmp_path / "outside"
    shutil.copytree(workspace, ws)
    stage = Usd.Stage.CreateNew(str(ws / "layers/animate.usdc"))
    stage.OverridePrim("/Reef").GetReferences().AddReference("../elsewhere.usda")
    stage.GetRootLayer().Save()
    manifest = json.loads((ws / "manifest.json").read_text())
    manifest["stages"]["animate"] = {"outputs": {"layer": "layers/animate.usdc"}}
    (ws / "manifest.json").write_text(json.dumps(manifest))
    r = runner.invoke(app, ["package", str(ws), "--out", str(tmp_path / "p")])
    assert r.exit_code == 2
    assert r.output.strip() == (f"error: {ws / 'layers/animate.usdc'}: refers to "
                                f"'../elsewhere.usda', which a package cannot carry (a carried "
                                f"stage layer must be self-contained)")


# -- quaternions: the Vt layout -------------------------------------------------------------
def test_quath_rows_are_imaginary_then_real():
    from pxr import Gf

    from reefcli.io import sdf

    q = sdf.quath(np.array([[0.0, 0.0, np.sin(0.3), np.cos(0.3)]]))[0]
    assert q == Gf.Quath(np.cos(0.3), Gf.Vec3h(0.0, 0.0, np.sin(0.3)))


# -- the other bundled sites ----------------------------------------------------------------
@pytest.mark.parametrize("preset", ["atoll", "patch", "barrier"])
def test_a_package_of_every_bundled_site_validates(preset, runner, tmp_path):
    """Each site's reef (with two species, one with tips, to keep the bake short) packages
    into a folder and a usdz that validate clean and hold the whole population."""
    from pxr import UsdGeom

    from reefcli.data import data_dir
    from reefcli.package.validate import validate
    from reefcli.terrain import generate
    from tests.conftest import write_depth

    species = tmp_path / "species"
    species.mkdir()
    for sid in ("porites_lobata", "xenia_umbellata"):
        shutil.copyfile(data_dir("species") / f"{sid}.yaml", species / f"{sid}.yaml")
    exr = write_depth(tmp_path / "depth.exr", np.nan_to_num(generate(preset, 48, 2.0, 1)), 2.0)
    ws = tmp_path / "reef"
    for args in (["simulate", str(exr), "--site", preset, "--species", str(species), "--steps",
                  "3", "--count", "300", "--out", str(ws), "-q"],
                 ["decode", str(ws), "--variants", "2", "--jobs", "1", "-q"],
                 ["bake", str(ws), "--jobs", "1", "-q"],
                 ["package", str(ws), "--out", str(tmp_path / "pkg"), "-q"],
                 ["package", str(ws), "--usdz", str(tmp_path / "reef.usdz"), "-q"]):
        r = runner.invoke(app, args)
        assert r.exit_code == 0, (args[0], r.output)
    population = np.load(ws / "population.npz")
    for package in (tmp_path / "pkg", tmp_path / "reef.usdz"):
        assert [p.line() for p in validate(package)[0]] == []
        stage = _open(package)
        for k, sid in enumerate(population["species_ids"]):
            inst = UsdGeom.PointInstancer(stage.GetPrimAtPath(f"/Reef/Population/{sid}"))
            assert len(inst.GetProtoIndicesAttr().Get()) == np.sum(population["species"] == k)
