"""What a candidate view would show, estimated from the population alone (before any mesh
exists): a top-down map of the reef at CELL_M (each cell: the individual seen from above,
a colony over the substrate patch it overgrows, the larger of two colonies) and rays from the
camera through a coarse grid of the frame, marched until they meet the bed or a colony's
dome (a half ellipsoid over its disc, DOME of its radius high; substrate lies flat). Fish,
in the water column, are not counted.

The paper's seabed views are chosen by it (reefcli/render/views.py): the rendered ID pass
(reefcli/render/ids.py) measures the same figures once there are meshes, and ranks views the
same way (tests/test_views.py).

    est = ViewEstimate.of_reef(reef)
    est.figures(view)  # {"cover": 0.61, "species": 14, "largest_share": 0.38, "score": ...}
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

GRID = (64, 36)  # rays across and down the frame (16:9)
STEP_M = 0.1  # ray march step
REACH_M = 60.0  # the farthest ground a view is judged by: beyond it, fog and tiny pixels
CELL_M = 0.1  # the top-down map's cell
MAX_CELLS = 64_000_000  # a larger map is made coarser
DOME = 0.6  # a colony's height over its radius, before its mesh exists
# A colony's mesh covers less than its disc (branches, lobes, a rim that curls in): the
# share of the disc's radius it fills seen from a low view, from the ID passes of the
# bundled reefs' seabed views.
FOOTPRINT = 0.8


@njit(cache=True)
def _paint(x, y, radius, order, cell, nx, ny):
    """Index of the disc seen from above per cell: discs painted in ``order``, each over the
    cells whose centre it covers."""
    out = np.full((nx, ny), -1, np.int32)
    for i in order:
        r = radius[i]
        lo_x, hi_x = max(0, int((x[i] - r) / cell)), min(nx - 1, int((x[i] + r) / cell))
        lo_y, hi_y = max(0, int((y[i] - r) / cell)), min(ny - 1, int((y[i] + r) / cell))
        for a in range(lo_x, hi_x + 1):
            dx = (a + 0.5) * cell - x[i]
            for b in range(lo_y, hi_y + 1):
                dy = (b + 0.5) * cell - y[i]
                if dx * dx + dy * dy < r * r:
                    out[a, b] = i
    return out


@njit(cache=True)
def _march(eye, rays, top, bed, x, y, radius, height, cell, step, reach):
    """Per ray: the disc it meets first (its dome, or its footprint on the bed), -1 for bare
    bed, -2 for none (open water, off the map)."""
    nx, ny = top.shape
    out = np.full(len(rays), -2, np.int64)
    n = int(reach / step)
    for k in range(len(rays)):
        for s in range(1, n + 1):
            px = eye[0] + rays[k, 0] * s * step
            py = eye[1] + rays[k, 1] * s * step
            pz = eye[2] + rays[k, 2] * s * step
            a, b = int(px / cell), int(py / cell)
            if px < 0 or py < 0 or a >= nx or b >= ny:
                break
            over = pz - bed[a, b]
            i = top[a, b]
            if over <= 0.0:
                out[k] = i
                break
            if i >= 0:
                d2 = ((px - x[i]) ** 2 + (py - y[i]) ** 2) / (radius[i] * radius[i])
                if d2 < 1.0 and over < height[i] * math.sqrt(1.0 - d2):
                    out[k] = i
                    break
    return out


@dataclass
class ViewEstimate:
    x: np.ndarray  # (n,) the individuals' discs: centre, radius, dome height
    y: np.ndarray
    radius: np.ndarray
    height: np.ndarray
    species: np.ndarray  # (n,) species index; -1 for one not counted (fish)
    top: np.ndarray  # (nx, ny) int32: the disc seen from above per cell, -1 bare
    bed: np.ndarray  # (nx, ny) float32: the seabed's z per cell
    cell: float

    @classmethod
    def of_reef(cls, reef) -> ViewEstimate:
        from reefcli.terrain.depth import seabed_depth, seabed_z

        pop = reef.pop
        layers = np.array(reef.layers(), dtype=object)[pop.species]
        substrate = layers == "substrate"
        radius = np.asarray(pop.radius, np.float64) * np.where(substrate, 1.0, FOOTPRINT)
        x, y = np.asarray(pop.x, np.float64), np.asarray(pop.y, np.float64)
        rows, cols = reef.depth.shape
        w, h = cols * reef.pixel_size, rows * reef.pixel_size
        cell = max(CELL_M, math.sqrt(w * h / MAX_CELLS))
        nx, ny = max(1, math.ceil(w / cell)), max(1, math.ceil(h / cell))
        # painted lowest first: patches under colonies, small colonies under large ones
        shown = np.flatnonzero(layers != "mobile")
        rank = radius[shown] + np.where(substrate[shown], 0.0, 1e3)
        order = shown[np.argsort(rank, kind="stable")].astype(np.int64)
        top = _paint(x, y, radius, order, cell, nx, ny)
        cx = (np.arange(nx) + 0.5) * cell
        cy = (np.arange(ny) + 0.5) * cell
        gx, gy = np.meshgrid(cx, cy, indexing="ij")
        bed = seabed_z(seabed_depth(reef.depth), reef.pixel_size, gx.ravel(),
                       gy.ravel()).reshape(nx, ny).astype(np.float32)
        height = np.where(substrate, 0.0, DOME * radius)
        species = np.where(layers == "mobile", -1, np.asarray(pop.species, np.int64))
        return cls(x, y, radius, height, species, top, bed, cell)

    def rays(self, view: dict) -> np.ndarray:
        """Unit directions through the centres of a GRID over the view's frame."""
        from reefcli.render.views import camera_from_view

        cam = camera_from_view(view, 16, 9)
        basis = cam.view().astype(np.float64)  # rows: right, up, back
        s, u, f = basis[0, :3], basis[1, :3], -basis[2, :3]
        t = math.tan(math.radians(cam.fov) / 2.0)
        gx = ((np.arange(GRID[0]) + 0.5) / GRID[0] * 2.0 - 1.0) * t * cam.aspect
        gy = (1.0 - (np.arange(GRID[1]) + 0.5) / GRID[1] * 2.0) * t
        px, py = np.meshgrid(gx, gy)
        rays = f[None] + px.reshape(-1, 1) * s[None] + py.reshape(-1, 1) * u[None]
        return rays / np.linalg.norm(rays, axis=1, keepdims=True)

    def seen(self, view: dict) -> np.ndarray:
        """Per ray of the grid: the individual it meets, -1 bare bed, -2 nothing."""
        return _march(np.asarray(view["position"], np.float64), self.rays(view), self.top,
                      self.bed, self.x, self.y, self.radius, self.height, self.cell,
                      STEP_M, REACH_M)

    def figures(self, view: dict) -> dict:
        """The view's estimated cover (of the rays that meet the bed), species seen, the
        largest species' share of the covered rays, and its score: the effective number of
        species of the covered rays (exp of their Shannon entropy: one dominant species
        scores low) times the cover."""
        seen = self.seen(view)
        ground = int((seen >= -1).sum())
        hit = seen[seen >= 0]
        covered = self.species[hit]
        covered = covered[covered >= 0]
        if not ground or not len(covered):
            return {"cover": 0.0, "species": 0, "largest_share": 0.0, "score": 0.0}
        counts = np.bincount(covered)
        share = counts[counts > 0] / len(covered)
        cover = len(covered) / ground
        effective = float(np.exp(-(share * np.log(share)).sum()))
        return {"cover": cover, "species": int((counts > 0).sum()),
                "largest_share": float(share.max()), "score": effective * cover}
