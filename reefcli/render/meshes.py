"""The reef's base meshes on the GPU: per species one vertex buffer and one PN-AEN patch buffer
holding all its variants, one instance buffer (position, scale, yaw per individual, ordered by
batch and variant), and per batch the indirect draw commands of its variant groups. A frame
culls batches on the CPU (their boxes against the frustum) and issues one multi-draw-indirect
per species over the surviving batches' commands.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from reefcli.gl.pnaen import PATCH_SIZE, build_patches

INSTANCE_FLOATS = 5  # x, y, z, scale, yaw
COMMAND_UINTS = 5  # count, instanceCount, firstIndex, baseVertex, baseInstance


@dataclass
class SpeciesGeometry:
    """CPU arrays of one species, ready to upload."""

    sid: str
    vertices: np.ndarray  # (V, 14) f32, all variants
    patches: np.ndarray  # (T, 9) u32, local to each variant's vertices (u16 on the GPU)
    variant_first_patch: np.ndarray  # (k+1,) offsets into patches
    variant_first_vertex: np.ndarray  # (k+1,) offsets into vertices
    instances: np.ndarray  # (n, 5) f32, in draw order
    individual: np.ndarray  # (n,) population index of each instance row
    commands: np.ndarray  # (c, 5) u32 indirect commands
    batch_commands: dict[int, tuple[int, int]]  # global batch index -> (first, count)
    batch_edge_max: dict[int, float]  # global batch index -> longest posed base-mesh edge (m)
    batch_rows: dict[int, tuple[int, int]]  # global batch index -> (first row, rows)
    row_variant: np.ndarray  # (n,) variant of each instance row
    row_edge: np.ndarray  # (n,) longest posed edge of the row's mesh (m)
    row_lo: np.ndarray  # (n, 3) world box of the row's posed base mesh
    row_hi: np.ndarray  # (n, 3)

    @property
    def n_triangles(self) -> int:
        return len(self.patches)


def species_patches(arrays: dict):
    """PN-AEN patches of all of a species' variants in one pass: (PatchMesh with patch
    indices local to each variant's vertices, first vertex per variant (k+1,), first patch per
    variant (k+1,)). Variants share no points, so the global build splits cleanly."""
    poff = np.asarray(arrays["point_offsets"], np.int64)
    toff = np.asarray(arrays["triangle_offsets"], np.int64)
    variant = np.repeat(np.arange(len(toff) - 1), np.diff(toff))
    tris = np.asarray(arrays["triangles"], np.int64) + poff[variant][:, None]
    mesh = build_patches(arrays["points"], arrays["normals"], tris, arrays["uv"])
    # Vertices are numbered in first-appearance order along the triangles, so each variant's
    # vertices are one contiguous run.
    vvar = np.searchsorted(poff, mesh.vertex_point, side="right") - 1
    vfirst = np.searchsorted(vvar, np.arange(len(poff)), side="left").astype(np.int64)
    local = mesh.patches.astype(np.int64) - vfirst[variant][:, None]
    from dataclasses import replace

    return replace(mesh, patches=local.astype(np.uint32)), vfirst, toff


def species_geometry(sid: str, arrays: dict, members_by_batch: dict[int, np.ndarray],
                     pop, z: np.ndarray, variant_of: np.ndarray,
                     scale_of: np.ndarray) -> SpeciesGeometry:
    """``arrays``: decode.npz's arrays of the species; ``members_by_batch``: global batch
    index -> population indices; ``variant_of``/``scale_of``: per population index (only the
    species' entries are read)."""
    mesh, vfirst, pfirst = species_patches(arrays)
    verts, patches = [mesh.vertices], [mesh.patches]
    edge_max = variant_edge_max(arrays)

    rows, individual, commands, batch_commands, batch_edge, batch_rows = [], [], [], {}, {}, {}
    base = 0  # instance rows so far
    for b in sorted(members_by_batch):
        members = np.asarray(members_by_batch[b], dtype=np.int64)
        order = np.argsort(variant_of[members], kind="stable")
        members = members[order]
        variants = variant_of[members]
        first_cmd = len(commands)
        starts = np.flatnonzero(np.r_[True, variants[1:] != variants[:-1]])
        counts = np.diff(np.r_[starts, len(members)])
        for s, c in zip(starts.tolist(), counts.tolist(), strict=True):
            v = int(variants[s])
            commands.append((int(pfirst[v + 1] - pfirst[v]) * PATCH_SIZE, c,
                             int(pfirst[v]) * PATCH_SIZE, int(vfirst[v]), base + s))
        batch_commands[b] = (first_cmd, len(commands) - first_cmd)
        batch_rows[b] = (base, len(members))
        batch_edge[b] = float((edge_max[variants] * scale_of[members]).max()) if len(
            members) else 0.0
        inst = np.empty((len(members), INSTANCE_FLOATS), dtype=np.float32)
        inst[:, 0], inst[:, 1], inst[:, 2] = pop.x[members], pop.y[members], z[members]
        inst[:, 3], inst[:, 4] = scale_of[members], pop.yaw[members]
        rows.append(inst)
        individual.append(members)
        base += len(members)
    instances = np.concatenate(rows) if rows else np.zeros((0, INSTANCE_FLOATS), np.float32)
    individual = np.concatenate(individual) if individual else np.zeros(0, np.int64)
    row_variant = variant_of[individual].astype(np.int64)
    lo, hi = posed_variant_boxes(arrays, row_variant, instances)
    return SpeciesGeometry(
        sid, np.concatenate(verts) if verts else np.zeros((0, 14), np.float32),
        np.concatenate(patches) if patches else np.zeros((0, 9), np.uint32), pfirst, vfirst,
        instances, individual,
        np.array(commands, dtype=np.uint32).reshape(-1, COMMAND_UINTS), batch_commands,
        batch_edge, batch_rows, row_variant,
        edge_max[row_variant] * instances[:, 3].astype(np.float64), lo, hi)


def posed_variant_boxes(arrays: dict, variant: np.ndarray, rows: np.ndarray):
    """World boxes of each instance row's variant mesh: its local box scaled, turned by the
    row's yaw about +z (the box of the four turned corners) and moved to its position."""
    poff = np.asarray(arrays["point_offsets"], np.int64)
    pts = np.asarray(arrays["points"], np.float64)
    if len(poff) < 2 or not len(pts):
        return np.zeros((len(rows), 3)), np.zeros((len(rows), 3))
    vlo = np.minimum.reduceat(pts, poff[:-1], axis=0)[variant]
    vhi = np.maximum.reduceat(pts, poff[:-1], axis=0)[variant]
    r = rows.astype(np.float64)
    scale, c, s = r[:, 3:4], np.cos(r[:, 4:5]), np.sin(r[:, 4:5])
    xs = np.stack([vlo[:, 0], vhi[:, 0], vlo[:, 0], vhi[:, 0]], 1) * scale
    ys = np.stack([vlo[:, 1], vlo[:, 1], vhi[:, 1], vhi[:, 1]], 1) * scale
    wx, wy = c * xs - s * ys, s * xs + c * ys
    lo = np.stack([wx.min(1), wy.min(1), vlo[:, 2] * scale[:, 0]], 1) + r[:, :3]
    hi = np.stack([wx.max(1), wy.max(1), vhi[:, 2] * scale[:, 0]], 1) + r[:, :3]
    return lo, hi


def variant_edge_max(arrays: dict) -> np.ndarray:
    """Longest edge of each variant's base mesh (mesh units, i.e. metres at scale 1)."""
    poff = np.asarray(arrays["point_offsets"], np.int64)
    toff = np.asarray(arrays["triangle_offsets"], np.int64)
    variant = np.repeat(np.arange(len(toff) - 1), np.diff(toff))
    p = np.asarray(arrays["points"], np.float64)
    tri = np.asarray(arrays["triangles"], np.int64) + poff[variant][:, None]
    longest = np.zeros(len(tri))
    for a, b in ((0, 1), (1, 2), (2, 0)):
        longest = np.maximum(longest, np.linalg.norm(p[tri[:, a]] - p[tri[:, b]], axis=1))
    out = np.zeros(len(toff) - 1)
    np.maximum.at(out, variant, longest)
    return out


class SpeciesBuffers:
    """One species' geometry on the GPU and its vertex array for a program."""

    def __init__(self, ctx, geom: SpeciesGeometry, program, plain_program,
                 tints: np.ndarray | None = None):
        """``tints``: (n, 3) each row's colour multiplier (ReefData.tints; default 1)."""
        self.geom = geom
        self.vbo = ctx.buffer(geom.vertices.tobytes() or bytes(56))
        # Indices are local to a variant (the commands' base vertex adds its first vertex),
        # so 16 bits hold them unless one variant has 65,535 vertices or more.
        small = not len(geom.patches) or int(geom.patches.max()) < 0xFFFF
        self.index_bytes = 2 if small else 4
        patches = geom.patches.astype(np.uint16 if small else np.uint32)
        self.ibo = ctx.buffer(patches.tobytes() or bytes(9 * self.index_bytes))
        # The patches' first three indices are the triangle: the plain path's index buffer.
        self.tri_ibo = ctx.buffer(np.ascontiguousarray(patches[:, :3]).tobytes()
                                  or bytes(3 * self.index_bytes))
        self.inst = ctx.buffer(geom.instances.tobytes() or bytes(20))
        self.indirect = ctx.buffer(reserve=max(len(geom.commands), 1) * COMMAND_UINTS * 4,
                                   dynamic=True)
        # The rows a frame draws, regrouped per frame (tessellated or plain, per fade), and
        # their commands; every individual is drawn at most once a frame, so n rows suffice.
        n = max(len(geom.instances), 1)
        self.frame_rows = ctx.buffer(reserve=n * INSTANCE_FLOATS * 4, dynamic=True)
        self.frame_commands = ctx.buffer(reserve=n * COMMAND_UINTS * 4, dynamic=True)
        # The dynamics' sway per row (bend xyz at height w over the base; w = 0: still),
        # beside the rows rather than in them: the geometry cache keeps the rows as built.
        self.row_sway: np.ndarray | None = None
        self.sway = ctx.buffer(np.zeros((n, 4), np.float32).tobytes(), dynamic=True)
        self.frame_sway = ctx.buffer(reserve=n * 16, dynamic=True)
        # Each frame row's population index, for the ID pass (reefcli/render/ids.py).
        self.frame_individual = ctx.buffer(reserve=n * 4, dynamic=True)
        # Each row's colour multiplier (the individual's own colour), in the batch order and
        # per frame.
        self.row_tint = (np.ones((len(geom.instances), 3), np.float32) if tints is None
                         else np.ascontiguousarray(tints, np.float32))
        self.tint = ctx.buffer(self.row_tint.tobytes() or bytes(12))
        self.frame_tint = ctx.buffer(reserve=n * 12, dynamic=True)
        self.cursor = 0  # rows written this frame
        self.ctx = ctx
        self._vaos = {}
        self.vao = self.vertex_array(program, plain=False)
        self.vao_plain = self.vertex_array(plain_program, plain=True)

    def vertex_array(self, program, plain: bool, per_frame: bool = False):
        """This species' vertex array for ``program`` (patches, or with ``plain`` triangles;
        ``per_frame``: instances from the frame's rows instead of the static batch order)."""
        key = (program.glo, plain, per_frame)
        if key not in self._vaos:
            attrs = ("3f 3f 4f 2f 2f", "in_pos", "in_normal", "in_tangent", "in_uv",
                     "in_dom_uv")
            inst = self.frame_rows if per_frame else self.inst
            sway = self.frame_sway if per_frame else self.sway
            content = [(self.vbo, *attrs), (inst, "4f 1f/i", "in_inst", "in_yaw"),
                       (sway, "4f/i", "in_sway")]
            ids = per_frame and program.get("in_individual", None) is not None
            depth_only = program.get("in_tint", None) is None and program.get(
                "in_uv", None) is None  # the shadow map's: positions alone
            if ids:  # the ID pass's programs, which read no surface attributes
                content.append((self.frame_individual, "1f/i", "in_individual"))
            if program.get("in_tint", None) is not None:
                content.append((self.frame_tint if per_frame else self.tint, "3f/i",
                                "in_tint"))
            self._vaos[key] = self.ctx.vertex_array(
                program, content, index_buffer=self.tri_ibo if plain else self.ibo,
                index_element_size=self.index_bytes, skip_errors=ids or depth_only)
        return self._vaos[key]

    def rows_of(self, batches: np.ndarray) -> np.ndarray:
        """Instance rows of the given batches (global indices) that are this species'."""
        parts = [np.arange(f, f + c) for b in batches.tolist()
                 if (fc := self.geom.batch_rows.get(b)) for f, c in [fc]]
        return np.concatenate(parts) if parts else np.zeros(0, np.int64)

    def begin_frame(self) -> None:
        self.cursor = 0

    def draw_rows(self, rows: np.ndarray, program, mode, plain: bool) -> tuple[int, int]:
        """Draw the given instance rows (any order) with one multi-draw: rows grouped by
        variant into the frame's row buffer, one command per variant."""
        if not len(rows):
            return 0, 0
        g = self.geom
        rows = rows[np.argsort(g.row_variant[rows], kind="stable")]
        variants = g.row_variant[rows]
        first = self.cursor
        self.frame_rows.write(np.ascontiguousarray(g.instances[rows]).tobytes(),
                              offset=first * INSTANCE_FLOATS * 4)
        sway = (self.row_sway[rows] if self.row_sway is not None
                else np.zeros((len(rows), 4), np.float32))
        self.frame_sway.write(np.ascontiguousarray(sway).tobytes(), offset=first * 16)
        self.frame_individual.write(g.individual[rows].astype(np.float32).tobytes(),
                                    offset=first * 4)
        self.frame_tint.write(np.ascontiguousarray(self.row_tint[rows]).tobytes(),
                              offset=first * 12)
        self.cursor += len(rows)
        starts = np.flatnonzero(np.r_[True, variants[1:] != variants[:-1]])
        counts = np.diff(np.r_[starts, len(rows)])
        v = variants[starts]
        ntri = g.variant_first_patch[v + 1] - g.variant_first_patch[v]
        per = 3 if plain else PATCH_SIZE
        cmds = np.stack([ntri * per, counts, g.variant_first_patch[v] * per,
                         g.variant_first_vertex[v], first + starts], axis=1).astype(np.uint32)
        self.frame_commands.write(cmds.tobytes())
        self.vertex_array(program, plain, per_frame=True).render_indirect(
            self.frame_commands, mode=mode, count=len(cmds))
        return int(counts.sum()), int((ntri * counts).sum())

    def set_motion(self, geom: SpeciesGeometry, row_sway: np.ndarray | None) -> None:
        """The rows moved by the dynamics (``geom``: this species' geometry with the moved
        instance rows and their boxes; the fish) and the sway of each row (None: still)."""
        self.geom = geom
        self.inst.write(geom.instances.tobytes() or bytes(20))
        self.row_sway = None if row_sway is None else np.ascontiguousarray(row_sway,
                                                                           np.float32)
        n = max(len(geom.instances), 1)
        self.sway.write(self.row_sway.tobytes() if self.row_sway is not None
                        else bytes(n * 16))

    @property
    def nbytes(self) -> int:
        return (self.vbo.size + self.ibo.size + self.tri_ibo.size + self.inst.size
                + self.indirect.size + self.sway.size)

    def commands_for(self, batches: np.ndarray) -> np.ndarray:
        parts = [self.geom.commands[f:f + c] for b in batches.tolist()
                 if (fc := self.geom.batch_commands.get(b)) for f, c in [fc]]
        if not parts:
            return np.zeros((0, COMMAND_UINTS), np.uint32)
        return np.concatenate(parts)

    def draw(self, batches: np.ndarray, mode, plain: bool = False,
             vao=None) -> tuple[int, int]:
        """Draw the given batches' instances as patches, or with ``plain`` as triangles
        (``vao``: another program's vertex array of the same kind); returns (instances,
        base triangles) issued."""
        cmds = self.commands_for(batches)
        if not len(cmds):
            return 0, 0
        if plain:  # the same ranges in the 3-index triangle buffer
            cmds = cmds.copy()
            cmds[:, 0] = cmds[:, 0] // PATCH_SIZE * 3
            cmds[:, 2] = cmds[:, 2] // PATCH_SIZE * 3
        self.indirect.write(np.ascontiguousarray(cmds).tobytes())
        vao = vao or (self.vao_plain if plain else self.vao)
        vao.render_indirect(self.indirect, mode=mode, count=len(cmds))
        per = 3 if plain else PATCH_SIZE
        return int(cmds[:, 1].sum()), int((cmds[:, 0].astype(np.int64) // per
                                           * cmds[:, 1]).sum())

    def release(self) -> None:
        for obj in (*self._vaos.values(), self.vbo, self.ibo, self.tri_ibo, self.inst,
                    self.indirect, self.frame_rows, self.frame_commands, self.sway,
                    self.frame_sway, self.frame_individual, self.tint, self.frame_tint):
            obj.release()


def rows_to_draw(geom: SpeciesGeometry, rows: np.ndarray, planes: np.ndarray, eye,
                 pixels_per_m: float, reach: float, min_pixels: float):
    """Per instance row, (in the frustum, big enough): batches are culled as units, so a
    visible batch often has most of its individuals off screen; and an individual whose
    projected bounding diameter is below ``min_pixels`` can change the image by at most about
    one pixel. ``reach`` (metres at scale 1): how far the drawn surface may leave the posed
    base mesh's box (displacement); a quarter of the longest edge more covers the PN-AEN
    bulge, so neither test drops anything that would reach the screen."""
    scale = geom.instances[rows, 3].astype(np.float64)
    margin = reach * scale + 0.25 * geom.row_edge[rows]
    lo, hi = geom.row_lo[rows], geom.row_hi[rows]
    inside = boxes_in_frustum(lo, hi, planes, margin)
    diameter = np.linalg.norm(hi - lo, axis=1) + 2.0 * margin
    px = diameter * pixels_per_m / np.maximum(box_distance(lo, hi, eye), 1e-3)
    return inside, px >= min_pixels


def box_distance(bbox_min: np.ndarray, bbox_max: np.ndarray, eye) -> np.ndarray:
    """Distance from ``eye`` to the nearest point of each box (0 inside)."""
    eye = np.asarray(eye, np.float64)
    gap = np.maximum(np.maximum(bbox_min - eye, eye - bbox_max), 0.0)
    return np.linalg.norm(gap, axis=1)


def boxes_in_frustum(bbox_min: np.ndarray, bbox_max: np.ndarray, planes: np.ndarray,
                     margin: np.ndarray | float = 0.0) -> np.ndarray:
    """Axis-aligned boxes (n, 3) against (6, 4) planes: False when a box lies wholly outside
    one plane (the positive-vertex test; conservative near the frustum's edges)."""
    lo = np.asarray(bbox_min, np.float64) - np.asarray(margin, np.float64).reshape(-1, 1)
    hi = np.asarray(bbox_max, np.float64) + np.asarray(margin, np.float64).reshape(-1, 1)
    inside = np.ones(len(lo), dtype=bool)
    for a, b, c, d in np.asarray(planes, np.float64):
        px = np.where(a >= 0, hi[:, 0], lo[:, 0])
        py = np.where(b >= 0, hi[:, 1], lo[:, 1])
        pz = np.where(c >= 0, hi[:, 2], lo[:, 2])
        inside &= a * px + b * py + c * pz + d >= 0
    return inside
