"""The fully expanded reef as plain meshes: every variant expanded offline at one uniform level
(reefcli/gl/expand.py) and drawn as instanced triangles (shaders/mesh.glsl) with the same
instances, batches and material as the tessellated path. The benchmark's baseline: what the
GPU expansion saves in time and memory."""

from __future__ import annotations

import numpy as np

from reefcli.gl.expand import expand_full
from reefcli.gl.programs import load_program, set_uniforms
from reefcli.render.meshes import COMMAND_UINTS

PLAIN_VERTEX_FLOATS = 9  # position 3, PN normal 3, uv 2, height fraction 1


def expanded_variants(arrays: dict, param, level: int, ctx=None):
    """(vertices (V, 9) f32, triangles (T, 3) u32 local per variant, first vertex (k+1,),
    first triangle (k+1,)) of all of a species' variants at ``level``, expanded in one pass
    (the variants share no points, so the weld keeps them apart and in order)."""
    poff = np.asarray(arrays["point_offsets"], np.int64)
    toff = np.asarray(arrays["triangle_offsets"], np.int64)
    variant = np.repeat(np.arange(len(toff) - 1), np.diff(toff))
    tris = np.asarray(arrays["triangles"], np.int64) + poff[variant][:, None]
    e = expand_full(arrays["points"], arrays["normals"], tris, arrays["uv"], param, level,
                    ctx=ctx)
    # Shading uv per vertex: a vertex on a seam takes one side's; the seam columns are a few
    # pixels wide at most and the benchmark's PSNR includes them.
    uv = np.zeros((len(e.points), 2), np.float32)
    uv[e.triangles.reshape(-1)] = e.corner_uv.reshape(-1, 2)
    verts = np.concatenate([e.points, e.surface_normals, uv, e.height[:, None]],
                           axis=1).astype(np.float32)
    tfirst = toff * level * level
    out_variant = np.repeat(np.arange(len(toff) - 1), np.diff(tfirst))
    vfirst = np.zeros(len(toff), np.int64)
    first = np.full(len(toff) - 1, len(verts), np.int64)
    np.minimum.at(first, out_variant, e.triangles.min(axis=1).astype(np.int64))
    vfirst[:-1] = first
    vfirst[-1] = len(verts)
    vfirst = np.minimum.accumulate(vfirst[::-1])[::-1]  # a variant without triangles
    local = e.triangles.astype(np.int64) - vfirst[out_variant][:, None]
    return verts, local.astype(np.uint32), vfirst, tfirst


def command_variants(geom, commands: np.ndarray) -> np.ndarray:
    """The variant each indirect command of a species draws."""
    return np.searchsorted(geom.variant_first_patch, commands[:, 2].astype(np.int64) // 9,
                           side="right") - 1


class PlainSpecies:
    """One species' expanded variants on the GPU, drawn with the tessellated path's
    instance buffer and batch commands (re-targeted at the plain index ranges)."""

    def __init__(self, ctx, draw, level: int, program, skin_param):
        geom = draw.geom
        self.draw_src = draw
        self.level = int(level)
        verts, tris, vfirst, tfirst = expanded_variants(draw.reef_arrays, skin_param, level,
                                                        ctx=ctx)
        self.vbo = ctx.buffer(verts.tobytes() or bytes(36))
        self.ibo = ctx.buffer(tris.tobytes() or bytes(12))
        self.vao = ctx.vertex_array(
            program, [(self.vbo, "3f 3f 2f 1f", "in_pos", "in_normal", "in_uv", "in_height"),
                      (draw.buffers.inst, "4f 1f/i", "in_inst", "in_yaw"),
                      (draw.buffers.tint, "3f/i", "in_tint")],
            index_buffer=self.ibo, index_element_size=4)
        # Map each tessellated command (first patch index) to the variant's plain range.
        cmds = geom.commands.astype(np.int64).copy()
        variant = command_variants(geom, cmds)
        cmds[:, 0] = (tfirst[variant + 1] - tfirst[variant]) * 3
        cmds[:, 2] = tfirst[variant] * 3
        cmds[:, 3] = vfirst[variant]
        self.commands = cmds.astype(np.uint32)
        self.indirect = ctx.buffer(reserve=max(len(cmds), 1) * COMMAND_UINTS * 4)
        self.triangles_per_variant = np.diff(tfirst)

    @property
    def nbytes(self) -> int:
        return self.vbo.size + self.ibo.size

    def draw(self, batches: np.ndarray, mode) -> tuple[int, int]:
        bc = self.draw_src.geom.batch_commands
        parts = [self.commands[f:f + c] for b in batches.tolist()
                 if (fc := bc.get(b)) for f, c in [fc]]
        if not parts:
            return 0, 0
        cmds = np.concatenate(parts)
        self.indirect.write(cmds.tobytes())
        self.vao.render_indirect(self.indirect, mode=mode, count=len(cmds))
        return int(cmds[:, 1].sum()), int((cmds[:, 0].astype(np.int64) // 3 * cmds[:, 1]).sum())

    def release(self) -> None:
        for obj in (self.vao, self.vbo, self.ibo, self.indirect):
            obj.release()


class PlainReef:
    """The renderer's species as fully expanded plain meshes at one level."""

    def __init__(self, renderer, level: int):
        from reefcli.gl.expand import param_from_skin

        self.renderer = renderer
        self.level = int(level)
        ctx = renderer.ctx
        self.program = load_program(ctx, "mesh")
        self.species = [PlainSpecies(ctx, sp, level, self.program,
                                     param_from_skin(renderer.reef.skins.get(sp.sid)))
                        for sp in renderer.species]

    @property
    def nbytes(self) -> int:
        return sum(s.nbytes for s in self.species)

    def draw_base(self, batches: np.ndarray, expand: bool = True, camera=None,
                  look=None) -> dict:
        """Renderer.draw_base's stand-in: every batch as expanded plain triangles."""
        import moderngl

        from reefcli.render.base_pass import bind_bed

        instances = triangles = 0
        set_uniforms(self.program, u_level=float(self.level))
        bind_bed(self.renderer.base_pass.bed, [self.program])  # mats follow the bed
        for plain in self.species:
            sp = plain.draw_src
            mine = batches[self.renderer.batch_species[batches]
                           == self.renderer.reef.species.index(sp.sid)]
            if not len(mine):
                continue
            sp.uniforms(self.program, True)
            i, t = plain.draw(mine, moderngl.TRIANGLES)
            instances += i
            triangles += t
        return {"instances": instances, "triangles": triangles, "tessellated": 0,
                "plain": len(batches), "instances_tessellated": 0}

    def release(self) -> None:
        for s in self.species:
            s.release()
