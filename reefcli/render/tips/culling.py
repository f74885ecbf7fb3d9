"""Pass 1 of the tip instancing (paper section 5.2.2, Fig. 8), two ways, by name in CULLERS.

Both leave the same thing behind: the DrawElementsIndirectCommand buffer of the TipPass,
command ``lod * types + type`` = (index count, visible instances, first index, base vertex,
base instance), and per LOD a vertex array whose per-instance attribute reads the stream the
command's base instance points into. Nothing is read back to the CPU.

- "compute": one compute dispatch; each thread culls one instance and appends it with an
  atomic add on the command's instanceCount (gathered per work group in shared memory first).
  Streams: one buffer of LODS x N slots.
- "feedback": the paper's vertex + geometry shader with transform feedback, one vertex
  stream per LOD (up to the driver's GL_MAX_VERTEX_STREAMS per run, 4 on Mesa), one run per
  tip type over its instances sorted by type; counts from per-stream primitives-written
  queries that a query buffer object writes into the commands on the GPU. Streams: one
  buffer of N slots per LOD.
"""

from __future__ import annotations

import numpy as np

from reefcli.gl.programs import load_program
from reefcli.render.tips import rawgl

GROUP = 256  # local_size_x of tips_cull.glsl
LOCAL_APPEND_MAX = 1024  # shared-memory append counters up to this many streams


def _dispatch_grid(n: int) -> tuple[int, int]:
    groups = max(1, -(-n // GROUP))
    gx = min(groups, 65535)
    return gx, -(-groups // gx)


class ComputeCuller:
    name = "compute"

    def __init__(self, tips):
        ctx, n, lods = tips.ctx, tips.count, tips.atlas.lods
        self.tips = tips
        defines = {"LODS": lods, "STREAMS": tips.streams}
        if tips.local_append and tips.streams <= LOCAL_APPEND_MAX:
            defines["LOCAL_APPEND"] = 1
        self.program = load_program(ctx, "tips_cull", defines)
        self.streams = ctx.buffer(reserve=4 * max(1, lods * n))
        vao = tips.draw_vertex_array(self.streams)
        self.vertex_arrays = [vao] * lods
        self.stride = n

    def run(self, camera, ranges=None) -> None:
        """``ranges``: (first, count) runs of instances to test (the others count as culled;
        default all), one dispatch each."""
        tips = self.tips
        tips.reset_commands(self.stride)
        if tips.count == 0:
            return
        tips.bind_cull_buffers()
        self.streams.bind_to_storage_buffer(3)
        tips.set_cull_uniforms(self.program, camera)
        self.program["u_types"] = tips.atlas.types
        for first, count in ((0, tips.count),) if ranges is None else ranges:
            if count <= 0:
                continue
            self.program["u_first"] = int(first)
            self.program["u_count"] = int(count)
            self.program.run(*_dispatch_grid(int(count)))
        ctx = tips.ctx
        ctx.memory_barrier(ctx.COMMAND_BARRIER_BIT | ctx.VERTEX_ATTRIB_ARRAY_BARRIER_BIT
                           | ctx.SHADER_STORAGE_BARRIER_BIT)

    def read_stream(self, lod: int, start: int, count: int) -> np.ndarray:
        offset = 4 * (lod * self.stride + start)
        return np.frombuffer(self.streams.read(4 * count, offset=offset), np.uint32)

    def release(self) -> None:
        for obj in (self.vertex_arrays[0], self.streams):
            obj.release()


class FeedbackCuller:
    name = "feedback"

    def __init__(self, tips):
        ctx, n, lods = tips.ctx, tips.count, tips.atlas.lods
        self.tips = tips
        per_run = max(1, min(rawgl.get_integer(rawgl.MAX_VERTEX_STREAMS),
                             rawgl.get_integer(rawgl.MAX_TRANSFORM_FEEDBACK_BUFFERS), 4))
        self.runs = [(base, min(per_run, lods - base)) for base in range(0, lods, per_run)]
        self.programs = {streams: load_program(ctx, "tips_feedback",
                                               {"LODS": lods, "STREAMS": streams},
                                               _varyings(streams))
                         for _base, streams in self.runs}
        self.point_arrays = {k: ctx.vertex_array(p, []) for k, p in self.programs.items()}
        self.order = ctx.buffer(tips.order if n else np.zeros(1, np.uint32))
        self.streams = [ctx.buffer(reserve=4 * max(1, n)) for _ in range(lods)]
        self.vertex_arrays = [tips.draw_vertex_array(s) for s in self.streams]
        self.queries = rawgl.StreamQueries(tips.streams)
        # Transform feedback draws need a complete framebuffer bound, even with the
        # rasterizer off; a standalone context has none until the caller binds one.
        self.framebuffer = ctx.simple_framebuffer((1, 1))
        self.stride = 0

    def run(self, camera, ranges=None) -> None:
        """Every instance (``ranges`` is for the compute culler; this one tests all)."""
        tips = self.tips
        types = tips.atlas.types
        tips.reset_commands(self.stride)
        if tips.count == 0:
            return
        ctx = tips.ctx
        previous = ctx.fbo
        self.framebuffer.use()
        tips.bind_cull_buffers()
        self.order.bind_to_storage_buffer(5)
        written = []
        for base, streams in self.runs:
            program = self.programs[streams]
            tips.set_cull_uniforms(program, camera)
            program["u_lod_base"] = base
            for t in np.flatnonzero(tips.type_count):
                start, count = int(tips.type_start[t]), int(tips.type_count[t])
                commands = [(base + s) * types + int(t) for s in range(streams)]
                for s, c in enumerate(commands):
                    self.queries.begin(c, s)
                self.point_arrays[streams].transform(
                    self.streams[base:base + streams], ctx.POINTS, vertices=count,
                    first=start, buffer_offset=4 * start)
                for s in range(streams):
                    self.queries.end(s)
                written += [(c, 20 * c + 4) for c in commands]  # instanceCount of command c
        self.queries.write_results(tips.commands.glo, written)
        if previous is not None:
            previous.use()
        ctx.memory_barrier(ctx.COMMAND_BARRIER_BIT | ctx.VERTEX_ATTRIB_ARRAY_BARRIER_BIT)

    def read_stream(self, lod: int, start: int, count: int) -> np.ndarray:
        return np.frombuffer(self.streams[lod].read(4 * count, offset=4 * start), np.uint32)

    def release(self) -> None:
        self.queries.release()
        for obj in (*self.vertex_arrays, *self.point_arrays.values(), *self.streams,
                    self.order, self.framebuffer):
            obj.release()


def _varyings(streams: int) -> list[str]:
    """The feedback program's outputs: one index per vertex stream, each into its own buffer."""
    names = [f"tip_index{s}" for s in range(streams)]
    return [v for s in names for v in (s, "gl_NextBuffer")][:-1]


CULLERS = {"compute": ComputeCuller, "feedback": FeedbackCuller}
