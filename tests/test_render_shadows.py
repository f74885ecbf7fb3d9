"""The sun's shadows (reefcli/render/shadows.py, shaders/include/shadow.glsl): beside one
large mound on a flat bed, a point of the bed down the sun's ray from it is darker than the
point as far from it towards the sun, only with shadows on; the shadow pass leaves no GL
error; the switch turns it off."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from reefcli.render.camera import Camera
from reefcli.render.look import Look


@pytest.fixture(scope="module")
def mound(tmp_path_factory):
    """One Porites mound of 1.2 m radius in the middle of a flat bed 4 m deep."""
    from tests.conftest import run_cli, slope_inputs

    rows = ["x,y,species,radius,age", "12.0,12.0,porites_lobata,1.2,60"]
    root = slope_inputs(tmp_path_factory.mktemp("mound"), ("porites_lobata",), rows,
                        (4.0, 4.0))
    run_cli("build", root / "depth.exr", "--species", root / "species", "--initial",
            root / "initial.csv", "--steps", "0", "--out", root / "reef", "--no-views",
            "--until", "bake", "--jobs", "1", "-q")
    return root / "reef"


def _pixel(camera: Camera, point) -> tuple[int, int]:
    clip = camera.view_projection().astype(np.float64) @ np.array([*point, 1.0])
    ndc = clip[:3] / clip[3]
    return (int((1 - ndc[1]) / 2 * camera.height), int((ndc[0] + 1) / 2 * camera.width))


def test_a_mound_shades_the_bed_down_the_suns_ray(gl_ctx, mound):
    from reefcli.render.frame import Renderer
    from reefcli.render.ids import SEABED, render_ids
    from reefcli.render.scene import load_reef

    reef = load_reef(mound)
    renderer = Renderer(gl_ctx, reef)
    g = renderer.base_pass.species[0].geom
    top = float(g.row_hi[0, 2] - reef.z[0])  # the mound's height over its base
    half = float((g.row_hi[0, :2] - g.row_lo[0, :2]).max() / 2)
    look = replace(Look().plain(), shadows=True)
    d = np.asarray(look.optics.sun_dir)
    across = d[:2] / np.linalg.norm(d[:2])
    reach = top * np.linalg.norm(d[:2]) / -d[2]  # the shadow's length beyond the mound
    assert reach > 0.1
    centre = np.array([12.0, 12.0])
    bed = float(reef.z[0])
    shade = (*(centre + across * (half + 0.35 * reach)), bed)
    lit = (*(centre - across * (half + 0.35 * reach)), bed)
    camera = Camera((12.0, 12.0, bed + 3.0), 0.0, -90.0, 70.0, 320, 320, far=40.0)
    on = renderer.render(camera, 0.0, look, impostors=False).image.astype(float)
    off = renderer.render(camera, 0.0, replace(look, shadows=False),
                          impostors=False).image.astype(float)
    ids = render_ids(renderer, camera, look)
    renderer.release()
    assert gl_ctx.error == "GL_NO_ERROR"
    ps, pl = _pixel(camera, shade), _pixel(camera, lit)
    assert ids.species[ps] == SEABED and ids.species[pl] == SEABED
    assert on[ps].sum() < 0.8 * on[pl].sum()  # in the shadow
    assert off[ps].sum() == pytest.approx(off[pl].sum(), rel=0.05)  # no shadow: alike
    assert on[pl].sum() == pytest.approx(off[pl].sum(), rel=0.02)  # the sun side unchanged
