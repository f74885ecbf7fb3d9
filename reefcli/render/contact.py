"""Contact occlusion: the dark ring where a colony meets the bed (the sky its base hides from
the sand around it), baked once per renderer into a map-space texture that the seabed's shader
reads (shaders/contact.glsl, terrain.glsl).

    contact = ContactOcclusion(ctx, reef)     # splats every sessile colony's disc
    contact.use()                             # unit 9, with the seabed's uniforms

Each benthic individual (the species' ``ecology.layer``; fish and urchins roam) splats a disc
of CONTACT_REACH radii: occlusion 1 under the colony, (r / d)^2 beyond it (the share of the
sky a dome of radius r hides, roughly, at distance d), faded to 0 at the rim; overlapping
discs keep the largest. The texture has texels of TEXEL_M (coarser on maps
wider than MAX_TEXELS of them); the seabed darkens its albedo by STRENGTH x occlusion.
"""

from __future__ import annotations

import math

import numpy as np

from reefcli.gl.programs import load_program, set_uniforms

CONTACT_UNIT = 9
CONTACT_REACH = 2.5  # radii
TEXEL_M = 0.08
MAX_TEXELS = 4096
STRENGTH = 0.6


class ContactOcclusion:
    def __init__(self, ctx, reef):
        self.ctx = ctx
        rows, cols = reef.depth.shape
        px = float(reef.pixel_size)
        self.size_m = (cols * px, rows * px)
        texel = max(TEXEL_M, max(self.size_m) / MAX_TEXELS)
        size = tuple(max(1, math.ceil(m / texel)) for m in self.size_m)
        self.texture = ctx.texture(size, 1, dtype="f2")
        self.texture.filter = (ctx.LINEAR, ctx.LINEAR)
        self.texture.repeat_x = self.texture.repeat_y = False
        self.count = self._splat(reef, size)

    def _discs(self, reef) -> np.ndarray:
        pop = reef.pop
        # Colonies standing on the bed darken it; fish roam, and turf and crusts are the bed.
        flat = np.array([layer in ("mobile", "substrate") for layer in reef.layers()], bool)
        keep = ~flat[pop.species] if len(flat) else np.ones(len(pop.x), bool)
        return np.column_stack([pop.x[keep], pop.y[keep], pop.radius[keep]]).astype(np.float32)

    def _splat(self, reef, size) -> int:
        ctx = self.ctx
        discs = self._discs(reef)
        fbo = ctx.framebuffer([self.texture])
        fbo.use()
        ctx.viewport = (0, 0, *size)
        fbo.clear(0.0, 0.0, 0.0, 0.0)
        if len(discs):
            prog = load_program(ctx, "contact")
            quad = ctx.buffer(np.array([-1, -1, 1, -1, -1, 1, 1, 1], np.float32))
            inst = ctx.buffer(discs)
            vao = ctx.vertex_array(prog, [(quad, "2f", "in_corner"),
                                          (inst, "3f/i", "in_disc")])
            set_uniforms(prog, u_size_m=self.size_m, u_reach=CONTACT_REACH)
            ctx.enable_only(ctx.BLEND)
            ctx.blend_func = ctx.ONE, ctx.ONE
            ctx.blend_equation = ctx.MAX
            vao.render(ctx.TRIANGLE_STRIP, instances=len(discs))
            ctx.blend_equation = ctx.FUNC_ADD
            ctx.enable_only(ctx.NOTHING)
            for obj in (vao, inst, quad):
                obj.release()
        from reefcli.gl.context import scratch_framebuffer

        scratch_framebuffer(ctx).use()
        fbo.release()
        return len(discs)

    def occlusion(self) -> np.ndarray:
        """The texture read back ((rows, cols) float32, row 0 at y = 0): for tests."""
        w, h = self.texture.size
        return np.frombuffer(self.texture.read(), np.float16).reshape(h, w).astype(np.float32)

    @property
    def nbytes(self) -> int:
        w, h = self.texture.size
        return w * h * 2

    def use(self, program, on: bool) -> None:
        self.texture.use(CONTACT_UNIT)
        set_uniforms(program, u_contact=CONTACT_UNIT, u_contact_size=self.size_m,
                     u_contact_strength=STRENGTH if on else 0.0)

    def release(self) -> None:
        self.texture.release()
