"""The sun's shadows: a shadow map drawn from the refracted sun before each frame's scene, over
the part of the reef the camera looks at, and sampled by every lit surface
(shaders/include/shadow.glsl) with soft filtering, fading with depth.

    shadows = ShadowPass(ctx)
    shadows.draw(renderer, camera, t, look)   # before the scene target is bound
    shadows.use()                             # its map at unit 8 for the scene passes

The map is drawn through the renderer's own base-mesh pass from a "sun camera": a
perspective camera far up the sun's ray (SUN_DISTANCE_M) with a field of view just wide
enough for a disc of ``look.shadow_radius_m`` around the point ahead of the eye, so the
projection is all but orthographic and the frustum and LOD code is the frame's own. Base
meshes cast (plain triangles: at that distance no edge is tessellated); tips, the seabed and
impostors do not (they are thin, flat or far). Under water the sun's share of the light
falls with depth, so a shadow's strength fades as exp(-depth / SHADOW_FADE_M).
"""

from __future__ import annotations

import math

import numpy as np

from reefcli.render.camera import Camera

SHADOW_UNIT = 8
SUN_DISTANCE_M = 400.0
SHADOW_FADE_M = 25.0
CASTER_REACH_M = 15.0  # above the disc: the tallest colony; below it: the deepest bed
CASTER_PIXELS = 3.0  # casters under this many shadow texels across cast nothing visible


def shadow_camera(camera: Camera, look) -> Camera:
    """The sun camera of a frame from ``camera``: looking down the refracted sun's ray at the
    point ``shadow_radius_m`` / 2 ahead of the eye."""
    r = float(look.shadow_radius_m)
    d = np.asarray(look.optics.sun_dir, np.float64)
    ahead = np.asarray(camera.forward, np.float64)
    centre = np.asarray(camera.position, np.float64) + ahead * (0.5 * r)
    eye = centre - d * SUN_DISTANCE_M
    yaw = math.degrees(math.atan2(d[1], d[0]))
    pitch = math.degrees(math.asin(max(-1.0, min(1.0, d[2]))))
    fov = 2.0 * math.degrees(math.atan((r + CASTER_REACH_M * 0.3) / SUN_DISTANCE_M))
    size = int(look.shadow_size)
    return Camera(tuple(eye.tolist()), yaw, pitch, fov, size, size,
                  near=SUN_DISTANCE_M - r - CASTER_REACH_M,
                  far=SUN_DISTANCE_M + r + CASTER_REACH_M)


def shadow_params(sun: Camera | None, look) -> np.ndarray:
    """frame.glsl's u_shadow: on, metres per texel at the disc, the fade depth."""
    if sun is None:
        return np.zeros(4, np.float32)
    across = 2.0 * SUN_DISTANCE_M * math.tan(math.radians(sun.fov) / 2.0)
    return np.array([1.0, across / sun.width, SHADOW_FADE_M, 0.0], np.float32)


class ShadowPass:
    """The shadow map (a depth texture compared by the sampler) and its framebuffer."""

    def __init__(self, ctx):
        self.ctx = ctx
        self.size = 0
        self.texture = None
        self.fbo = None
        self._blank = ctx.depth_texture((1, 1), data=np.ones(1, np.float32).tobytes())
        self._compare(self._blank)
        self.drawn = 0  # base instances drawn into the last map

    def _compare(self, tex) -> None:
        tex.compare_func = "<="
        tex.filter = (self.ctx.LINEAR, self.ctx.LINEAR)
        tex.repeat_x = tex.repeat_y = False

    def _target(self, size: int) -> None:
        if size != self.size:
            self.release_map()
            self.texture = self.ctx.depth_texture((size, size))
            self._compare(self.texture)
            self.fbo = self.ctx.framebuffer(depth_attachment=self.texture)
            self.size = size

    def draw(self, renderer, camera: Camera, t: float, look) -> dict:
        """The base meshes near the camera into the map, from the sun camera. Leaves the
        map's framebuffer bound: the caller binds its scene target after."""
        from dataclasses import replace

        ctx = self.ctx
        sun = shadow_camera(camera, look)
        self._target(int(look.shadow_size))
        self._blank.use(SHADOW_UNIT)  # the map is not read while it is drawn
        self.fbo.use()
        ctx.viewport = (0, 0, self.size, self.size)
        self.fbo.clear(depth=1.0)
        cast = replace(look, shadows=False, detail_pixels=max(look.detail_pixels, CASTER_PIXELS))
        renderer.block.bind(sun, t, cast)
        ctx.enable_only(ctx.DEPTH_TEST)  # both faces: thin sheets (a sea fan) cast too
        ctx.polygon_offset = (2.0, 4.0)
        try:
            visible = np.flatnonzero(renderer.visible_batches(sun))
            drew = renderer.base_pass.draw(visible, True, sun, cast, depth=True)
        finally:
            ctx.polygon_offset = (0.0, 0.0)
        self.drawn = int(drew["instances"])
        return drew

    def use(self, look) -> None:
        """The map at its unit for the scene passes (a blank one without shadows)."""
        tex = self.texture if look.shadows and self.texture is not None else self._blank
        tex.use(SHADOW_UNIT)

    def release_map(self) -> None:
        if self.fbo is not None:
            self.fbo.release()
            self.texture.release()
        self.fbo = self.texture = None
        self.size = 0

    def release(self) -> None:
        self.release_map()
        self._blank.release()
