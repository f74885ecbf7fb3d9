"""The fully expanded reef as plain meshes (reefcli/render/plain.py), the benchmark's
reference for the GPU expansion: drawn with the same colour per colony, drape and material,
it gives the tessellated frame's image."""

from __future__ import annotations

import numpy as np


def test_the_fully_expanded_reef_looks_like_the_gpu_expansion(gl_ctx, small_baked_reef):
    from reefcli.render.frame import Renderer
    from reefcli.render.look import Look
    from reefcli.render.plain import PlainReef
    from reefcli.render.scene import load_reef
    from reefcli.render.views import camera_from_view, default_views

    reef = load_reef(small_baked_reef)
    renderer = Renderer(gl_ctx, reef)
    plain = PlainReef(renderer, 8)
    look = Look()
    for name, view in default_views(reef).items():
        camera = camera_from_view(view, 320, 180, 78.0)
        gpu = renderer.render(camera, 0.0, look).image.astype(np.float64)
        full = renderer.render(camera, 0.0, look, base=plain).image.astype(np.float64)
        mse = float(((gpu - full) ** 2).mean())
        psnr = 10.0 * np.log10(255.0 ** 2 / max(mse, 1e-12))
        # Without the colour per colony and the drape the reference drifted to 18.5 dB at
        # the clown fish's view, and 2.6 levels a pixel at seabed-1.
        assert psnr > 32.0, (name, psnr)
        assert np.abs(gpu - full).max(axis=2).mean() < 1.0, name
    plain.release()
    renderer.release()
    assert gl_ctx.error == "GL_NO_ERROR"
