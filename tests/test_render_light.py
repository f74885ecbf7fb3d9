"""Light and the bed beside one barrel sponge on a flat bed: the sun's shadows
(reefcli/render/shadows.py) take the sun's share of the light down the sun's ray and nothing
towards the sun; the contact occlusion (reefcli/render/contact.py) darkens the bed around
the sponge by the documented share; the bed reads the shear stress (still sand, ripples,
rubble); a mat of turf lies on a sloping bed (base.glsl's drape)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from reefcli.render.camera import Camera
from reefcli.render.look import Look, WaterOptics


@pytest.fixture(scope="module")
def mound(tmp_path_factory):
    """One barrel sponge of 0.6 m radius (a tall caster) in the middle of a flat bed 4 m
    deep."""
    from tests.conftest import run_cli, slope_inputs

    rows = ["x,y,species,radius,age", "12.0,12.0,xestospongia_testudinaria,0.6,60"]
    root = slope_inputs(tmp_path_factory.mktemp("mound"), ("xestospongia_testudinaria",),
                        rows, (4.0, 4.0))
    run_cli("build", root / "depth.exr", "--species", root / "species", "--initial",
            root / "initial.csv", "--steps", "0", "--out", root / "reef", "--no-views",
            "--until", "bake", "--jobs", "1", "-q")
    return root / "reef"


def _pixel(camera: Camera, point) -> tuple[int, int]:
    clip = camera.view_projection().astype(np.float64) @ np.array([*point, 1.0])
    ndc = clip[:3] / clip[3]
    return (int((1 - ndc[1]) / 2 * camera.height), int((ndc[0] + 1) / 2 * camera.width))


def test_a_colony_shades_the_bed_down_the_suns_ray(gl_ctx, mound):
    from reefcli.render.frame import Renderer
    from reefcli.render.ids import SEABED, render_ids
    from reefcli.render.scene import load_reef

    reef = load_reef(mound)
    renderer = Renderer(gl_ctx, reef)
    g = renderer.base_pass.species[0].geom
    top = float(g.row_hi[0, 2] - reef.z[0])  # the sponge's height over its base
    half = float((g.row_hi[0, :2] - g.row_lo[0, :2]).max() / 2)
    # A low sun (20 degrees over the horizon, 45 from the vertical under water): a long
    # shadow beside the sponge, seen from above.
    look = replace(Look().plain(), shadows=True, optics=WaterOptics(sun_elevation_deg=20.0))
    d = np.asarray(look.optics.sun_dir)
    across = d[:2] / np.linalg.norm(d[:2])
    reach = top * np.linalg.norm(d[:2]) / -d[2]  # the shadow's length beyond the sponge
    assert reach > 0.1
    centre = np.array([12.0, 12.0])
    bed = float(reef.z[0])
    steps = np.linspace(0.05, 1.2, 24)
    shade = [(*(centre + across * (half + k * reach)), bed) for k in steps]
    lit = [(*(centre - across * (half + k * reach)), bed) for k in steps]
    camera = Camera((12.0, 12.0, bed + 3.0), 0.0, -90.0, 70.0, 320, 320, far=40.0)
    on = renderer.render(camera, 0.0, look, impostors=False, keep_hdr=True).hdr[..., :3]
    off = renderer.render(camera, 0.0, replace(look, shadows=False), impostors=False,
                          keep_hdr=True).hdr[..., :3]
    ids = render_ids(renderer, camera, look)
    renderer.release()
    assert gl_ctx.error == "GL_NO_ERROR"
    ratio = {}  # shadows on / off (linear radiance) at the bed's pixels along the sun's ray
    for side, points in (("shade", shade), ("lit", lit)):
        px = [_pixel(camera, q) for q in points]
        px = [q for q in px if ids.species[q] == SEABED]
        assert len(px) >= 10, side
        ratio[side] = np.array([on[q].sum() / off[q].sum() for q in px])
    # In the full shadow 85 % of the sun's light (its share 65 % at cos 0.71; the shadow
    # faded to exp(-4 / 25) at 4 m) is gone: (0.35 + 0.46 * 0.15) / (0.35 + 0.46) = 0.52 of
    # the light stays. Towards the sun nothing changes.
    assert ratio["shade"].min() == pytest.approx(0.52, abs=0.04), ratio["shade"]
    assert ratio["lit"].min() > 0.98 and ratio["lit"].max() < 1.02, ratio["lit"]


def test_the_bed_darkens_where_a_colony_meets_it(gl_ctx, mound):
    """Contact occlusion (reefcli/render/contact.py): the bed just beyond the sponge's
    silhouette is darker with it than without, by the documented share; the bed far from
    it is not; the default look has it too."""
    from reefcli.render.contact import CONTACT_REACH, STRENGTH
    from reefcli.render.frame import Renderer
    from reefcli.render.ids import SEABED, render_ids
    from reefcli.render.scene import load_reef

    reef = load_reef(mound)
    renderer = Renderer(gl_ctx, reef)
    r = float(reef.pop.radius[0])
    bed = float(reef.z[0])
    camera = Camera((12.0, 12.0, bed + 3.0), 0.0, -90.0, 70.0, 320, 320, far=40.0)
    plain = Look().plain()
    images = {on: renderer.render(camera, 0.0, replace(plain, contact=on), impostors=False,
                                  keep_hdr=True).hdr[..., :3] for on in (True, False)}
    default = {on: renderer.render(camera, 0.0, replace(Look(), contact=on, snow=False),
                                   impostors=False, keep_hdr=True).hdr[..., :3]
               for on in (True, False)}
    ids = render_ids(renderer, camera, plain)
    assert renderer.contact.count == 1
    renderer.release()
    assert gl_ctx.error == "GL_NO_ERROR"
    for d in (1.5, 2.0):  # radii from the sponge's centre, beyond its silhouette
        for angle in np.linspace(0, 2 * np.pi, 8, endpoint=False):
            q = _pixel(camera, (12.0 + d * r * np.cos(angle), 12.0 + d * r * np.sin(angle),
                                bed))
            if ids.species[q] != SEABED:
                continue
            ratio = images[True][q].sum() / images[False][q].sum()
            fade = 1.0 - np.clip((d - 0.6 * CONTACT_REACH) / (0.4 * CONTACT_REACH), 0, 1)
            want = 1.0 - STRENGTH * min(1.0, 1.0 / d**2) * fade ** 2 * (3 - 2 * fade)
            assert ratio == pytest.approx(want, abs=0.05), (d, angle, ratio, want)
            assert default[True][q].sum() < 0.95 * default[False][q].sum()
    far = _pixel(camera, (12.0 + 2.0, 12.0 + 1.5, bed))
    assert images[True][far].sum() == pytest.approx(images[False][far].sum(), rel=1e-3)


@pytest.mark.parametrize(("tau", "ripples", "rubble"), [(0.0, False, False), (5.0, True, False),
                                                         (60.0, False, True)])
def test_the_bed_reads_the_shear_stress(gl_ctx, mound, tau, ripples, rubble):
    """The seabed under a uniform bed shear stress, seen from above away from the sponge:
    still sand, rippled sand (bands across the waves' way), or a rubble lag (darker)."""
    from reefcli.render.frame import Renderer
    from reefcli.render.scene import load_reef

    reef = load_reef(mound)
    reef.shear = np.full(reef.depth.shape, tau, np.float32)
    renderer = Renderer(gl_ctx, reef)
    bed = float(reef.z[0])
    camera = Camera((5.0, 18.0, bed + 1.2), 0.0, -90.0, 60.0, 200, 200, far=40.0)
    image = renderer.render(camera, 0.0, Look().plain(), keep_hdr=True).hdr[..., :3]
    renderer.release()
    assert gl_ctx.error == "GL_NO_ERROR"
    lum = image.mean(axis=2)
    # Ripples: bands along the waves' way (reef.wave_dir) with a 0.25 m period: the mean of
    # the brightness profile across them varies far more than along them.
    d = np.asarray(reef.wave_dir)
    yy, xx = np.mgrid[0:200, 0:200]
    across = np.round((xx - 100) * d[0] - (yy - 100) * d[1]).astype(int)
    profile = np.array([lum[across == k].mean() for k in range(-60, 61)])
    banded = profile.std() / lum.mean()
    assert (banded > 0.025) == ripples, banded  # still sand: 0.016, rippled: 0.039
    if rubble:
        assert lum.mean() < 0.85 * _still_sand_brightness(gl_ctx, mound)  # 0.78


def _still_sand_brightness(ctx, work) -> float:
    from reefcli.render.frame import Renderer
    from reefcli.render.scene import load_reef

    reef = load_reef(work)
    reef.shear = np.zeros(reef.depth.shape, np.float32)
    renderer = Renderer(ctx, reef)
    bed = float(reef.z[0])
    camera = Camera((5.0, 18.0, bed + 1.2), 0.0, -90.0, 60.0, 200, 200, far=40.0)
    image = renderer.render(camera, 0.0, Look().plain(), keep_hdr=True).hdr[..., :3]
    renderer.release()
    return float(image.mean())


@pytest.fixture(scope="module")
def mat(tmp_path_factory):
    """One patch of algal turf of 1.2 m radius on a bed sloping from 2 m to 8 m deep over
    24 m along +y (a slope of 1 in 4)."""
    from tests.conftest import run_cli, slope_inputs

    rows = ["x,y,species,radius,age", "12.0,12.0,algal_turf,1.2,5"]
    root = slope_inputs(tmp_path_factory.mktemp("mat"), ("algal_turf",), rows, (2.0, 8.0))
    run_cli("build", root / "depth.exr", "--species", root / "species", "--initial",
            root / "initial.csv", "--steps", "0", "--out", root / "reef", "--no-views",
            "--until", "bake", "--jobs", "1", "-q")
    return root / "reef"


def test_a_mat_of_turf_lies_on_a_sloping_bed(gl_ctx, mat):
    """Seen from straight above, the patch covers its disc on both sides of its centre: on
    the deep side it would float over the bed and on the shallow side it would be buried,
    were it standing level at its centre's depth."""
    from reefcli.render.frame import Renderer
    from reefcli.render.ids import render_ids
    from reefcli.render.scene import load_reef

    reef = load_reef(mat)
    renderer = Renderer(gl_ctx, reef)
    camera = Camera((12.0, 12.0, -0.5), yaw=90.0, pitch=-89.9, fov=60.0, width=240,
                    height=240, near=0.05, far=30.0)
    look = Look().plain()
    ids = render_ids(renderer, camera, look)
    assert gl_ctx.error == "GL_NO_ERROR"
    r, z0 = 1.2, float(reef.z[0])
    shares = []
    for side in (-1.0, 1.0):  # the shallow (-y) and the deep (+y) half of the disc
        pts = [(12.0 + a * r * np.cos(t), 12.0 + side * a * r * abs(np.sin(t)))
               for a in (0.3, 0.55, 0.8) for t in np.linspace(0.3, np.pi - 0.3, 7)]
        hits = 0
        for x, y in pts:
            bed = z0 - 0.25 * (y - 12.0)  # the slope: 6 m deeper over 24 m
            row, col = _pixel(camera, (x, y, bed))
            hits += int(ids.individual[row, col] == 0)
        shares.append(hits / len(pts))
    renderer.release()
    assert shares[0] >= 0.9 and shares[1] >= 0.9, shares
