"""The GPU fine level on Mesa llvmpipe (or any GL 4.3 driver): shaders, PN-AEN tessellation
(crack-free across patches and UV seams, with and without the skin), factors and culling, the
offline expansion, frames of a small baked reef against the water optics in numpy, the
`render` and `sheet` commands. Every GL test checks ctx.error."""

from __future__ import annotations

import itertools
import json
import math
import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from reefcli.render.camera import Camera
from reefcli.render.look import Look
from tests.conftest import slope_inputs

SPECIES = ("acanthaster_planci", "diadema_setosum", "heteractis_magnifica", "xenia_umbellata")
SIZE = (160, 120)


# -- a small baked reef: four bundled species on a gentle slope ----------------------------------
@pytest.fixture(scope="module")
def reef_work(tmp_path_factory) -> Path:
    from reefcli.pipeline import Reef, run_until
    from reefcli.report import Reporter

    gen = np.random.default_rng(1)
    rows = ["x,y,species,radius,age"]
    radius = {"acanthaster_planci": 0.15, "diadema_setosum": 0.08,
              "heteractis_magnifica": 0.25, "xenia_umbellata": 0.05}
    for i in range(16):
        sid = SPECIES[i % 4]
        x, y = 12 + gen.uniform(-3, 3), 12 + gen.uniform(-3, 3)
        rows.append(f"{x:.3f},{y:.3f},{sid},{radius[sid] * gen.uniform(0.8, 1.2):.3f},20")
    root = slope_inputs(tmp_path_factory.mktemp("reef"), SPECIES, rows, (4.0, 9.0))
    run_until(Reef(work=root / "reef", depth=root / "depth.exr", species=root / "species",
                   steps=0, initial=root / "initial.csv", seed=3, variants=3, jobs=1), "bake",
              Reporter(quiet=True))
    return root / "reef"


@pytest.fixture(scope="module")
def reef(reef_work):
    from reefcli.render.scene import load_reef

    return load_reef(reef_work)


@pytest.fixture(scope="module")
def renderer(gl_ctx, reef):
    from reefcli.render.frame import Renderer

    r = Renderer(gl_ctx, reef)
    yield r
    r.release()


@pytest.fixture(scope="module")
def starfish(reef):
    """A real decoded base mesh with UV seams, its PN-AEN patches and its baked skin."""
    from reefcli.gl.expand import param_from_skin
    from reefcli.gl.pnaen import build_patches

    arrays = reef.decoded["acanthaster_planci"]
    v = int(np.argmax(np.diff(arrays["triangle_offsets"])))
    ps = slice(int(arrays["point_offsets"][v]), int(arrays["point_offsets"][v + 1]))
    ts = slice(int(arrays["triangle_offsets"][v]), int(arrays["triangle_offsets"][v + 1]))
    mesh = (arrays["points"][ps], arrays["normals"][ps], arrays["triangles"][ts],
            arrays["uv"][ts])
    return mesh, build_patches(*mesh), param_from_skin(reef.skins["acanthaster_planci"])


def looking_at(target, distance: float, yaw: float = 30.0, pitch: float = -25.0,
               size=SIZE) -> Camera:
    y, p = math.radians(yaw), math.radians(pitch)
    forward = np.array([math.cos(p) * math.cos(y), math.cos(p) * math.sin(y), math.sin(p)])
    eye = np.asarray(target, float) - forward * distance
    return Camera(tuple(eye.tolist()), yaw, pitch, 60.0, *size, near=0.01, far=200.0)


# -- shaders ------------------------------------------------------------------------------------
PROGRAMS = [
    ("base", {}, ("VERTEX_SHADER", "TESS_CONTROL_SHADER", "TESS_EVALUATION_SHADER",
                  "FRAGMENT_SHADER")),
    ("base", {"BASE_PLAIN": 1}, ("VERTEX_SHADER", "FRAGMENT_SHADER")),
    ("base", {"BASE_PLAIN": 1, "CAPTURE_ALBEDO": 1}, ("VERTEX_SHADER", "FRAGMENT_SHADER")),
    ("base", {"LOD_FADE": 1}, ("VERTEX_SHADER", "TESS_CONTROL_SHADER",
                               "TESS_EVALUATION_SHADER", "FRAGMENT_SHADER")),
    ("base", {"BASE_PLAIN": 1, "LOD_FADE": 1}, ("VERTEX_SHADER", "FRAGMENT_SHADER")),
    ("base", {"EXPAND_CAPTURE": 1}, ("VERTEX_SHADER", "TESS_CONTROL_SHADER",
                                     "TESS_EVALUATION_SHADER", "GEOMETRY_SHADER")),
    ("base", {"WIREFRAME": 1}, ("VERTEX_SHADER", "TESS_CONTROL_SHADER",
                                "TESS_EVALUATION_SHADER", "GEOMETRY_SHADER", "FRAGMENT_SHADER")),
    ("base", {"BASE_PLAIN": 1, "WIREFRAME": 1}, ("VERTEX_SHADER", "GEOMETRY_SHADER",
                                                 "FRAGMENT_SHADER")),
    ("terrain", {}, ("VERTEX_SHADER", "TESS_CONTROL_SHADER", "TESS_EVALUATION_SHADER",
                     "FRAGMENT_SHADER")),
    ("terrain", {"WIREFRAME": 1}, None),
    ("expand", {}, None), ("mesh", {}, None), ("snow", {}, None), ("caustics_bake", {
        "SIZE": 16, "LAYERS": 4}, None),
    ("post", {}, None), ("post", {"BACKGROUND": 1}, None), ("post", {"GOD_RAYS": 1}, None),
]


@pytest.mark.parametrize(("name", "defines", "stages"), PROGRAMS,
                         ids=[f"{n}-{'-'.join(d) or 'plain'}" for n, d, _s in PROGRAMS])
def test_programs_compile_and_link(gl_ctx, name, defines, stages):
    import moderngl

    from reefcli.gl.programs import compile_program

    prog = compile_program(gl_ctx, name, defines, stages=stages)
    if name in ("expand", "caustics_bake"):
        assert isinstance(prog, moderngl.ComputeShader)
    else:
        assert isinstance(prog, moderngl.Program)
        assert "FrameBlock" in prog  # every reef program reads the shared frame block
    prog.release()
    assert gl_ctx.error == "GL_NO_ERROR"


def test_recompile_is_all_or_none_from_the_context_folder(gl_ctx, tmp_path):
    """A context reads its programs from the folder use_shader_dir gives it; after an edit,
    recompile_programs brings every cached variant up to date, and a broken edit leaves the
    cache as it was, with the error at file:line."""
    import reefcli.gl.programs as programs
    from reefcli.errors import ReefError
    from reefcli.gl.context import create_context

    (tmp_path / "include").mkdir()
    src = ("#ifdef VERTEX_SHADER\nvoid main() { gl_Position = vec4(0); }\n#endif\n"
           "#ifdef FRAGMENT_SHADER\nout vec4 c;\nvoid main() { c = vec4(COLOR); }\n#endif\n")
    (tmp_path / "flat.glsl").write_text(src.replace("COLOR", "1.0"))
    ctx = create_context()
    try:
        programs.use_shader_dir(ctx, tmp_path)
        first = programs.load_program(ctx, "flat", {"A": 1})
        assert programs.load_program(ctx, "flat", {"A": 1}) is first
        (tmp_path / "flat.glsl").write_text(src.replace("COLOR", "undefined_thing"))
        with pytest.raises(ReefError, match=r"flat.glsl:6:\d+: error"):
            programs.recompile_programs(ctx)
        assert programs.load_program(ctx, "flat", {"A": 1}) is first  # the last good one
        (tmp_path / "flat.glsl").write_text(src.replace("COLOR", "0.5"))
        assert programs.recompile_programs(ctx) == 1
        again = programs.load_program(ctx, "flat", {"A": 1})
        assert again is not first and programs._released(first)
        assert ctx.error == "GL_NO_ERROR"
    finally:
        ctx.release()


def test_loader_errors_name_the_file_and_the_log(gl_ctx, tmp_path, monkeypatch):
    import reefcli.gl.programs as programs
    from reefcli.errors import ReefError

    (tmp_path / "include").mkdir()
    (tmp_path / "bad.glsl").write_text(
        '#include "ok.glsl"\n#ifdef VERTEX_SHADER\nvoid main() { gl_Position = vec4(0); }\n'
        "#endif\n#ifdef FRAGMENT_SHADER\nout vec4 c;\nvoid main() { c = undefined_thing; }\n"
        "#endif\n")
    (tmp_path / "include" / "ok.glsl").write_text("float ok() { return 1.0; }\n")
    (tmp_path / "loop.glsl").write_text('#include "a.glsl"\n#ifdef VERTEX_SHADER\n#endif\n')
    (tmp_path / "include" / "a.glsl").write_text('#include "b.glsl"\n')
    (tmp_path / "include" / "b.glsl").write_text('#include "a.glsl"\n')
    (tmp_path / "missing.glsl").write_text('#ifdef VERTEX_SHADER\n#include "nope.glsl"\n#endif\n')
    monkeypatch.setattr(programs, "data_dir", lambda _kind: tmp_path)
    with pytest.raises(ReefError) as bad:
        programs.load_program(gl_ctx, "bad")
    message = str(bad.value)
    assert str(tmp_path / "bad.glsl") in message
    assert "fragment stage" in message and "undefined_thing" in message
    assert "bad.glsl:7:" in message  # the driver's source:line, as file:line
    assert "\n" not in message  # one line, as every ReefError
    with pytest.raises(ReefError, match=r"include/b.glsl:1: circular #include of a.glsl "
                                        r"\(loop.glsl -> a.glsl -> b.glsl -> a.glsl\)"):
        programs.load_program(gl_ctx, "loop")
    with pytest.raises(ReefError, match=r"missing.glsl:2: #include \"nope.glsl\": no such file"):
        programs.load_program(gl_ctx, "missing")
    with pytest.raises(ReefError, match="no such shader program"):
        programs.load_program(gl_ctx, "absent")
    assert gl_ctx.error == "GL_NO_ERROR"


# -- PN-AEN patches -------------------------------------------------------------------------------
def test_patches_pair_every_edge_with_its_opposite_half(starfish):
    (points, _normals, triangles, _uv), mesh, _param = starfish
    vp = mesh.vertex_point
    corners = vp[mesh.patches[:, :3].astype(np.int64)]
    assert np.array_equal(corners, triangles)  # the patch corners are the triangle
    for e in range(3):
        a, b = triangles[:, e], triangles[:, (e + 1) % 3]
        # entries 3+2e, 4+2e: the neighbour's vertices at b and at a
        assert np.array_equal(vp[mesh.patches[:, 3 + 2 * e].astype(np.int64)], b)
        assert np.array_equal(vp[mesh.patches[:, 4 + 2 * e].astype(np.int64)], a)
    # The mesh really has UV seams: points with several corner UVs, so several vertices.
    assert len(mesh.vertices) > len(points)
    dom = mesh.vertices[:, 12:14]
    for p in np.unique(vp[np.flatnonzero(np.bincount(vp) > 1)])[:20]:
        assert (dom[vp == p] == dom[vp == p][0]).all()  # one dominant uv per point


def _edge_points(cap, triangles):
    """{(undirected base edge, patch): set of vertex positions (exact bytes) on it}."""
    found = {}
    for t in range(len(cap.patch)):
        patch = int(cap.patch[t])
        tri = triangles[patch]
        for k in range(3):
            w = cap.coord[t, k]
            for opposite in range(3):
                if w[opposite] != 0.0:
                    continue
                e = (opposite + 1) % 3  # the edge from corner e to e+1 misses corner e+2
                a, b = int(tri[e]), int(tri[(e + 1) % 3])
                key = ((min(a, b), max(a, b)), patch)
                found.setdefault(key, set()).add(cap.position[t, k].tobytes())
    return found


@pytest.mark.parametrize("skin", [False, True], ids=["smooth", "displaced"])
def test_tessellation_is_crack_free_across_patches_and_seams(gl_ctx, starfish, skin):
    from reefcli.render.capture import capture

    (points, _n, triangles, _uv), mesh, param = starfish
    centre = points.mean(axis=0)
    size = float(np.ptp(points, axis=0).max())
    # Close to one arm: edge factors run from the cap (16) down to 1 across the mesh.
    camera = looking_at(centre + np.array([size * 0.4, 0, 0]), size * 0.6, size=(640, 480))
    cap = capture(gl_ctx, mesh, camera, param=param if skin else None, cull=False)
    assert gl_ctx.error == "GL_NO_ERROR"
    assert np.isfinite(cap.position).all()
    edges = _edge_points(cap, triangles.astype(np.int64))
    by_edge = {}
    for (edge, _patch), pts in edges.items():
        by_edge.setdefault(edge, []).append(pts)
    segments = set()
    seam_edges = 0
    vid = mesh.patches.astype(np.int64)
    own = {}
    for t in range(len(triangles)):
        for e in range(3):
            a, b = int(triangles[t, e]), int(triangles[t, (e + 1) % 3])
            own.setdefault((min(a, b), max(a, b)), []).append(
                tuple(sorted((vid[t, e], vid[t, (e + 1) % 3]))))
    for edge, sides in by_edge.items():
        assert len(sides) == 2, f"edge {edge} seen by {len(sides)} patches"
        assert sides[0] == sides[1], f"crack on edge {edge}"  # bit-identical vertices
        segments.add(len(sides[0]) - 1)
        seam_edges += own[edge][0] != own[edge][1]
    assert len(by_edge) == len(triangles) * 3 // 2  # every edge of the closed mesh
    assert seam_edges > 10  # the check covered edges whose two sides have different UVs
    assert min(segments) == 1 and max(segments) >= 8  # neighbours disagreed in factor


def test_displacement_moves_the_surface_by_the_skin(gl_ctx, starfish):
    from reefcli.render.capture import capture

    (points, _n, _t, _uv), mesh, param = starfish
    camera = looking_at(points.mean(0), 1.0)
    smooth = capture(gl_ctx, mesh, camera, fixed_level=4, cull=False)
    spiny = capture(gl_ctx, mesh, camera, param=param, fixed_level=4, cull=False)
    assert gl_ctx.error == "GL_NO_ERROR"
    key = np.lexsort((smooth.coord[:, 0, 1], smooth.coord[:, 0, 0], smooth.patch))
    key2 = np.lexsort((spiny.coord[:, 0, 1], spiny.coord[:, 0, 0], spiny.patch))
    offset = np.linalg.norm(spiny.position[key2] - smooth.position[key], axis=-1)
    h = float(np.abs(param.height).max())
    assert offset.max() == pytest.approx(h, rel=0.1)  # instance scale 1: the map's metres
    assert offset.max() <= h * 1.001


def test_factor_grows_as_the_camera_approaches_and_culled_patches_emit_nothing(gl_ctx,
                                                                               starfish):
    from reefcli.render.capture import capture

    (points, _n, _t, _uv), mesh, _param = starfish
    centre = points.mean(axis=0)
    size = float(np.ptp(points, axis=0).max())
    counts, per_patch = [], []
    for distance in (40 * size, 6 * size, 2 * size, 1.0 * size):
        cap = capture(gl_ctx, mesh, looking_at(centre, distance, size=(640, 480)), cull=False)
        counts.append(cap.primitives)
        per_patch.append(np.bincount(cap.patch, minlength=len(mesh.patches)))
    assert counts[0] == len(mesh.patches)  # far: factor 1, the base mesh
    assert counts == sorted(counts) and counts[-1] > 4 * counts[0]
    for far, near in itertools.pairwise(per_patch):
        assert (near >= far).all()  # no patch gets coarser as the camera comes closer

    behind = Camera(tuple((centre - [2 * size, 0, 0]).tolist()), 180.0, 0.0, 60.0, 640, 480,
                    near=0.01)  # looking along -x, the mesh at +x
    assert capture(gl_ctx, mesh, behind).primitives == 0  # every patch culled
    # Half in view: patches whose bounding sphere is outside a plane emit nothing.
    camera = Camera(tuple((centre - [0, 3 * size, 0]).tolist()), 90.0 + 16.0, 0.0, 30.0,
                    640, 480, near=0.01)
    cap = capture(gl_ctx, mesh, camera, cull=True)
    p = mesh.vertices[mesh.patches[:, :3].astype(np.int64), :3].astype(np.float64)
    c = p.mean(axis=1)
    r = np.linalg.norm(p - c[:, None], axis=2).max(axis=1) * 1.25
    planes = camera.frustum_planes().astype(np.float64)
    outside = ((c @ planes[:, :3].T + planes[:, 3]) < -r[:, None]).any(axis=1)
    emitted = np.unique(cap.patch)
    assert outside.sum() > 10 and len(emitted) > 10
    assert not outside[emitted].any()
    assert gl_ctx.error == "GL_NO_ERROR"


# -- offline expansion ----------------------------------------------------------------------------
@pytest.mark.parametrize("level", [1, 3, 6])
def test_expand_offline_is_watertight_with_the_predicted_count(gl_ctx, starfish, level):
    import trimesh

    from reefcli.gl.expand import expand_full, expand_offline, expanded_triangle_count

    (points, normals, triangles, uv), _mesh, param = starfish
    base_volume = trimesh.Trimesh(points, triangles, process=False).volume
    volumes = []
    for skin in (None, param):
        out = expand_full(points, normals, triangles, uv, skin, level, ctx=gl_ctx)
        assert len(out.triangles) == expanded_triangle_count(len(triangles), level)
        assert out.weld_gap == 0.0  # copies of every shared vertex coincide exactly
        m = trimesh.Trimesh(out.points, out.triangles, process=False)
        assert m.is_watertight and m.is_winding_consistent
        assert np.isfinite(out.points).all()
        assert np.allclose(np.linalg.norm(out.normals, axis=1), 1.0, atol=1e-4)
        volumes.append(m.volume)
    assert volumes[0] == pytest.approx(base_volume, rel=0.15)  # PN smoothing, no skin
    if level > 1:
        assert volumes[1] > volumes[0]  # spines stand out of the body
    a = expand_offline(points, normals, triangles, uv, param, level)
    b = expand_offline(points, normals, triangles, uv, param, level)
    assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))  # deterministic
    assert [x.dtype for x in a] == [np.float32, np.float32, np.float32, np.int32]
    assert gl_ctx.error == "GL_NO_ERROR"


def test_expand_offline_rejects_a_level_beyond_the_gl_limit(starfish):
    from reefcli.errors import ReefError
    from reefcli.gl.expand import expand_offline

    (points, normals, triangles, uv), _mesh, _param = starfish
    with pytest.raises(ReefError, match="expansion level 65: expected 1 to 64"):
        expand_offline(points, normals, triangles, uv, None, 65)


# -- frames ---------------------------------------------------------------------------------------
def reef_camera(reef, size=SIZE, back: float = 4.0, sid: str | None = None) -> Camera:
    """Looking at the largest individual (of ``sid``) from ``back`` metres."""
    sel = reef.species_members(sid) if sid else np.arange(len(reef.pop.x))
    i = int(sel[np.argmax(reef.pop.radius[sel])])
    target = (float(reef.pop.x[i]), float(reef.pop.y[i]), float(reef.z[i]) + 0.2)
    return looking_at(target, back, yaw=60.0, pitch=-20.0, size=size)


def _world_points(camera: Camera, depth: np.ndarray) -> np.ndarray:
    h, w = depth.shape
    xs = (np.arange(w) + 0.5) / w * 2 - 1
    ys = 1 - (np.arange(h) + 0.5) / h * 2  # row 0 is the top of the image
    ndc = np.stack(np.broadcast_arrays(xs[None, :], ys[:, None], depth * 2 - 1,
                                       np.ones_like(depth)), axis=-1)
    inv = np.linalg.inv(camera.view_projection().astype(np.float64))
    p = ndc @ inv.T
    return p[..., :3] / p[..., 3:4]


def test_water_attenuates_and_scatters_as_the_optics_in_numpy(gl_ctx, renderer, reef):
    base = Look(caustics=False, god_rays=False, snow=False)
    camera = reef_camera(reef, back=6.0)
    lit = renderer.render(camera, 0.0, Look(fog=False, caustics=False, god_rays=False,
                                            snow=False), keep_hdr=True)
    wet = renderer.render(camera, 0.0, base, keep_hdr=True)
    assert gl_ctx.error == "GL_NO_ERROR"
    assert np.array_equal(lit.depth, wet.depth)
    geometry = wet.depth < 1.0
    assert 0.2 < geometry.mean() < 0.99
    points = _world_points(camera, wet.depth)[geometry]
    # Without the water a surface is lit by the light of the surface, E0; with it by E0
    # exp(-Kd depth), then seen through the water between it and the eye.
    o = base.optics
    surface = lit.hdr[geometry][:, :3] * o.downwelling(-points[:, 2]) / np.asarray(
        o.sun_irradiance)
    expected = o.transmit(surface, camera.position, points)
    assert np.allclose(wet.hdr[geometry][:, :3], expected, rtol=2e-3, atol=2e-5)
    # Red dies first: the farther the surface, the less red against blue and green.
    dist = np.linalg.norm(points - np.asarray(camera.position), axis=1)
    rgb = wet.hdr[geometry][:, :3]
    near, far = dist < np.quantile(dist, 0.25), dist > np.quantile(dist, 0.75)
    ratio = rgb[:, 0] / (rgb[:, 1] + rgb[:, 2])
    assert ratio[far].mean() < 0.8 * ratio[near].mean()
    assert (rgb[far, 2] > rgb[far, 0]).all() and (rgb[far, 1] > rgb[far, 0]).all()


def test_open_water_is_the_in_scatter_integral(gl_ctx, renderer, reef):
    look = Look(caustics=False, god_rays=False, snow=False)
    camera = reef_camera(reef)
    up = Camera(camera.position, camera.yaw, 70.0, 60.0, *SIZE, far=camera.far)
    frame = renderer.render(up, 0.0, look, keep_hdr=True)
    assert gl_ctx.error == "GL_NO_ERROR"
    water = frame.depth >= 1.0
    assert water.mean() > 0.9
    far_points = _world_points(up, np.ones_like(frame.depth))
    dirs = far_points - np.asarray(up.position)
    dirs /= np.linalg.norm(dirs, axis=-1, keepdims=True)
    expected = look.optics.background(dirs, up.position[2], up.far)
    assert np.allclose(frame.hdr[water][:, :3], expected[water], rtol=2e-3, atol=1e-5)
    # Up through Snell's window the surface is bright; across the water it is dim.
    bright = frame.hdr[..., 2]
    assert bright[0].mean() > 2 * bright[-1].mean()


def test_reef_frame_is_not_blank_and_tinted_blue_green(gl_ctx, renderer, reef):
    frame = renderer.render(reef_camera(reef, size=(320, 240)), 1.5)
    assert gl_ctx.error == "GL_NO_ERROR"
    image = frame.image.astype(np.float64)
    assert image.std() > 8.0
    colours = np.unique(frame.image.reshape(-1, 3), axis=0)
    assert len(colours) > 500
    mean = image.reshape(-1, 3).mean(axis=0)
    assert mean[2] > mean[0] and mean[1] > mean[0]  # blue and green over red
    s = frame.stats
    assert s["primitives"] == sum(s["primitives_by_pass"].values()) > 0
    assert s["batches_drawn"] + s["batches_culled"] + s["batches_impostor_only"] == \
        s["batches_total"]
    assert sum(s["tip_instances_per_lod"]) > 0  # the Xenia and anemone tips
    assert isinstance(s["frame_gpu_ms"], float) or s["frame_gpu_ms"] == "unavailable"


def test_detail_culling_keeps_the_image_and_counts_every_individual(gl_ctx, renderer, reef):
    camera = reef_camera(reef, size=(320, 240), back=12.0)  # far: small individuals
    look = Look(snow=False)
    every = renderer.render(camera, 0.0, replace(look, detail_pixels=0.0))
    culled = renderer.render(camera, 0.0, replace(look, detail_pixels=2.0))
    s, e = culled.stats, every.stats
    assert e["base_instances_detail_culled"] == 0 < s["base_instances_detail_culled"]
    assert s["base_instances_drawn"] + s["base_instances_detail_culled"] == \
        e["base_instances_drawn"]
    diff = culled.image.astype(np.float64) - every.image.astype(np.float64)
    assert 10 * np.log10(255.0 ** 2 / max((diff ** 2).mean(), 1e-12)) >= 30.0


def test_expansion_adds_detail_where_the_reef_is_and_nowhere_else(gl_ctx, renderer, reef):
    camera = reef_camera(reef, size=(320, 240), back=0.5, sid="acanthaster_planci")
    look = Look(snow=False, quality=2.0)  # fine: a small image, the starfish's spines
    full = renderer.render(camera, 0.0, look, keep_hdr=True)
    base = renderer.render(camera, 0.0, look, expand=False, keep_hdr=True)
    assert gl_ctx.error == "GL_NO_ERROR"
    assert full.stats["primitives_by_pass"]["base"] > 2 * base.stats["primitives_by_pass"][
        "base"]
    assert full.stats["batches_tessellated"] > 0 and base.stats["batches_tessellated"] == 0
    # Where the individuals' boxes (and their tips) project on screen the images differ
    # (spines, bumps, tips); everywhere else (seabed and water) they are the same pixels.
    mask = np.zeros(full.depth.shape, bool)
    for lo, hi in _individual_boxes(reef):
        _mark_projection(mask, camera, lo, hi)
    diff = np.abs(full.image.astype(int) - base.image.astype(int)).max(axis=2)
    assert (diff > 24).sum() > 500  # the spines and the tips show
    assert mask.mean() < 0.5 and (diff[~mask] == 0).all()


def _individual_boxes(reef):
    from reefcli.formats.batches import posed_boxes, variant_boxes

    for sid in reef.species:
        sel = reef.species_members(sid)
        arrays = reef.decoded[sid]
        vlo, vhi = variant_boxes(arrays)
        var, scale = arrays["variant"], arrays["scale"].astype(np.float64)
        pos = np.stack([reef.pop.x[sel], reef.pop.y[sel], reef.z[sel]], 1)
        lo, hi = posed_boxes(vlo[var], vhi[var], scale, reef.pop.yaw[sel], pos,
                             reef.skins[sid].height_max * scale)
        yield from zip(lo, hi, strict=True)
    tips = reef.instances
    for p, length in zip(tips["position"], tips["scale"], strict=True):
        yield p - length, p + length


def _mark_projection(mask, camera, lo, hi) -> None:
    h, w = mask.shape
    corners = np.array([[x, y, z, 1.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                        for z in (lo[2], hi[2])])
    clip = corners @ camera.view_projection().astype(np.float64).T
    if (clip[:, 3] <= camera.near).all():
        return  # behind the camera
    if (clip[:, 3] <= camera.near).any():
        mask[:] = True  # around the eye: could cover anything
        return
    ndc = clip[:, :2] / clip[:, 3:4]
    x0, x1 = (ndc[:, 0].min() + 1) / 2 * w, (ndc[:, 0].max() + 1) / 2 * w
    y0, y1 = (1 - ndc[:, 1].max()) / 2 * h, (1 - ndc[:, 1].min()) / 2 * h
    mask[max(int(y0) - 2, 0):max(int(y1) + 3, 0), max(int(x0) - 2, 0):max(int(x1) + 3, 0)] = True


def test_frames_are_deterministic(gl_ctx, renderer, reef):
    camera = reef_camera(reef)
    a = renderer.render(camera, 2.0)
    b = renderer.render(camera, 2.0)
    c = renderer.render(camera, 3.0)  # caustics, snow and sway move with time
    assert gl_ctx.error == "GL_NO_ERROR"
    assert np.array_equal(a.image, b.image)
    assert not np.array_equal(a.image, c.image)


def test_far_batches_become_impostors(gl_ctx, renderer, reef):
    i = int(np.argmax(reef.pop.radius))
    target = (float(reef.pop.x[i]), float(reef.pop.y[i]), float(reef.z[i]))
    frame = renderer.render(looking_at(target, 60.0, pitch=-10.0), 0.0)
    assert gl_ctx.error == "GL_NO_ERROR"
    assert frame.stats["impostors_drawn"] > 0
    assert frame.stats["batches_impostor_only"] + frame.stats["batches_fading"] > 0


def test_fading_batches_drop_their_share_of_mesh_pixels(gl_ctx, renderer, reef):
    """Batches in the impostor band are drawn with the dithering program (the others without
    a discard, for the early depth test): a fade f keeps 1 - f of their pixels, at the same
    screen positions for every mesh, so the reef's coverage shrinks by exactly that share."""
    import moderngl

    from reefcli.gl.context import release_framebuffers

    size = (320, 240)
    camera = reef_camera(reef, size=size, back=1.5)
    look = Look()
    drawn = np.flatnonzero(renderer.visible_batches(camera))
    fbo = gl_ctx.framebuffer([gl_ctx.texture(size, 4)], gl_ctx.depth_texture(size))

    def coverage(f: float) -> int:
        fbo.use()
        fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
        renderer.bind_frame(camera, 0.0, look)
        gl_ctx.enable_only(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        fade = np.zeros(len(renderer.batch_species))
        fade[drawn] = f
        renderer.draw_base(drawn, True, camera, look, fade)
        alpha = np.frombuffer(fbo.read(components=4), np.uint8)[3::4]
        return int((alpha > 0).sum())

    full, half, quarter = coverage(0.0), coverage(0.5), coverage(0.25)
    assert gl_ctx.error == "GL_NO_ERROR"
    assert full > 2000
    assert half / full == pytest.approx(0.5, abs=0.03)
    assert quarter / full == pytest.approx(0.75, abs=0.03)
    release_framebuffers(gl_ctx, fbo)  # not while bound (context.release_framebuffers)


def test_impostors_capture_the_tips_of_their_batch(gl_ctx, reef):
    """A batch's impostor holds its tips (those not far below a texel of its frames): its
    silhouette agrees with the meshes and tips better than an impostor of the meshes alone."""
    from reefcli.render.frame import Renderer

    with_tips = Renderer(gl_ctx, reef, terrain=False)
    without = Renderer(gl_ctx, reef, terrain=False, impostor_tip_texels=math.inf)
    imp, toff = with_tips.impostors, reef.batches["tip_offsets"]
    texel = 2.0 * imp.radii / (imp.tile * imp.supersample)
    scale = np.asarray(reef.instances["scale"])
    captured = [int((scale[toff[b]:toff[b + 1]] >= 0.5 * texel[b]).sum())
                for b in range(len(imp))]
    b = int(np.argmax(captured))
    assert captured[b] > 100
    size, across = 240, 200.0  # near enough for the tips to cover pixels
    dist = 2 * imp.radii[b] * (size / 2 / math.tan(math.radians(30.0))) / across
    look = Look().plain()

    def silhouette(renderer, pixels: float) -> np.ndarray:
        renderer.impostors.impostor_pixels = pixels  # tiny: meshes only; huge: impostors
        masks = []
        for yaw, pitch in ((40.0, -35.0), (160.0, -60.0), (280.0, -20.0)):
            cam = looking_at(imp.centres[b], dist, yaw=yaw, pitch=pitch, size=(size, size))
            masks.append(renderer.render(cam, 0.0, look, keep_hdr=True).depth < 1.0)
        return np.stack(masks)

    meshes = silhouette(with_tips, 1e-3)
    tipped, bare = silhouette(with_tips, 1e5), silhouette(without, 1e5)
    assert gl_ctx.error == "GL_NO_ERROR"
    with_tips.release()
    without.release()

    def iou(a, c):
        return float((a & c).sum() / (a | c).sum())

    # Thin tips hardly move the outline of a 32-texel frame, but they add their pixels:
    # the tipped impostor covers about what the meshes and tips cover, the bare one less.
    assert meshes.sum() > 1000
    assert iou(tipped, meshes) >= max(0.7, iou(bare, meshes))
    missing = abs(int(meshes.sum()) - int(tipped.sum()))
    assert missing < 0.6 * abs(int(meshes.sum()) - int(bare.sum()))


# -- views and commands ---------------------------------------------------------------------------
def test_default_views_are_the_papers_four(reef_work, reef, tmp_path):
    from reefcli.render.views import PAPER_VIEWS, ensure_views, read_views

    work = tmp_path / "w"
    shutil.copytree(reef_work, work)
    views = ensure_views(work, reef)
    assert set(PAPER_VIEWS) <= set(views) and read_views(work) == views
    host = reef.clownfish_host()
    assert reef.species_ids[reef.pop.species[host]] == "heteractis_magnifica"
    v = views["clownfish"]
    target = np.array([reef.pop.x[host], reef.pop.y[host], reef.z[host]])
    eye = np.array(v["position"])
    assert np.linalg.norm(target - eye) < 4.0
    cam = Camera(tuple(eye), v["yaw"], v["pitch"], v["fov"])
    to_host = (target - eye) / np.linalg.norm(target - eye)
    assert math.degrees(math.acos(float(cam.forward @ to_host))) < 15.0
    for name in PAPER_VIEWS:  # every camera is in the water
        assert views[name]["position"][2] < 0.0
    # Floating looks down at the reef from a few metres over the bed, not into blue fog.
    from reefcli.render.views import _seabed

    f = views["floating"]
    over = f["position"][2] - _seabed(reef, *f["position"][:2])
    assert 0.5 < over <= 12.0 and -50.0 <= f["pitch"] <= -35.0
    # An edited view is kept; a broken file is refused with its field named.
    data = json.loads((work / "views.json").read_text())
    data["views"]["mine"] = {"position": [1, 2, -3], "yaw": 10, "pitch": 0, "fov": 50}
    (work / "views.json").write_text(json.dumps(data))
    assert ensure_views(work, reef)["mine"]["fov"] == 50
    # After a new simulation the chosen views are chosen again; a user's view stays.
    data = json.loads((work / "views.json").read_text())
    assert data["population_sha256"] and all(data["views"][n]["auto"] for n in PAPER_VIEWS)
    data["population_sha256"] = "0" * 64
    data["views"]["floating"]["position"] = [0.0, 0.0, -1.0]
    (work / "views.json").write_text(json.dumps(data))
    again = ensure_views(work, reef)
    assert again["floating"] == views["floating"] and again["mine"]["fov"] == 50
    data["views"]["mine"]["position"] = [1, 2]
    (work / "views.json").write_text(json.dumps(data))
    from reefcli.errors import ReefError

    with pytest.raises(ReefError, match=r"views.json: views.mine.position: expected \[x, y, z\]"):
        read_views(work)


def test_render_command_writes_png_and_stats(reef_work, tmp_path, runner):
    from PIL import Image

    from reefcli.cli.app import app

    out, stats = tmp_path / "f.png", tmp_path / "s.json"
    result = runner.invoke(app, ["render", str(reef_work), "--view", "clownfish", "--size",
                                 "160x90", "--out", str(out), "--stats", str(stats), "--time",
                                 "1", "-q"])
    assert result.exit_code == 0, result.output
    with Image.open(out) as im:
        assert im.size == (160, 90) and im.mode == "RGB"
    data = json.loads(stats.read_text())
    for key in ("primitives", "batches_drawn", "batches_culled", "tip_instances_per_lod",
                "impostors_drawn", "frame_cpu_ms", "frame_gpu_ms"):
        assert key in data
    assert isinstance(data["primitives"], int) and data["primitives"] > 0
    assert data["view"] == "clownfish" and data["size"] == [160, 90]
    for flags in (["--no-expand", "--wireframe"], ["--lod-colors"],
                  ["--camera", "12,8,-3,90,-20,50"]):
        result = runner.invoke(app, ["render", str(reef_work), "--size", "96x64", "--out",
                                     str(out), "-q", *flags])
        assert result.exit_code == 0, (flags, result.output)


@pytest.mark.parametrize(("args", "message"), [
    (["--view", "nowhere"], "--view 'nowhere': no such view in"),
    (["--camera", "1,2,3"], "--camera '1,2,3': expected x,y,z,yaw,pitch[,fov]"),
    (["--camera", "1,2,3,4,95"], "pitch 95.0 must be between -90 and 90"),
    (["--size", "big"], "--size 'big': expected WIDTHxHEIGHT"),
    (["--view", "floating", "--camera", "1,2,-3,0,0"], "give either --view or --camera"),
])
def test_render_command_refuses_bad_arguments(reef_work, tmp_path, runner, args, message):
    from reefcli.cli.app import app

    out = tmp_path / "f.png"
    result = runner.invoke(app, ["render", str(reef_work), "--out", str(out), *args])
    assert result.exit_code == 2
    assert message in result.output
    assert not out.exists()


def test_render_needs_a_baked_workspace(tmp_path, runner, ramp_exr):
    from reefcli.cli.app import app

    work = tmp_path / "w"
    assert runner.invoke(app, ["simulate", str(ramp_exr), "--steps", "1", "--count", "20",
                               "--out", str(work), "-q"]).exit_code == 0
    result = runner.invoke(app, ["render", str(work), "--out", str(tmp_path / "f.png")])
    assert result.exit_code == 2
    assert "stage 'decode' has not run in this workspace" in result.output


def test_sheet_command_has_a_row_per_species(reef_work, tmp_path, runner):
    from PIL import Image

    from reefcli.cli.app import app
    from reefcli.render.sheet import COLUMNS, LABEL_PX

    out = tmp_path / "sheet.png"
    result = runner.invoke(app, ["sheet", str(reef_work), "-o", str(out), "--cell", "96",
                                 "-q"])
    assert result.exit_code == 0, result.output
    with Image.open(out) as im:
        image = np.asarray(im.convert("RGB"))
    assert image.shape == (LABEL_PX + len(SPECIES) * (96 + LABEL_PX), 96 * len(COLUMNS), 3)
    for r in range(len(SPECIES)):
        top = LABEL_PX + r * (96 + LABEL_PX) + LABEL_PX
        cells = [image[top:top + 96, c * 96:(c + 1) * 96] for c in range(len(COLUMNS))]
        for cell in cells:
            assert cell.std() > 5.0  # something drawn in every picture
        # The GPU details change the wireframe (more, finer edges), most on the starfish.
        change = np.abs(cells[0].astype(int) - cells[1].astype(int)).mean()
        assert change > (1.0 if SPECIES[r] == "acanthaster_planci" else 0.0)


def test_displacement_near_a_pole_stays_finite():
    """A sea-fan variant whose interpolated tangent vanishes beside a pole vertex (normal -z,
    u 0.94 and 0.06 meeting there): the displaced expansion must stay finite and closed."""
    import trimesh

    from reefcli.bake.skin import bake_skin
    from reefcli.gl.expand import expand_offline
    from reefcli.species.load import load_species_dir

    species = {s.id: s for _p, s in load_species_dir()}["annella_mollis"]
    mesh = np.load(Path(__file__).parent / "data" / "pole_mesh.npz")
    points, normals, _uv, triangles = expand_offline(
        mesh["points"], mesh["normals"], mesh["triangles"], mesh["uv"],
        bake_skin(species, 0), 4)
    assert np.isfinite(points).all() and np.isfinite(normals).all()
    assert trimesh.Trimesh(points, triangles, process=False).is_watertight


# -- per-individual culling -----------------------------------------------------------------------
def test_rows_to_draw_skips_the_off_screen_and_the_sub_pixel_individuals():
    from types import SimpleNamespace

    from reefcli.render.meshes import rows_to_draw

    camera = Camera((0.0, 0.0, 0.0), 0.0, 0.0, 60.0, 200, 100, near=0.01, far=100.0)
    centres = np.array([[5.0, 0, 0], [-5.0, 0, 0], [50.0, 0, 0], [5.0, 0, 4.0]])
    half = np.array([0.5, 0.5, 0.5, 0.5])[:, None] * [1.0, 1.0, 1.0]
    half[2] = 0.01  # 50 m away, 0.035 m across: about a tenth of a pixel
    geom = SimpleNamespace(instances=np.ones((4, 5), np.float32), row_edge=np.full(4, 0.1),
                           row_lo=centres - half, row_hi=centres + half)
    ppm = camera.projection()[1, 1] * camera.height / 2.0
    rows = np.arange(4)
    inside, big = rows_to_draw(geom, rows, camera.frustum_planes(), camera.position, ppm,
                               0.0, 1.0)
    # in front; behind the eye; far and tiny; above the view (the 30 degree half-height at
    # x = 5.5 ends at z = 3.18, 0.32 below the box) until a displacement reach of 1 m
    assert inside.tolist() == [True, False, True, False]
    assert big.tolist() == [True, True, False, True]
    far_px = (np.linalg.norm(2 * half[2]) + 2 * 0.025) * ppm / (50.0 - 0.01)
    assert far_px < 1.0
    inside, big = rows_to_draw(geom, rows, camera.frustum_planes(), camera.position, ppm,
                               1.0, 0.0)
    assert inside.tolist() == [True, False, True, True] and big.all()
