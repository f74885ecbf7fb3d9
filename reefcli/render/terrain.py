"""The seabed on the GPU: the depth map as a float texture and a grid of quad patches over it
(shaders/terrain.glsl tessellates them by distance and shades sand, rubble and rock).

A tile of a tiled workspace draws its own cells with a texture one cell wider on each side
(``corner_cells``, ``patch_rows``, ``patch_cols``): its patches reach its neighbours' first
cell centres, where theirs start, with the same heights and edge factors, so the seabed has no
crack at a tile border and its normals there see across it.
"""

from __future__ import annotations

import itertools

import numpy as np

from reefcli.gl.programs import load_program, set_uniforms
from reefcli.terrain.depth import seabed_depth

PATCH_CELLS = 16  # depth-map cells along a patch side
SHEAR_UNIT = 10


def patch_grid(depth: np.ndarray, pixel_size: float, cells: int = PATCH_CELLS,
               rows: tuple[int, int] | None = None, cols: tuple[int, int] | None = None,
               corner: tuple[float, float] = (0.0, 0.0)):
    """(vertices (4 P, 4) f32: corner x, y and the patch's z range, per patch in the order
    (x0,y0) (x1,y0) (x1,y1) (x0,y1)). Patch edges are on cell centres so the texture's
    bilinear lookup covers the patches, from the centre of cell ``rows[0]`` (``cols[0]``) to
    that of ``rows[1]`` (default: the map's first and last cells); ``corner``: where the
    map's corner lies."""
    n_rows, n_cols = depth.shape
    r_first, r_last = rows if rows is not None else (0, n_rows - 1)
    c_first, c_last = cols if cols is not None else (0, n_cols - 1)
    xs = sorted({*np.arange(c_first, c_last, cells).tolist(), c_last})
    ys = sorted({*np.arange(r_first, r_last, cells).tolist(), r_last})
    z = -depth
    out = []
    for r0, r1 in itertools.pairwise(ys):
        for c0, c1 in itertools.pairwise(xs):
            block = z[r0:r1 + 1, c0:c1 + 1]
            lo, hi = float(block.min()), float(block.max())
            x0, x1 = (c0 + 0.5) * pixel_size + corner[0], (c1 + 0.5) * pixel_size + corner[0]
            y0, y1 = (r0 + 0.5) * pixel_size + corner[1], (r1 + 0.5) * pixel_size + corner[1]
            for x, y in ((x0, y0), (x1, y0), (x1, y1), (x0, y1)):
                out.append((x, y, lo, hi))
    return np.array(out, dtype=np.float32).reshape(-1, 4)


class Terrain:
    def __init__(self, ctx, depth: np.ndarray, pixel_size: float, quality: float = 8.0,
                 corner_cells: tuple[int, int] = (0, 0),
                 patch_rows: tuple[int, int] | None = None,
                 patch_cols: tuple[int, int] | None = None, shear: np.ndarray | None = None,
                 wave_dir: tuple[float, float] = (0.0, -1.0)):
        """``corner_cells``: how many cells (columns, rows) of ``depth`` lie before the
        frame's origin (a tile's margin); ``patch_rows``/``patch_cols``: the first and last
        cells of ``depth`` the patches span (default: all). ``shear``: the bed shear stress
        (Pa) on the same cells, which ripples the sand across ``wave_dir`` (the way the
        waves travel) and leaves rubble where it is high."""
        import moderngl

        self.ctx = ctx
        self.depth = seabed_depth(depth)
        self.pixel_size = float(pixel_size)
        rows, cols = self.depth.shape
        self.size_m = (cols * self.pixel_size, rows * self.pixel_size)
        self.corner_m = (-corner_cells[0] * self.pixel_size, -corner_cells[1] * self.pixel_size)
        self.texture = ctx.texture((cols, rows), 1, self.depth.tobytes(), dtype="f4")
        self.texture.filter = (moderngl.LINEAR, moderngl.LINEAR)
        self.texture.repeat_x = self.texture.repeat_y = False
        self.shear = None
        if shear is not None and np.shape(shear) == self.depth.shape:
            tau = np.nan_to_num(np.asarray(shear, np.float32), nan=0.0)
            self.shear = ctx.texture((cols, rows), 1, np.ascontiguousarray(tau).tobytes(),
                                     dtype="f4")
            self.shear.filter = (moderngl.LINEAR, moderngl.LINEAR)
            self.shear.repeat_x = self.shear.repeat_y = False
        self.wave_dir = tuple(float(v) for v in wave_dir)
        grid = patch_grid(self.depth, self.pixel_size, rows=patch_rows, cols=patch_cols,
                          corner=self.corner_m)
        self.n_patches = len(grid) // 4
        self.vbo = ctx.buffer(grid.tobytes())
        self.quality = float(quality)
        self._arrays = {}  # wireframe? -> vertex array of the patches for that program

    def _program(self, wireframe: bool, ids: bool = False):
        stages = ("VERTEX_SHADER", "TESS_CONTROL_SHADER", "TESS_EVALUATION_SHADER",
                  "FRAGMENT_SHADER") + (("GEOMETRY_SHADER",) if wireframe and not ids else ())
        defines = {"ID_PASS": 1} if ids else ({"WIREFRAME": 1} if wireframe else None)
        prog = load_program(self.ctx, "terrain", defines, stages=stages)
        key = "ids" if ids else wireframe
        if key not in self._arrays:
            self._arrays[key] = self.ctx.vertex_array(
                prog, [(self.vbo, "2f 2f", "in_xy", "in_zrange")])
        return prog, self._arrays[key]

    @property
    def nbytes(self) -> int:
        return self.vbo.size + self.depth.nbytes

    def draw(self, wireframe: bool = False, quality_scale: float = 1.0,
             ids: bool = False, contact=None, contact_on: bool = True) -> None:
        """``quality_scale``: edges that many times longer on screen (coarser) than the
        terrain's own quality; ``ids``: the ID pass's variant (reefcli/render/ids.py);
        ``contact``: the colonies' contact occlusion (reefcli/render/contact.py) the bed
        darkens by, with ``contact_on``."""
        import moderngl

        if not self.n_patches:
            return
        prog, vao = self._program(wireframe, ids)
        if self.shear is not None:
            self.shear.use(SHEAR_UNIT)
        set_uniforms(prog, u_shear=SHEAR_UNIT, u_has_shear=int(self.shear is not None),
                     u_wave_dir=self.wave_dir)
        if contact is not None:
            contact.use(prog, contact_on)
        else:
            set_uniforms(prog, u_contact_strength=0.0)
        self.texture.use(1)
        set_uniforms(prog, u_depth=1, u_map_size=self.size_m, u_map_corner=self.corner_m,
                     u_texel=(1.0 / self.depth.shape[1], 1.0 / self.depth.shape[0]),
                     u_quality=self.quality * quality_scale,
                     u_max_level=float(min(64, 2 * PATCH_CELLS)))
        self.ctx.patch_vertices = 4
        vao.render(mode=moderngl.PATCHES)

    def release(self) -> None:
        for vao in self._arrays.values():
            vao.release()
        self.vbo.release()
        self.texture.release()
        if self.shear is not None:
            self.shear.release()
