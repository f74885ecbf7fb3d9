"""The underwater look's parameters, the per-frame uniform block, and the water optics in
numpy (the same formulas as shaders/include/water.glsl, for tests and for the docs).

Default optics are clear oceanic (Jerlov type I-IA) water at red/green/blue ~ 600/530/460 nm:
diffuse attenuation Kd = 0.36, 0.07, 0.03 1/m (pure water absorbs red strongly: a ~ 0.24 at
600 nm, 0.05 at 530 nm, 0.01 at 460 nm; Pope & Fry 1997, Jerlov 1976), scattering b ~ 0.05 1/m
(reef water with a little particulate matter), beam attenuation c = Kd + b.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from reefcli.render.camera import Camera

SNELL_COS = 0.6615  # cos of the critical angle, n = 1.34 (as water.glsl)
WINDOW_GAIN = 0.5


@dataclass(frozen=True)
class WaterOptics:
    kd: tuple[float, float, float] = (0.36, 0.07, 0.03)
    scatter: tuple[float, float, float] = (0.05, 0.05, 0.05)
    veil_gain: float = 0.6
    sun_elevation_deg: float = 60.0  # in air; refracted below (Snell, n = 1.34)
    sun_azimuth_deg: float = 30.0
    sun_irradiance: tuple[float, float, float] = (3.2, 3.1, 2.9)
    sky_share: float = 0.35

    @property
    def beam(self) -> np.ndarray:
        return np.asarray(self.kd, dtype=np.float64) + np.asarray(self.scatter)

    @property
    def sun_dir(self) -> np.ndarray:
        """Unit direction the refracted sunlight travels in the water (pointing down)."""
        zenith = math.radians(90.0 - self.sun_elevation_deg)
        under = math.asin(math.sin(zenith) / 1.34)
        az = math.radians(self.sun_azimuth_deg)
        d = np.array([-math.sin(under) * math.cos(az), -math.sin(under) * math.sin(az),
                      -math.cos(under)])
        return d / np.linalg.norm(d)

    # -- numpy versions of shaders/include/water.glsl ---------------------------------------
    def downwelling(self, depth) -> np.ndarray:
        """With the water on (Look.fog): E0 exp(-Kd depth); the shaders use E0 when it is
        off."""
        depth = np.asarray(depth, dtype=np.float64)[..., None]
        return np.asarray(self.sun_irradiance) * np.exp(-np.asarray(self.kd) * depth)

    def veil_radiance(self, depth) -> np.ndarray:
        return (self.veil_gain * np.asarray(self.scatter) / self.beam
                * self.downwelling(depth) / math.pi)

    def inscatter(self, d0, d1, r) -> np.ndarray:
        d0, d1, r = (np.asarray(a, dtype=np.float64) for a in (d0, d1, r))
        c = self.beam
        k = c + np.asarray(self.kd) * ((d1 - d0) / np.maximum(r, 1e-6))[..., None]
        rr = r[..., None]
        small = np.abs(k * rr) < 1e-4
        ratio = np.where(small, c * rr, c * (1.0 - np.exp(-k * rr)) / np.where(small, 1.0, k))
        return self.veil_radiance(d0) * ratio

    def background(self, dirs, eye_z: float, far: float) -> np.ndarray:
        """The open water along unit view directions (..., 3) from an eye at height eye_z:
        in-scatter to the far distance or the surface, plus the sky through Snell's window."""
        dirs = np.asarray(dirs, dtype=np.float64)
        dz = dirs[..., 2]
        d0 = max(-float(eye_z), 0.0)
        up = dz > 1e-4
        r = np.where(up, np.minimum(far, d0 / np.where(up, dz, 1.0)), far)
        d1 = np.maximum(d0 - dz * r, 0.0)
        out = self.inscatter(np.full_like(r, d0), d1, r)
        reach = up & (d0 / np.where(up, dz, 1.0) <= far)
        t = np.clip((dz - (SNELL_COS - 0.03)) / 0.06, 0.0, 1.0)
        window = np.where(reach, t * t * (3 - 2 * t), 0.0)
        sky = WINDOW_GAIN * np.asarray(self.sun_irradiance) / math.pi
        return out + window[..., None] * sky * np.exp(-self.beam * r[..., None])

    def transmit(self, radiance, eye, points) -> np.ndarray:
        """What the eye at ``eye`` receives from surfaces at ``points`` (..., 3) whose
        outgoing radiance is ``radiance`` (..., 3)."""
        points = np.asarray(points, dtype=np.float64)
        r = np.linalg.norm(points - np.asarray(eye, dtype=np.float64), axis=-1)
        d0 = max(-float(eye[2]), 0.0)
        d1 = np.maximum(-points[..., 2], 0.0)
        return (np.asarray(radiance) * np.exp(-self.beam * r[..., None])
                + self.inscatter(np.full_like(r, d0), d1, r))


@dataclass(frozen=True)
class Look:
    """Which parts of the underwater look are on, and the debug views."""

    fog: bool = True
    caustics: bool = True
    god_rays: bool = True
    snow: bool = True
    lod_colors: bool = False
    wireframe: bool = False
    quality: float = 6.0  # target pixels per tessellated edge (smaller = finer)
    # How far the eye adapts to the light at its depth (0: none, 1: full white balance);
    # applied in the tone map, after every water computation.
    white_balance: float = 0.4
    max_factor: int = 16  # tessellation factor clamp
    # Individuals whose projected bounding diameter is below this many pixels are not drawn
    # (their tips still are): they can change the image by about a pixel (0: draw all).
    detail_pixels: float = 1.0
    optics: WaterOptics = field(default_factory=WaterOptics)
    # Where the frame being drawn lies in the reef's frame (metres): a tile of a tiled
    # workspace is drawn in its own coordinates, offset by its corner. The patterns that
    # read positions (the seabed's grain, the caustics) add it, so neighbouring tiles meet
    # without a seam.
    origin: tuple[float, float] = (0.0, 0.0)
    # The sun's shadows (reefcli/render/shadows.py): cast by the base meshes within
    # shadow_radius_m of the point the camera looks at, into a shadow_size square map.
    shadows: bool = True
    shadow_radius_m: float = 20.0
    shadow_size: int = 1024
    # The dark ring where each colony meets the bed (reefcli/render/contact.py).
    contact: bool = True

    def plain(self) -> Look:
        """Lit, no water effects, no shadows or contact occlusion: for contact sheets and
        pixel tests."""
        from dataclasses import replace

        return replace(self, fog=False, caustics=False, god_rays=False, snow=False,
                       white_balance=0.0, shadows=False, contact=False)

    def white_gains(self, eye_depth: float) -> tuple[float, float, float]:
        """Per-channel gains of the partial white balance at the eye's depth."""
        kd = np.asarray(self.optics.kd)
        return tuple((np.exp(kd * max(eye_depth, 0.0)) ** self.white_balance).tolist())


FRAME_BLOCK_BYTES = 64 * 2 + 16 * 2 + 16 * 6 + 16 * 6 + 64 + 16 + 16 * 2


def frame_block(camera: Camera, time: float, look: Look) -> bytes:
    """The std140 FrameBlock of shaders/include/frame.glsl."""
    proj = camera.projection()
    from reefcli.render.shadows import shadow_camera

    sun = shadow_camera(camera, look) if look.shadows else None
    return pack_frame_block(camera.view_projection(), camera.view(), camera.position,
                            (camera.width, camera.height, proj[1, 1] * camera.height / 2.0),
                            camera.frustum_planes(), time, look, sun)


def frame_block_matrix(view_proj: np.ndarray, time: float, look: Look,
                       eye=(0.0, 0.0, 0.0), size=(1, 1)) -> bytes:
    """A FrameBlock for drawing with a bare view-projection (impostor bakes): planes from the
    matrix, the view identity, ``eye`` for lighting."""
    m = np.asarray(view_proj, np.float64)
    planes = np.stack([m[3] + m[0], m[3] - m[0], m[3] + m[1], m[3] - m[1], m[3] + m[2],
                       m[3] - m[2]])
    planes /= np.linalg.norm(planes[:, :3], axis=1, keepdims=True)
    return pack_frame_block(np.asarray(view_proj, np.float32), np.eye(4, dtype=np.float32),
                            eye, (size[0], size[1], m[1, 1] * size[1] / 2.0), planes, time, look)


def pack_frame_block(view_proj, view, eye, viewport3, planes, time: float, look: Look,
                     sun: Camera | None = None) -> bytes:
    """``sun``: the camera the shadow map was drawn from (None: no shadows this frame)."""
    from reefcli.render.shadows import shadow_params

    o = look.optics
    vec = [
        np.array([*eye, time]),
        np.array([*viewport3, look.quality]),
        *np.asarray(planes, np.float64),
        np.array([*o.kd, 0.0]),
        np.array([*o.beam, 0.0]),
        np.array([*o.scatter, o.veil_gain]),
        np.array([*o.sun_dir, 0.0]),
        np.array([*o.sun_irradiance, o.sky_share]),
        np.array([*look.origin, 0.0, 0.0]),
    ]
    shadow = (sun.view_projection() if sun is not None else np.eye(4, dtype=np.float32))
    floats = np.concatenate([np.asarray(view_proj, np.float32).T.ravel(),
                             np.asarray(view, np.float32).T.ravel(), *vec,
                             np.asarray(shadow, np.float32).T.ravel(),
                             shadow_params(sun, look)]).astype(np.float32)
    ints = np.array([look.fog, look.caustics, look.god_rays, look.snow,
                     look.lod_colors, look.wireframe, look.max_factor, 0], dtype=np.int32)
    data = floats.tobytes() + ints.tobytes()
    assert len(data) == FRAME_BLOCK_BYTES
    return data
