"""What the passes of one frame share: the targets they draw into, the frame block they read,
and the frame as each pass's ``draw(frame)`` sees it (camera, time, look, and the per-pass
queries of reefcli.render.queries).

    targets = FrameTargets.create(ctx, (width, height))
    frame = PassFrame(ctx, camera, t, look, targets, block, times={} if profile else None)
    with frame.counted("base"): ...   # primitives-generated query (and time, profiled)
    with frame.timed("water"): ...    # time only, in a profiled frame
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from reefcli.gl.context import release_framebuffers
from reefcli.render import queries
from reefcli.render.camera import Camera
from reefcli.render.caustics import CausticsTexture
from reefcli.render.look import FRAME_BLOCK_BYTES, Look, frame_block, frame_block_matrix


@dataclass
class FrameTargets:
    """The framebuffers of one image size: the scene's linear HDR colour and depth, the 8-bit
    image the tone map writes, and the half-size god rays (bilinear, clamped)."""

    scene: object  # Framebuffer of hdr + depth
    hdr: object  # RGBA float32
    depth: object
    image_fbo: object  # Framebuffer of image
    image: object  # RGBA8
    rays_fbo: object  # Framebuffer of rays
    rays: object  # RGBA float16, half size rounded up

    @classmethod
    def create(cls, ctx, size: tuple[int, int]) -> FrameTargets:
        hdr = ctx.texture(size, 4, dtype="f4")
        depth = ctx.depth_texture(size)
        image = ctx.texture(size, 4)
        half = ((size[0] + 1) // 2, (size[1] + 1) // 2)
        rays = ctx.texture(half, 4, dtype="f2")
        rays.filter = (ctx.LINEAR, ctx.LINEAR)
        rays.repeat_x = rays.repeat_y = False
        return cls(ctx.framebuffer([hdr], depth), hdr, depth, ctx.framebuffer([image]), image,
                   ctx.framebuffer([rays]), rays)

    def release(self, ctx) -> None:
        release_framebuffers(ctx, self.scene, self.hdr, self.depth, self.image_fbo,
                             self.image, self.rays_fbo, self.rays)


class TargetCache:
    """The FrameTargets of the last ``keep`` image sizes: a window being resized asks for
    many sizes, and the preview draws still and moving frames at two."""

    def __init__(self, ctx, keep: int = 4):
        self.ctx, self.keep = ctx, keep
        self._by_size: dict[tuple[int, int], FrameTargets] = {}

    def get(self, size: tuple[int, int]) -> FrameTargets:
        if size not in self._by_size:
            if len(self._by_size) >= self.keep:
                self._by_size.pop(next(iter(self._by_size))).release(self.ctx)
            self._by_size[size] = FrameTargets.create(self.ctx, size)
        return self._by_size[size]

    def release(self) -> None:
        for targets in self._by_size.values():
            targets.release(self.ctx)
        self._by_size.clear()


class FrameBlock:
    """The renderer's per-frame uniform block (shaders/include/frame.glsl) at binding 0 and
    the caustics texture the lit surfaces sample with it."""

    def __init__(self, ctx):
        self.buffer = ctx.buffer(reserve=FRAME_BLOCK_BYTES)
        self.caustics = CausticsTexture(ctx)

    def bind(self, camera: Camera, t: float, look: Look) -> None:
        self.buffer.write(frame_block(camera, t, look))
        self.buffer.bind_to_uniform_block(0)
        self.caustics.use()

    def bind_view(self, view_proj: np.ndarray, look: Look) -> None:
        """The block of one view given by its matrix (an impostor capture's), at time 0."""
        self.buffer.write(frame_block_matrix(view_proj, 0.0, look))
        self.buffer.bind_to_uniform_block(0)

    def release(self) -> None:
        self.buffer.release()
        self.caustics.release()


@dataclass
class PassFrame:
    """One frame as its passes see it. ``times`` (a profiled frame) collects each pass's
    wall time in ms; ``prims`` collects the passes' primitives-generated queries, read once
    the frame is done."""

    ctx: object
    camera: Camera
    t: float
    look: Look
    targets: FrameTargets
    block: FrameBlock
    times: dict | None = None
    prims: dict = field(default_factory=dict)

    def bind_frame(self) -> None:
        """The renderer's frame block for this frame (the tip and impostor passes bind their
        own at the same binding)."""
        self.block.bind(self.camera, self.t, self.look)

    def counted(self, name: str) -> queries.counted:
        return queries.counted(self.ctx, self.prims, name, self.times)

    def timed(self, name: str) -> queries.timed:
        return queries.timed(self.ctx, self.times, name)


class FrameClock:
    """The frame's CPU clock and its GPU timer query where the driver has one; both start
    when it is made."""

    def __init__(self, ctx):
        self.t0 = time.perf_counter()
        self.timer = queries.optional_query(ctx, time=True)
        if self.timer is not None:
            self.timer.mglo.begin()

    def ms(self) -> float:
        """Wall time since the start, in ms."""
        return (time.perf_counter() - self.t0) * 1e3

    def stop_gpu(self) -> None:
        if self.timer is not None:
            self.timer.mglo.end()

    def gpu_ms(self) -> float | str:
        """The GPU time between the start and stop_gpu (waits for it), or "unavailable"."""
        if self.timer is None:
            return "unavailable"
        ns = self.timer.elapsed
        # moderngl reads the 32-bit result: a saturated value (4.29 s) is no measurement
        return ns / 1e6 if 0 < ns < 0xFFFFFFFF else "unavailable"
