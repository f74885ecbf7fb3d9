"""The caustics texture (reefcli/render/caustics.py, shaders/caustics_bake.glsl): a net of
thin bright lines whose factor averages one, tiling in space and looping in time so the
3D lookup's repeat wrap shows no seam. Every GL test checks ctx.error."""

from __future__ import annotations

import numpy as np
import pytest


@pytest.fixture(scope="module")
def net(gl_ctx):
    from reefcli.render.caustics import LAYERS, SIZE, CausticsTexture

    tex = CausticsTexture(gl_ctx)
    data = np.frombuffer(tex.texture.read(), np.float16).astype(np.float64)
    assert gl_ctx.error == "GL_NO_ERROR"
    tex.release()
    return data.reshape(LAYERS, SIZE, SIZE)  # (time, y, x)


def test_net_has_thin_edges_and_a_mean_one_factor(net):
    assert np.isfinite(net).all()
    assert net.min() >= 0.0 and net.min() < 0.01  # the edges (f2 = f1) are sampled
    assert 0.2 < np.median(net) < 0.6  # most of a cell is far from its edges
    factor = 4.2 * np.exp(-9.0 * net)  # include/caustics.glsl's net
    assert factor.mean() == pytest.approx(1.0, abs=0.2)
    assert (factor > 2.0).mean() < 0.3  # bright lines, not bright cells


def test_net_tiles_in_space_and_loops_in_time(net):
    def steps(a, axis):
        return np.abs(np.diff(a, axis=axis)).max()

    # Across the wrap (last texel to first) the net changes no more than between any two
    # neighbours inside the tile: no seam where the texture repeats.
    for axis in (1, 2):
        inner = steps(net, axis)
        wrap = np.abs(np.take(net, 0, axis) - np.take(net, -1, axis)).max()
        assert wrap <= inner * 1.05, (axis, wrap, inner)
    inner_t = steps(net, 0)
    wrap_t = np.abs(net[0] - net[-1]).max()
    assert wrap_t <= inner_t * 1.05, (wrap_t, inner_t)
    # And it does move: consecutive time layers differ.
    assert np.abs(net[1] - net[0]).mean() > 1e-3
