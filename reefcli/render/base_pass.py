"""BasePass: the reef's base meshes, per species one SpeciesDraw (buffers, skin maps,
material), drawn on the GPU through the tessellated or the plain variant of shaders/base.glsl.

    base = BasePass(ctx, reef)
    drew = base.draw(batches, expand, camera, look, fade)   # counts for the frame's stats
"""

from __future__ import annotations

import numpy as np

from reefcli.gl.programs import load_program, set_uniforms
from reefcli.render.camera import Camera
from reefcli.render.look import Look
from reefcli.render.meshes import box_distance, rows_to_draw
from reefcli.render.scene import ReefData
from reefcli.render.species_draw import SpeciesDraw

BASE_STAGES = ("VERTEX_SHADER", "TESS_CONTROL_SHADER", "TESS_EVALUATION_SHADER",
               "FRAGMENT_SHADER")
PLAIN_STAGES = ("VERTEX_SHADER", "FRAGMENT_SHADER")
BED_UNIT = 11  # the seabed's depth texture, which the substrate's mats follow (base.glsl)


def bind_bed(bed, programs) -> None:
    """The seabed's depth texture (a reefcli.render.terrain.Terrain; None: none) bound for
    ``programs``, which drape the substrate's mats over it (include/drape.glsl)."""
    if bed is None:
        return
    bed.texture.use(BED_UNIT)
    for prog in programs:
        set_uniforms(prog, u_bed=BED_UNIT, u_bed_size=bed.size_m, u_bed_corner=bed.corner_m,
                     u_bed_step=bed.pixel_size)


class BasePass:
    def __init__(self, ctx, reef: ReefData, geometry_cache: dict | None = None,
                 geometry_store=None):
        self.ctx = ctx
        self.reef = reef
        self.bed = None  # the Terrain the substrate drapes over (Renderer sets it)
        b = reef.batches
        self.batch_species = np.asarray(b["species"], np.int64)
        self.bbox_min = np.asarray(b["bbox_min"], np.float64)
        self.bbox_max = np.asarray(b["bbox_max"], np.float64)
        programs = self.programs(False)
        self.programs(False, fade=True)  # compiled with the others, not in the first frame
        self.species: list[SpeciesDraw] = []
        for d, sid in enumerate(reef.species):
            members = reef.species_batches(d)
            if not members:
                continue
            self.species.append(SpeciesDraw(ctx, reef, sid, members, programs,
                                            geometry_cache, geometry_store))
        self.batch_edge = np.zeros(len(self.batch_species))
        for sp in self.species:
            for bi, edge in sp.geom.batch_edge_max.items():
                self.batch_edge[bi] = edge

    def programs(self, wireframe: bool, fade: bool = False, ids: bool = False,
                 depth: bool = False):
        """(tessellated, plain) base programs: with ``fade`` the variants that dither a
        batch out in the impostor band, with ``wireframe`` the shader-drawn wireframe ones
        (include/wireframe.glsl says why not polygon-mode lines; they always can fade),
        with ``ids`` the ID pass's (reefcli/render/ids.py), with ``depth`` the shadow map's
        (depth alone)."""
        if depth:
            defines, extra = {"DEPTH_ONLY": 1}, ()
        elif ids:
            defines, extra = {"ID_PASS": 1}, ()
        elif wireframe:
            defines, extra = {"WIREFRAME": 1, "LOD_FADE": 1}, ("GEOMETRY_SHADER",)
        else:
            defines, extra = ({"LOD_FADE": 1} if fade else {}), ()
        return (load_program(self.ctx, "base", defines, stages=BASE_STAGES + extra),
                load_program(self.ctx, "base", {"BASE_PLAIN": 1, **defines},
                             stages=PLAIN_STAGES + extra))

    def species_of_batch(self, b: int) -> SpeciesDraw | None:
        sid = self.reef.species[int(self.batch_species[b])]
        return next((sp for sp in self.species if sp.sid == sid), None)

    def factor_bound(self, batches: np.ndarray, camera: Camera, look: Look) -> np.ndarray:
        """Per batch, an upper bound of the control shader's factor on any of its edges: the
        batch's longest posed edge at its box's distance (clamped like the shader)."""
        dist = box_distance(self.bbox_min[batches], self.bbox_max[batches], camera.position)
        ppm = camera.projection()[1, 1] * camera.height / 2.0
        px = self.batch_edge[batches] * ppm / np.maximum(dist, 1e-3)
        return np.clip(np.ceil(px / look.quality), 1.0, look.max_factor)

    def draw(self, batches: np.ndarray, expand: bool, camera: Camera,
             look: Look, fade: np.ndarray | None = None, ids: bool = False,
             depth: bool = False) -> dict:
        """Base meshes of the given batch indices (the bound frame block's camera). Each
        individual whose edges may get more than one segment (an upper bound of the control
        shader's factor from its longest posed edge at its box's distance) goes through the
        tessellation shaders, the others as plain triangles: the same surface at factor 1.
        ``fade`` (per batch index): batches in the impostor band drop that share of their
        pixels. Within the drawn batches, individuals wholly outside the frustum are skipped
        and so are those whose projected bounding diameter is below ``look.detail_pixels``
        (meshes.rows_to_draw). ``ids``: the ID pass's programs, each species writing its
        index in ``reef.species_ids`` (no fade: the ID pass draws no impostors); ``depth``:
        depth alone (the shadow map)."""
        import moderngl

        used = self.programs(False, ids=ids, depth=depth) if ids or depth else (
            *self.programs(look.wireframe), *self.programs(look.wireframe, True))
        bind_bed(self.bed, used)
        for prog in used:
            set_uniforms(prog, u_fixed_level=0.0, u_expand=1.0 if expand else 0.0, u_cull=1)
        self.ctx.patch_vertices = 9
        ppm = camera.projection()[1, 1] * camera.height / 2.0
        eye = camera.position
        planes = camera.frustum_planes()
        out = {"instances": 0, "triangles": 0, "tessellated": 0, "plain": 0,
               "instances_tessellated": 0, "frustum_culled": 0, "detail_culled": 0}
        fades = np.zeros(len(self.batch_species)) if fade is None else np.asarray(fade)
        for sp in self.species:
            buffers, g = sp.buffers, sp.geom
            buffers.begin_frame()
            mine = batches[self.batch_species[batches] == self.reef.species.index(sp.sid)]
            if not len(mine):
                continue
            for value in np.unique(fades[mine]).tolist():
                group = mine[fades[mine] == value]
                prog_tess, prog_plain = self.programs(look.wireframe, value > 0.0, ids, depth)
                rows = buffers.rows_of(group)
                inside, big = rows_to_draw(g, rows, planes, eye, ppm,
                                           sp.height_max if expand else 0.0,
                                           look.detail_pixels)
                out["frustum_culled"] += int((~inside).sum())
                out["detail_culled"] += int((inside & ~big).sum())
                rows = rows[inside & big]
                if expand:
                    dist = box_distance(g.row_lo[rows], g.row_hi[rows], eye)
                    px = g.row_edge[rows] * ppm / np.maximum(dist, 1e-3)
                    tess = np.ceil(px / look.quality) > 1.0
                else:
                    tess = np.zeros(len(rows), bool)
                if tess.any():
                    owner = np.searchsorted(_row_starts(sp, group), rows[tess], side="right")
                    out["tessellated"] += len(np.unique(owner))
                out["plain"] += len(group)
                out["instances_tessellated"] += int(tess.sum())
                for prog, chosen, plain in ((prog_tess, rows[tess], False),
                                            (prog_plain, rows[~tess], True)):
                    if not len(chosen):
                        continue
                    sp.uniforms(prog, expand)
                    set_uniforms(prog, u_fade=float(value), u_species_index=float(
                        self.reef.species_ids.index(sp.sid)) if ids else 0.0)
                    i, t = buffers.draw_rows(chosen, prog, moderngl.TRIANGLES if plain
                                             else moderngl.PATCHES, plain)
                    out["instances"] += i
                    out["triangles"] += t
        out["plain"] -= out["tessellated"]
        return out

    def release(self) -> None:
        for sp in self.species:
            sp.release()


def _row_starts(sp: SpeciesDraw, group: np.ndarray) -> np.ndarray:
    starts = np.array([sp.geom.batch_rows[b][0] for b in group.tolist()])
    return np.sort(starts)
