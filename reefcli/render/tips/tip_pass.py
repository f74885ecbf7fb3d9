"""TipPass: every tip instance of the reef drawn by two-pass instancing (paper Fig. 8).

    tips = TipPass(ctx, atlas, instances)       # tips.npz and instances.npz arrays
    tips.cull(camera)                           # pass 1 on the GPU (method "compute"/"feedback")
    tips.draw(camera, time, look)               # pass 2: one multi-draw-indirect per LOD
    tips.stats()                                # per-LOD counts, read back only here

Camera, time and the underwater look reach the shaders through the per-frame block of
shaders/include/frame.glsl (reefcli.render.look.frame_block), which the pass writes into its
own uniform buffer and binds at binding 0 before each pass, so it works inside the reef frame
and on its own. draw() renders into whatever framebuffer is bound, with depth testing on.
"""

from __future__ import annotations

import numpy as np

from reefcli.errors import ReefError
from reefcli.gl.programs import load_program
from reefcli.render.look import FRAME_BLOCK_BYTES, Look, frame_block
from reefcli.render.tips.arrays import (
    Atlas,
    Instances,
    check_atlas,
    check_instances,
    pack_instances,
    type_layout,
)
from reefcli.render.tips.culling import CULLERS
from reefcli.render.tips.reference import cull_reference

DEFAULT_COLOR = (0.86, 0.58, 0.62)  # a pale polyp pink, for tips drawn without species colours
ROUGHNESS = 0.6


def _set(program, name: str, value) -> None:
    """Write a uniform the compiler kept (unused ones are optimised away)."""
    member = program.get(name, None)
    if member is None:
        return
    if isinstance(value, np.ndarray):
        member.write(np.ascontiguousarray(value, np.float32).tobytes())
    else:
        member.value = value


class TipPass:
    def __init__(self, ctx, atlas: dict | Atlas, instances: dict | Instances, *,
                 method: str = "compute", sway: float = 0.05, sway_hz: float = 0.35,
                 current: tuple[float, float] = (1.0, 0.0), type_colors=None,
                 local_append: bool = True, min_pixels: float = 0.0, tints=None):
        """``tints``: (N, 3) per instance, its owner's colour multiplier (default 1)."""
        if method not in CULLERS:
            raise ReefError(f"tip culling method {method!r}: expected one of "
                            f"{', '.join(CULLERS)}")
        if not 0.0 <= sway <= 0.5:
            raise ReefError(f"tip sway {sway}: expected 0..0.5 tip lengths")
        self.ctx = ctx
        self.atlas = atlas if isinstance(atlas, Atlas) else check_atlas(atlas)
        self.instances = (instances if isinstance(instances, Instances)
                          else check_instances(instances, self.atlas.types))
        self.method, self.sway, self.sway_hz = method, float(sway), float(sway_hz)
        # Compute method: gather appends per work group in shared memory (one global atomic
        # per stream and group). Right for GPUs; llvmpipe runs barriers as coroutine switches
        # and is about a quarter faster with plain global atomics (bench tips_cull).
        self.local_append = bool(local_append)
        # Detail culling: instances whose bounding sphere is under this many pixels across
        # are dropped in pass 1 (0 keeps every instance in the frustum).
        last = float(self.atlas.lod_pixels[-1])
        if not 0.0 <= min_pixels < last:
            raise ReefError(f"tip min_pixels {min_pixels}: expected 0 up to the last LOD "
                            f"threshold ({last} pixels)")
        self.min_pixels = float(min_pixels)
        c = np.asarray(current, np.float64)
        self.current = tuple(float(v) for v in c / max(np.linalg.norm(c), 1e-12))
        types, lods = self.atlas.types, self.atlas.lods
        self.count = len(self.instances)
        self.streams = types * lods
        self.type_start, self.type_count, self.order = type_layout(self.instances.type, types)

        colors = np.tile(np.array([*DEFAULT_COLOR, ROUGHNESS], np.float32), (types, 1))
        if type_colors is not None:
            given = np.asarray(type_colors, np.float32)
            if given.shape != (types, 3):
                raise ReefError(f"tip type_colors: expected a ({types}, 3) array, got "
                                f"{given.shape}")
            colors[:, :3] = given
        # Command c = lod * types + type: (first index, index count, base vertex, type start).
        ranges = np.empty((lods, types, 4), np.int32)
        ranges[..., :3] = self.atlas.ranges.transpose(1, 0, 2)
        ranges[..., 3] = self.type_start[None, :]

        self.vbo = ctx.buffer(self.atlas.vertices)
        self.ibo = ctx.buffer(self.atlas.indices)
        packed = pack_instances(self.instances)
        self.instance_buffer = ctx.buffer(packed if self.count else np.zeros(7, np.uint32))
        self.bounds = ctx.buffer(self.atlas.bound_radius)
        self.ranges = ctx.buffer(ranges)
        self.colors = ctx.buffer(colors)
        tint4 = np.ones((max(self.count, 1), 4), np.float32)
        if tints is not None and self.count:
            tint4[:, :3] = np.asarray(tints, np.float32).reshape(self.count, 3)
        self.tints = ctx.buffer(tint4)
        self.commands = ctx.buffer(reserve=20 * self.streams)
        self.frame = ctx.buffer(reserve=FRAME_BLOCK_BYTES)
        self.reset_program = load_program(ctx, "tips_cull", {
            "LODS": lods, "STREAMS": self.streams, "RESET_COMMANDS": 1})
        self.program = load_program(ctx, "tips", {"LODS": lods})
        self._cullers = {}
        self._culled = None  # the culler whose streams the commands describe
        # The dynamics (reefcli/render/motion_gpu.py: bind() and reach), or None: still.
        self.motion = None
        self._no_motion = ctx.buffer(np.full(4, 0xFFFFFFFF, np.uint32))
        self._capture = None  # draw_range's buffers, made on first use
        self._ids = None  # draw_ids's buffers and vertex arrays, made on first use

    # -- pieces the cullers share ------------------------------------------------------------
    def draw_vertex_array(self, stream_buffer, program=None):
        """Atlas vertices per vertex, the instance index from ``stream_buffer`` per instance
        (for the pass's program, or ``program``: the ID pass's)."""
        return self.ctx.vertex_array(
            program or self.program, [(self.vbo, "3f 3f 8x", "in_position", "in_normal"),
                                      (stream_buffer, "1u/i", "in_instance")],
            self.ibo, index_element_size=4, skip_errors=True)

    def reset_commands(self, stream_stride: int) -> None:
        """Commands rewritten on the GPU from the atlas ranges, visible counts zeroed."""
        self.commands.bind_to_storage_buffer(2)
        self.ranges.bind_to_storage_buffer(4)
        self.reset_program["u_types"] = self.atlas.types
        self.reset_program["u_stream_stride"] = stream_stride
        self.reset_program.run(-(-self.streams // 256))
        self.ctx.memory_barrier(self.ctx.SHADER_STORAGE_BARRIER_BIT
                                | self.ctx.COMMAND_BARRIER_BIT)

    def bind_cull_buffers(self) -> None:
        self.instance_buffer.bind_to_storage_buffer(0)
        self.bounds.bind_to_storage_buffer(1)
        self.commands.bind_to_storage_buffer(2)
        self.ranges.bind_to_storage_buffer(4)

    def bind_frame(self, camera, time: float = 0.0, look: Look | None = None) -> None:
        self.frame.write(frame_block(camera, float(time), look or Look()))
        self.frame.bind_to_uniform_block(0)

    def set_cull_uniforms(self, program, camera) -> None:
        self.bind_frame(camera)
        _set(program, "u_lod_pixels", self.atlas.lod_pixels)
        _set(program, "u_sway", self.sway)
        _set(program, "u_min_pixels", self.min_pixels)
        _set(program, "u_motion_reach", self.motion.reach if self.motion else 0.0)

    # -- the contract --------------------------------------------------------------------------
    def culler(self, method: str | None = None):
        method = method or self.method
        if method not in CULLERS:
            raise ReefError(f"tip culling method {method!r}: expected one of "
                            f"{', '.join(CULLERS)}")
        if method not in self._cullers:
            self._cullers[method] = CULLERS[method](self)
        return self._cullers[method]

    def cull(self, camera, method: str | None = None, ranges=None) -> None:
        """Pass 1 on the GPU: frustum test and LOD choice per instance into the streams and
        the indirect commands. ``method`` overrides the pass's own for this call.
        ``ranges``: (first, count) runs of instances that may be visible (the renderer's
        batches in the frustum); the others are culled without a test."""
        culler = self.culler(method)
        culler.run(camera, ranges)
        self._culled = culler

    def draw(self, camera, time: float = 0.0, look: Look | None = None,
             types: np.ndarray | None = None) -> None:
        """Pass 2: per LOD one multi-draw of the type commands, counts taken on the GPU.
        ``look`` (default Look()) carries the water, --lod-colors and --wireframe. ``types``
        (bool per tip type): only those types' commands are drawn (the preview's species
        filter), one multi-draw per run of shown types."""
        if self._culled is None:
            self.cull(camera)
        self.colors.bind_to_storage_buffer(6)
        self.tints.bind_to_storage_buffer(13)
        self._draw_streams(self.program, self._culled.vertex_arrays, camera, time, look, types)

    def _draw_streams(self, program, vertex_arrays, camera, time: float, look: Look | None,
                      types: np.ndarray | None) -> None:
        """Pass 2's draws with ``program`` through ``vertex_arrays`` (one per LOD, on the
        last cull's streams): the frame, the sway and the dynamics bound, then per LOD one
        multi-draw per run of shown types."""
        ctx = self.ctx
        self.bind_frame(camera, time, look)
        _set(program, "u_sway", self.sway)
        _set(program, "u_sway_hz", self.sway_hz)
        _set(program, "u_current", self.current)
        _set(program, "u_motion", 1 if self.motion else 0)
        if self.motion:
            self.motion.bind()
        else:
            for binding in (7, 8, 9, 10):
                self._no_motion.bind_to_storage_buffer(binding)
        self.instance_buffer.bind_to_storage_buffer(0)
        ctx.enable(ctx.DEPTH_TEST)
        n = self.atlas.types
        runs = [(0, n)] if types is None else _runs(np.asarray(types, bool))
        for lod, vao in enumerate(vertex_arrays):
            _set(program, "u_lod", lod)
            for first, count in runs:
                vao.render_indirect(self.commands, ctx.TRIANGLES, count=count,
                                    first=lod * n + first)

    def draw_ids(self, camera, time: float, look: Look | None, type_species: np.ndarray,
                 owner: np.ndarray, types: np.ndarray | None = None) -> None:
        """Pass 2 of the ID pass (reefcli/render/ids.py) over the last cull's streams: each
        tip writes its type's legend index (``type_species``, a float per tip type) and its
        owner's population index (``owner``, per instance)."""
        if self._culled is None:
            self.cull(camera)
        ctx, lods = self.ctx, self.atlas.lods
        program = load_program(ctx, "tips", {"LODS": lods, "ID_PASS": 1})
        if self._ids is None:
            self._ids = {"owner": ctx.buffer(np.ascontiguousarray(owner, np.uint32).tobytes()
                                             or bytes(4)),
                         "species": ctx.buffer(np.ascontiguousarray(type_species, np.float32)
                                               .tobytes() or bytes(4)), "vaos": {}}
        ids = self._ids
        culler = self._culled
        if id(culler) not in ids["vaos"]:
            streams = culler.streams if isinstance(culler.streams, list) else \
                [culler.streams] * lods
            made: dict[int, object] = {}  # one vertex array per stream buffer
            for s in streams:
                if id(s) not in made:
                    made[id(s)] = self.draw_vertex_array(s, program)
            ids["vaos"][id(culler)] = [made[id(s)] for s in streams]
        ids["owner"].bind_to_storage_buffer(11)
        ids["species"].bind_to_storage_buffer(12)
        self._draw_streams(program, ids["vaos"][id(culler)], camera, time, look, types)

    def draw_range(self, first: int, count: int, lod: int | None = None,
                   min_scale: float = 0.0) -> int:
        """Instances ``first`` .. ``first + count`` (a batch's: bake sorts them by batch) at
        least ``min_scale`` long, at one LOD (default the coarsest), unswayed, as unlit
        linear albedo, with the frame block the caller bound: the impostor capture draws a
        batch's tips with it. No cull: the caller's view holds the whole batch. Returns the
        instances drawn."""
        if count <= 0:
            return 0
        lod = self.atlas.lods - 1 if lod is None else int(lod)
        program = load_program(self.ctx, "tips", {"LODS": self.atlas.lods, "CAPTURE_ALBEDO": 1})
        if self._capture is None:
            self._capture = {"key": None, "stream": None, "vao": None,
                             "commands": self.ctx.buffer(reserve=20 * self.atlas.types)}
        cap = self._capture
        key = (first, count, lod, float(min_scale))
        if cap["key"] != key:
            index = np.arange(first, first + count)
            index = index[self.instances.scale[index] >= min_scale]
            if not len(index):
                cap["key"], cap["draws"], cap["drawn"] = key, 0, 0
                return 0
            types = self.instances.type[index].astype(np.int64)
            order = np.argsort(types, kind="stable")
            stream = index[order].astype(np.uint32)
            if cap["stream"] is None or cap["stream"].size < stream.nbytes:
                for name in ("vao", "stream"):
                    if cap[name] is not None:
                        cap[name].release()
                cap["stream"] = self.ctx.buffer(reserve=max(stream.nbytes, 4096))
                # The capture shades nothing: the normal is compiled out.
                cap["vao"] = self.ctx.vertex_array(
                    program, [(self.vbo, "3f 20x", "in_position"),
                              (cap["stream"], "1u/i", "in_instance")],
                    self.ibo, index_element_size=4)
            cap["stream"].write(stream.tobytes())
            present, at, n = np.unique(types[order], return_index=True, return_counts=True)
            r = self.atlas.ranges[present, lod]  # first index, index count, base vertex
            commands = np.stack([r[:, 1], n, r[:, 0], r[:, 2], at], 1).astype(np.uint32)
            cap["commands"].write(commands.tobytes())
            cap["key"], cap["draws"], cap["drawn"] = key, len(commands), len(index)
        if not cap["draws"]:
            return 0
        _set(program, "u_sway", 0.0)
        self.instance_buffer.bind_to_storage_buffer(0)
        self.colors.bind_to_storage_buffer(6)
        self.tints.bind_to_storage_buffer(13)
        cap["vao"].render_indirect(cap["commands"], self.ctx.TRIANGLES, count=cap["draws"])
        return cap["drawn"]

    def commands_array(self) -> np.ndarray:
        """(LODS, types, 5) uint32: the indirect commands as the GPU left them (a read-back)."""
        data = np.frombuffer(self.commands.read(), np.uint32)
        return data.reshape(self.atlas.lods, self.atlas.types, 5)

    def stats(self, types: np.ndarray | None = None) -> dict:
        """Visible instances per LOD after the last cull (reads the commands back), of the
        ``types`` shown (bool per tip type; default all)."""
        if self._culled is None:
            raise ReefError("tip stats: no cull has run yet (call cull(camera) first)")
        visible = self.commands_array()[:, :, 1].astype(np.int64)
        if types is not None:
            visible = visible * np.asarray(types, bool)[None, :]
        per_lod = visible.sum(axis=1)
        return {"method": self._culled.name, "instances": self.count,
                "visible": int(per_lod.sum()), "culled": self.count - int(per_lod.sum()),
                "per_lod": [int(v) for v in per_lod]}

    def stream(self, tip_type: int, lod: int) -> np.ndarray:
        """Instance indices in the (type, LOD) stream after the last cull (a read-back)."""
        if self._culled is None:
            raise ReefError("tip streams: no cull has run yet (call cull(camera) first)")
        count = int(self.commands_array()[lod, tip_type, 1])
        return self._culled.read_stream(lod, int(self.type_start[tip_type]), count)

    def reference(self, camera) -> dict:
        """cull_reference for this pass's arrays and sway."""
        return cull_reference(self.atlas, self.instances, camera, self.sway, self.min_pixels)

    def release(self) -> None:
        for culler in self._cullers.values():
            culler.release()
        if self._capture is not None:
            for name in ("vao", "stream", "commands"):
                if self._capture[name] is not None:
                    self._capture[name].release()
        if self._ids is not None:
            for vaos in self._ids["vaos"].values():
                for vao in {id(v): v for v in vaos}.values():
                    vao.release()
            self._ids["owner"].release()
            self._ids["species"].release()
        for obj in (self.vbo, self.ibo, self.instance_buffer, self.bounds, self.ranges,
                    self.colors, self.tints, self.commands, self.frame):
            obj.release()


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(first, count) of each run of True in ``mask``."""
    edges = np.flatnonzero(np.diff(np.r_[0, mask.astype(np.int8), 0]))
    return [(int(a), int(b - a)) for a, b in zip(edges[::2], edges[1::2], strict=True)]
