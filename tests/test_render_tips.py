"""Tips by two-pass instancing on llvmpipe: GPU culling against the numpy reference (both
methods), LOD streams, indirect commands, pixels, determinism, input errors."""

from __future__ import annotations

import numpy as np
import pytest

from reefcli.errors import ReefError
from reefcli.render.camera import Camera

W, H = 160, 120
LOD_PIXELS = (24.0, 6.0)
LOD_RAMP = [(0.1, 0.8, 0.2), (0.9, 0.9, 0.1), (1.0, 0.5, 0.1)]  # lighting.glsl lod_color(0..2)


@pytest.fixture(autouse=True)
def clean_gl(gl_ctx):
    """The context is shared with the other GL test files: start each test on a framebuffer
    of ours with no error left pending by an earlier test."""
    framebuffer(gl_ctx, (W, H)).use()
    for _ in range(16):
        if gl_ctx.error == "GL_NO_ERROR":
            break


def tip_mesh(segments: int, radius: float):
    """A closed cone standing on the origin, length 1 along +z: (vertices (n, 8), indices)."""
    a = 2 * np.pi * np.arange(segments) / segments
    ring = np.stack([radius * np.cos(a), radius * np.sin(a), np.zeros(segments)], axis=1)
    normals = np.stack([np.cos(a), np.sin(a), np.full(segments, radius)], axis=1)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    pts = np.concatenate([[[0, 0, 0]], ring, [[0, 0, 1]]])
    nrm = np.concatenate([[[0, 0, -1]], normals, [[0, 0, 1]]])
    uv = np.stack([np.linspace(0, 1, segments + 2), pts[:, 2]], axis=1)
    k = np.arange(segments)
    tris = np.concatenate([np.stack([1 + k, 1 + (k + 1) % segments, np.full(segments, segments
                                                                          + 1)], axis=1),
                           np.stack([np.zeros(segments, int), 1 + (k + 1) % segments, 1 + k],
                                    axis=1)])
    return np.concatenate([pts, nrm, uv], axis=1).astype(np.float32), tris.ravel()


def make_atlas(types: int = 3, lod_pixels=LOD_PIXELS, radius: float = 0.12) -> dict:
    lods = len(lod_pixels) + 1
    verts, idx, ranges = [], [], np.zeros((types, lods, 3), np.int64)
    nv = ni = 0
    for t in range(types):
        for lod, segments in enumerate([16 + 2 * t, 8, 6, 4, 3][-lods:]):
            v, i = tip_mesh(segments, radius + 0.03 * t)
            ranges[t, lod] = (ni, len(i), nv)
            verts.append(v)
            idx.append(i)
            nv, ni = nv + len(v), ni + len(i)
    bound = np.array([np.hypot(radius + 0.03 * t, 0.5) for t in range(types)], np.float32)
    return {"tip_types": np.array([f"sp{t}:polyp" for t in range(types)]),
            "vertices": np.concatenate(verts), "indices": np.concatenate(idx).astype(np.uint32),
            "ranges": ranges, "bound_radius": bound,
            "lod_pixels": np.array(lod_pixels, np.float32)}


def random_quaternions(gen, n):
    q = gen.normal(size=(n, 4))
    return (q / np.linalg.norm(q, axis=1, keepdims=True)).astype(np.float16)


def random_instances(n: int, seed: int, types: int = 3) -> dict:
    """Tips scattered around CAMERA's view axis at distances from 0.5 to 40 m (log-uniform),
    so every LOD and both sides of every frustum plane are well populated."""
    gen = np.random.default_rng(seed)
    spread = gen.normal(size=(n, 3)) * 0.6 + np.asarray(CAMERA.forward)
    spread /= np.linalg.norm(spread, axis=1, keepdims=True)
    dist = np.exp(gen.uniform(np.log(0.5), np.log(40.0), n))[:, None]
    return {"position": (np.asarray(CAMERA.position) + spread * dist).astype(np.float32),
            "orientation": random_quaternions(gen, n),
            "scale": np.exp(gen.uniform(np.log(0.02), np.log(0.6), n)).astype(np.float32),
            "type": gen.integers(0, types, n).astype(np.uint16),
            "phase": gen.uniform(0, 1, n).astype(np.float16),
            "individual": np.arange(n, dtype=np.uint32)}


CAMERA = Camera((0.0, -8.0, -4.0), yaw=90.0, pitch=-12.0, fov=55.0, width=W, height=H)


@pytest.fixture(scope="module")
def crowd(gl_ctx):
    from reefcli.render.tips import TipPass

    tips = TipPass(gl_ctx, make_atlas(), random_instances(20000, 7))
    yield tips
    tips.release()


def decided(ref: dict) -> np.ndarray:
    """Instances far enough from every decision that float rounding cannot flip them."""
    return (np.abs(ref["plane_margin"]) > 1e-4) & (ref["lod_margin"] > 1e-5)


@pytest.mark.parametrize("method", ["compute", "feedback"])
def test_cull_keeps_exactly_the_instances_inside_the_frustum(gl_ctx, crowd, method):
    ref = crowd.reference(CAMERA)
    sure = decided(ref)
    assert sure.mean() > 0.995
    # The scene must exercise every outcome, or the comparison proves little.
    assert 0.2 < ref["visible"].mean() < 0.8
    assert set(np.unique(ref["lod"][ref["visible"]])) == {0, 1, 2}

    crowd.cull(CAMERA, method)
    got = np.full(crowd.count, -1)
    for t in range(3):
        for lod in range(3):
            got[crowd.stream(t, lod)] = lod
    np.testing.assert_array_equal((got >= 0)[sure], ref["visible"][sure])
    np.testing.assert_array_equal(got[sure], ref["lod"][sure])
    assert gl_ctx.error == "GL_NO_ERROR"


@pytest.mark.parametrize("method", ["compute", "feedback"])
def test_detail_culling_drops_exactly_the_instances_under_min_pixels(gl_ctx, method):
    from reefcli.render.tips import TipPass

    tips = TipPass(gl_ctx, make_atlas(), random_instances(8000, 11), min_pixels=2.0)
    ref = tips.reference(CAMERA)
    plain = TipPass(gl_ctx, make_atlas(), random_instances(8000, 11)).reference(CAMERA)
    dropped = plain["visible"] & ~ref["visible"]
    assert dropped.sum() > 500  # the threshold matters in this scene
    tips.cull(CAMERA, method)
    got = np.zeros(tips.count, bool)
    for t in range(3):
        for lod in range(3):
            got[tips.stream(t, lod)] = True
    sure = decided(ref)
    assert sure.mean() > 0.995
    np.testing.assert_array_equal(got[sure], ref["visible"][sure])
    tips.release()
    assert gl_ctx.error == "GL_NO_ERROR"


def test_more_lods_than_vertex_streams_take_more_feedback_runs(gl_ctx):
    from reefcli.render.tips import TipPass

    # Five LODs: Mesa has 4 vertex streams, so LODs 0-3 go in one run and LOD 4 in another.
    atlas = make_atlas(2, (40.0, 20.0, 10.0, 5.0))
    tips = TipPass(gl_ctx, atlas, random_instances(6000, 5, types=2), method="feedback")
    ref = tips.reference(CAMERA)
    assert set(np.unique(ref["lod"][ref["visible"]])) == {0, 1, 2, 3, 4}
    tips.cull(CAMERA)
    assert [n for _base, n in tips.culler().runs] == [4, 1]
    got = np.full(tips.count, -1)
    for t in range(2):
        for lod in range(5):
            got[tips.stream(t, lod)] = lod
    sure = decided(ref)
    np.testing.assert_array_equal(got[sure], ref["lod"][sure])
    tips.release()
    assert gl_ctx.error == "GL_NO_ERROR"


@pytest.mark.parametrize("method", ["compute", "feedback"])
def test_lod_streams_partition_the_visible_instances(gl_ctx, crowd, method):
    crowd.cull(CAMERA, method)
    streams = {(t, lod): crowd.stream(t, lod) for t in range(3) for lod in range(3)}
    everything = np.concatenate(list(streams.values()))
    assert len(everything) == len(np.unique(everything))  # nobody in two streams or twice
    kind = crowd.instances.type
    ref = crowd.reference(CAMERA)
    for (t, lod), members in streams.items():
        assert (kind[members] == t).all()
        sure = decided(ref)[members]
        assert (ref["lod"][members][sure] == lod).all()
    stats = crowd.stats()
    assert stats["method"] == method
    assert stats["visible"] == len(everything) == sum(stats["per_lod"])
    assert stats["per_lod"] == [sum(len(streams[t, lod]) for t in range(3)) for lod in range(3)]
    assert stats["culled"] == crowd.count - len(everything)
    assert gl_ctx.error == "GL_NO_ERROR"


def test_both_methods_fill_the_same_streams(gl_ctx, crowd):
    found = {}
    for method in ("compute", "feedback"):
        crowd.cull(CAMERA, method)
        found[method] = [np.sort(crowd.stream(t, lod)) for t in range(3) for lod in range(3)]
    for a, b in zip(found["compute"], found["feedback"], strict=True):
        np.testing.assert_array_equal(a, b)
    assert gl_ctx.error == "GL_NO_ERROR"


@pytest.mark.parametrize("method", ["compute", "feedback"])
def test_indirect_commands_match_the_atlas_ranges(gl_ctx, crowd, method):
    crowd.cull(CAMERA, method)
    cmd = crowd.commands_array()  # (lod, type, 5)
    ranges = crowd.atlas.ranges
    counts = np.bincount(crowd.instances.type, minlength=3)
    start = np.concatenate([[0], np.cumsum(counts)[:-1]])
    for t in range(3):
        for lod in range(3):
            first, count, base = ranges[t, lod]
            stride = crowd.count if method == "compute" else 0
            assert cmd[lod, t, 0] == count and cmd[lod, t, 2] == first
            assert cmd[lod, t, 3] == base
            assert cmd[lod, t, 4] == lod * stride + start[t]
            assert cmd[lod, t, 1] == len(crowd.stream(t, lod)) <= counts[t]
    assert gl_ctx.error == "GL_NO_ERROR"


_FRAMEBUFFERS = {}


def framebuffer(ctx, size):
    # Kept for the session: moderngl rebinds the last bound framebuffer after creating one,
    # which is a GL error once that one has been released.
    if size not in _FRAMEBUFFERS:
        _FRAMEBUFFERS[size] = ctx.simple_framebuffer(size, dtype="f1")
    return _FRAMEBUFFERS[size]


def render(ctx, tips, camera, time=0.0, look=None, method=None):
    fbo = framebuffer(ctx, (camera.width, camera.height))
    fbo.use()
    fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
    tips.cull(camera, method)
    tips.draw(camera, time, look)
    image = np.frombuffer(fbo.read(components=4), np.uint8).reshape(camera.height,
                                                                    camera.width, 4)
    return image.copy()


def three_tips(distances, upright: bool = False) -> dict:
    """Tips of scale 1, one per distance from CAMERA along rays 18 degrees apart, lying across
    the view (along +x: a quarter turn about +y) or standing upright."""
    n = len(distances)
    q = np.tile([0.0, 0.0, 0.0, 1.0] if upright else
                [0.0, np.sin(np.pi / 4), 0.0, np.cos(np.pi / 4)], (n, 1))
    yaw = np.radians(CAMERA.yaw + 18.0 * (np.arange(n) - (n - 1) / 2))
    pitch = np.radians(CAMERA.pitch)
    rays = np.stack([np.cos(pitch) * np.cos(yaw), np.cos(pitch) * np.sin(yaw),
                     np.full(n, np.sin(pitch))], axis=1)
    centres = np.asarray(CAMERA.position) + np.asarray(distances)[:, None] * rays
    half = [0.0, 0.0, 0.5] if upright else [0.5, 0.0, 0.0]
    return {"position": (centres - half).astype(np.float32),
            "orientation": q.astype(np.float16), "scale": np.ones(n, np.float32),
            "type": np.zeros(n, np.uint16), "phase": np.zeros(n, np.float16),
            "individual": np.arange(n, dtype=np.uint32)}


def project(camera, points) -> np.ndarray:
    p = np.c_[points, np.ones(len(points))] @ camera.view_projection().T.astype(np.float64)
    ndc = p[:, :2] / p[:, 3:]
    return np.stack([(ndc[:, 0] + 1) / 2 * camera.width, (ndc[:, 1] + 1) / 2 * camera.height],
                    axis=1)


@pytest.mark.parametrize("method", ["compute", "feedback"])
def test_lod_colours_appear_where_expected(gl_ctx, method):
    from reefcli.render.look import Look
    from reefcli.render.tips import TipPass

    # Fat upright cones near, middle and far: projected bound diameters of 48, 20 and 9
    # pixels, thresholds at 30 and 12, so even the far tip covers whole pixels.
    atlas = make_atlas(1, (30.0, 12.0), radius=0.4)
    r = float(atlas["bound_radius"][0])
    scale = 0.5 * H / np.tan(np.radians(CAMERA.fov) / 2)
    distances = [2 * r * scale / px for px in (48.0, 20.0, 9.0)]
    inst = three_tips(distances, upright=True)
    tips = TipPass(gl_ctx, atlas, inst, method=method, sway=0.0)
    ref = tips.reference(CAMERA)
    assert ref["lod"].tolist() == [0, 1, 2]
    image = render(gl_ctx, tips, CAMERA, look=Look(lod_colors=True, wireframe=True).plain())
    centres = inst["position"] + [0.0, 0.0, 0.5]
    for lod, (x, y) in enumerate(project(CAMERA, centres)):
        pixel = image[int(y), int(x), :3]
        np.testing.assert_allclose(pixel, np.round(np.array(LOD_RAMP[lod]) * 255), atol=1)
    covered = image[..., 3] > 0
    assert 0.005 < covered.mean() < 0.5  # not blank, not everything
    # Every covered pixel has one of the three LOD colours.
    ramp = np.array(LOD_RAMP) * 255
    gap = np.abs(image[covered][:, None, :3].astype(float) - ramp[None]).max(axis=2).min(axis=1)
    assert gap.max() <= 1
    assert tips.stats()["per_lod"] == [1, 1, 1]
    tips.release()
    assert gl_ctx.error == "GL_NO_ERROR"


def test_tip_render_is_lit_not_blank_and_deterministic(gl_ctx, crowd):
    from reefcli.render.look import Look

    look = Look().plain()
    a = render(gl_ctx, crowd, CAMERA, 0.5, look, "compute")
    b = render(gl_ctx, crowd, CAMERA, 0.5, look, "compute")
    c = render(gl_ctx, crowd, CAMERA, 0.5, look, "feedback")
    assert a.tobytes() == b.tobytes()
    # The two methods fill the streams in a different order; the depth test makes the image
    # independent of it.
    assert a.tobytes() == c.tobytes()
    covered = a[..., 3] > 0
    assert covered.mean() > 0.02
    shades = a[covered][:, :3].astype(int).sum(axis=1)
    assert shades.std() > 5  # lit, not a flat fill
    assert gl_ctx.error == "GL_NO_ERROR"


def test_sway_moves_tips_with_time_and_stays_still_without(gl_ctx):
    from reefcli.render.look import Look
    from reefcli.render.tips import TipPass

    look = Look(wireframe=True).plain()
    inst = three_tips([3.0, 4.0], upright=True)
    swaying = TipPass(gl_ctx, make_atlas(1), inst, sway=0.2)
    still = TipPass(gl_ctx, make_atlas(1), inst, sway=0.0)
    a, b = (render(gl_ctx, swaying, CAMERA, t, look) for t in (0.0, 0.7))
    assert (a != b).any()
    c, d = (render(gl_ctx, still, CAMERA, t, look) for t in (0.0, 0.7))
    assert c.tobytes() == d.tobytes()
    swaying.release()
    still.release()
    assert gl_ctx.error == "GL_NO_ERROR"


def test_everything_culled_behind_the_camera(gl_ctx):
    from reefcli.render.tips import TipPass

    inst = three_tips([-3.0, -5.0, -9.0])
    tips = TipPass(gl_ctx, make_atlas(1), inst, method="feedback")
    image = render(gl_ctx, tips, CAMERA)
    assert tips.stats() == {"method": "feedback", "instances": 3, "visible": 0, "culled": 3,
                            "per_lod": [0, 0, 0]}
    assert not image.any()
    tips.release()
    assert gl_ctx.error == "GL_NO_ERROR"


def test_bad_arrays_name_the_file_and_field(gl_ctx):
    from reefcli.render.tips import TipPass

    atlas = make_atlas(1)
    bad = dict(atlas, lod_pixels=np.array([6.0, 24.0], np.float32))
    with pytest.raises(ReefError) as err:
        TipPass(gl_ctx, bad, three_tips([3.0]))
    assert str(err.value) == ("tips.npz: field 'lod_pixels' must be positive and decreasing "
                              "(finest LOD first), got [6.0, 24.0]")
    inst = three_tips([3.0])
    inst["type"] = np.array([4], np.uint16)
    with pytest.raises(ReefError) as err:
        TipPass(gl_ctx, atlas, inst)
    assert str(err.value) == ("instances.npz: field 'type' must index the atlas' 1 tip types, "
                              "got values 4..4")
    with pytest.raises(ReefError) as err:
        TipPass(gl_ctx, atlas, {k: v for k, v in inst.items() if k != "phase"})
    assert str(err.value) == "instances.npz: field 'phase' is missing"
    with pytest.raises(ReefError) as err:
        TipPass(gl_ctx, atlas, three_tips([3.0]), min_pixels=6.0)
    assert str(err.value) == ("tip min_pixels 6.0: expected 0 up to the last LOD threshold "
                              "(6.0 pixels)")
    with pytest.raises(ReefError) as err:
        TipPass(gl_ctx, atlas, three_tips([3.0]), method="cpu")
    assert str(err.value) == "tip culling method 'cpu': expected one of compute, feedback"
    assert gl_ctx.error == "GL_NO_ERROR"


def test_draw_range_draws_the_range_at_least_min_scale_long_unlit(gl_ctx):
    """The impostor capture's draw: only instances of the range and at least min_scale long,
    at the coarsest LOD, in the type's colour (unlit, darker towards the base), through the
    frame block the caller bound."""
    from reefcli.render.tips import TipPass

    atlas = make_atlas(1, (30.0, 12.0), radius=0.4)
    inst = three_tips([5.0, 6.0, 7.0], upright=True)
    inst["scale"] = np.array([1.0, 0.6, 0.3], np.float32)
    color = np.array([[0.2, 0.6, 0.9]], np.float32)
    tips = TipPass(gl_ctx, atlas, inst, sway=0.0, type_colors=color)
    centres = inst["position"] + inst["scale"][:, None] * [0.0, 0.0, 0.7]

    def drawn(first, count, min_scale):
        fbo = framebuffer(gl_ctx, (CAMERA.width, CAMERA.height))
        fbo.use()
        fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
        gl_ctx.enable(gl_ctx.DEPTH_TEST)
        tips.bind_frame(CAMERA)
        n = tips.draw_range(first, count, min_scale=min_scale)
        image = np.frombuffer(fbo.read(components=4), np.uint8).reshape(
            CAMERA.height, CAMERA.width, 4)
        covered = [bool(image[int(y), int(x), 3]) for x, y in project(CAMERA, centres)]
        return n, covered, image

    assert drawn(0, 3, 0.0)[:2] == (3, [True, True, True])
    assert drawn(0, 3, 0.5)[:2] == (2, [True, True, False])
    assert drawn(1, 2, 0.0)[:2] == (2, [False, True, True])
    assert drawn(0, 3, 2.0)[:2] == (0, [False, False, False])
    _, _, image = drawn(0, 1, 0.0)
    rgb = image[image[..., 3] > 0][:, :3] / 255.0
    # Unlit: the linear colour times 0.7 (base) .. 1 (end), nothing else.
    assert (rgb <= color[0] + 1 / 255).all() and (rgb >= 0.7 * color[0] - 1 / 255).all()
    tips.release()
    assert gl_ctx.error == "GL_NO_ERROR"
