"""What is under the mouse: the frame's depth at the clicked pixel turned back into a point of
the reef, the individual whose posed base-mesh box holds that point (the smallest, where
boxes overlap), and the environment maps at that spot.

    picker = Picker(reef, renderer.base_pass.species, environment_exr)
    hit = picker.pick(camera, depth, (x, y), window_size, shown)   # as the HUD and stats show
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from reefcli.render.camera import Camera

BOX_MARGIN_M = 0.02  # beyond the displaced surface's reach, for the rounding of the depth
TIP_REACH = 0.35  # how far past its box (a share of the box's size) a hit may be a tip


class Picker:
    def __init__(self, reef, species_draws, environment: Path | None):
        self.reef = reef
        lo, hi, who, sp = [], [], [], []
        for draw in species_draws:
            g = draw.geom
            reach = float(draw.height_max) * g.instances[:, 3:4].astype(np.float64) \
                + BOX_MARGIN_M
            lo.append(g.row_lo - reach)
            hi.append(g.row_hi + reach)
            who.append(g.individual)
            sp.append(np.full(len(g.individual), reef.species.index(draw.sid)))
        self.lo = np.concatenate(lo) if lo else np.zeros((0, 3))
        self.hi = np.concatenate(hi) if hi else np.zeros((0, 3))
        self.individual = np.concatenate(who) if who else np.zeros(0, np.int64)
        self.decoded_species = np.concatenate(sp) if sp else np.zeros(0, np.int64)
        self.environment_path = environment
        self._environment = None

    @staticmethod
    def world_point(camera: Camera, depth: np.ndarray, xy: tuple[float, float],
                    window: tuple[int, int]):
        """The reef point drawn at pixel ``xy`` (top-left origin) of a ``window``-sized
        window showing a frame whose depth image is ``depth`` ((H, W) window depth, row 0 at
        the top; the frame may be smaller than the window), or None where the pixel shows
        open water."""
        h, w = depth.shape
        col = int(np.clip(np.floor(xy[0] * w / window[0]), 0, w - 1))
        row = int(np.clip(np.floor(xy[1] * h / window[1]), 0, h - 1))
        d = float(depth[row, col])
        if d >= 1.0:
            return None
        ndc = np.array([2.0 * (col + 0.5) / w - 1.0, 1.0 - 2.0 * (row + 0.5) / h,
                        2.0 * d - 1.0, 1.0])
        p = np.linalg.inv(camera.view_projection().astype(np.float64)) @ ndc
        return p[:3] / p[3]

    def pick(self, camera: Camera, depth: np.ndarray, xy: tuple[float, float],
             window: tuple[int, int], shown: np.ndarray | None = None, ids=None) -> dict:
        """``shown`` (bool per reef.species): only those species can be hit (the filter).
        ``ids``: the frame's ID pass (reefcli.render.ids.IdImage, drawn with the same
        filter), which names the individual at the pixel exactly; without it the
        individual is found by its posed box around the point."""
        point = self.world_point(camera, depth, xy, window)
        out = {"pixel": [float(xy[0]), float(xy[1])]}
        if point is None:
            return {**out, "hit": "water"}
        if ids is None:
            return self.pick_point(point, shown, out)
        row, col = ids_pixel(ids, xy, window)
        who = int(ids.individual[row, col])
        out["position"] = [round(float(v), 4) for v in point]
        out["environment"] = self.environment_at(point[0], point[1])
        return self.describe(who, out) if who >= 0 else {**out, "hit": "seabed"}

    def pick_point(self, point: np.ndarray, shown: np.ndarray | None, out: dict) -> dict:
        """What lies at ``point`` (the reef's frame): an individual, or the seabed."""
        out["position"] = [round(float(v), 4) for v in point]
        inside = np.all((self.lo <= point) & (point <= self.hi), axis=1)
        if shown is not None:
            allowed = np.asarray(shown, bool)[self.decoded_species]
        else:
            allowed = np.ones(len(self.individual), bool)
        rows = np.flatnonzero(inside & allowed)
        if not len(rows):
            # Tips (tentacles, polyps) reach past the base mesh's box: the boxes grown by a
            # share of their size, the nearest centre (over the box's size) wins.
            grow = TIP_REACH * (self.hi - self.lo).max(axis=1, keepdims=True)
            near = np.flatnonzero(np.all((self.lo - grow <= point) & (point <= self.hi + grow),
                                         axis=1) & allowed)
            if len(near):
                centre = (self.lo[near] + self.hi[near]) / 2
                spread = (self.hi[near] - self.lo[near]).max(axis=1) + 1e-6
                rows = near[[int(np.argmin(np.linalg.norm(centre - point, axis=1)
                                           / spread))]]
        out["environment"] = self.environment_at(point[0], point[1])
        if not len(rows):
            return {**out, "hit": "seabed"}
        volume = np.prod(self.hi[rows] - self.lo[rows], axis=1)
        return self.describe(int(self.individual[rows[int(np.argmin(volume))]]), out)

    def describe(self, i: int, out: dict) -> dict:
        """The hit on individual ``i`` (a population index), added to ``out``."""
        pop, reef = self.reef.pop, self.reef
        sid = reef.species_ids[int(pop.species[i])]
        look = reef.looks.get(sid)
        growth = out["environment"].pop("growth", {})
        out["environment"]["growth_factor"] = growth.get(sid)
        return {**out, "hit": "individual", "id": int(pop.id[i]), "index": i,
                "species": sid, "name": look.name if look else sid,
                "radius_m": round(float(pop.radius[i]), 4), "age": int(pop.age[i]),
                "vigor": round(float(pop.vigor[i]), 4)}

    def environment_at(self, x: float, y: float) -> dict:
        """The simulate stage's maps at (x, y): depth (m), light, shear stress (Pa), and the
        growth factor of every species (``growth``)."""
        maps = self.environment()
        if not maps:
            return {}
        size = self.reef.pixel_size
        any_map = next(iter(maps.values()))
        rows, cols = any_map.shape
        r = int(np.clip(np.floor(y / size), 0, rows - 1))
        c = int(np.clip(np.floor(x / size), 0, cols - 1))

        def value(name):
            v = float(maps[name][r, c]) if name in maps else float("nan")
            return round(v, 4) if np.isfinite(v) else None

        return {"depth_m": value("depth"), "light": value("light"),
                "shear_stress_pa": value("shear_stress"),
                "growth": {k.split(".", 1)[1]: value(k) for k in maps
                           if k.startswith("growth.")}}

    def environment(self) -> dict:
        if self._environment is None:
            self._environment = {}
            path = self.environment_path
            if path is not None and Path(path).is_file():
                from reefcli.formats.environment import read_environment

                self._environment = read_environment(path)
        return self._environment


def ids_pixel(ids, xy: tuple[float, float], window: tuple[int, int]) -> tuple[int, int]:
    """(row, col) of the ID pass's pixel under window pixel ``xy``."""
    h, w = ids.individual.shape
    col = int(np.clip(np.floor(xy[0] * w / window[0]), 0, w - 1))
    row = int(np.clip(np.floor(xy[1] * h / window[1]), 0, h - 1))
    return row, col


class TiledPicker:
    """Picks in a frame of a tiled workspace (reefcli/render/tiled_view.py): the point under
    the pixel, the tile that holds it, and that tile's own Picker in the tile's frame. The
    position comes back in the reef's frame, with the tile named."""

    def __init__(self, view):
        self.view = view
        self._pickers: dict[str, tuple[object, Picker]] = {}  # tile -> (renderer, picker)

    def pick(self, camera: Camera, depth: np.ndarray, xy: tuple[float, float],
             window: tuple[int, int], shown: np.ndarray | None = None, ids=None) -> dict:
        """``shown``: a bool per species of the reef (the tile index's order). ``ids``: the
        frame's tiled ID pass (reefcli/render/tiled_ids.py), which names the tile and the
        individual at the pixel exactly; without it the tile is the one under the point
        and the individual is found by its posed box."""
        point = Picker.world_point(camera, depth, xy, window)
        out = {"pixel": [float(xy[0]), float(xy[1])]}
        if point is None:
            return {**out, "hit": "water"}
        who = -1
        tile = self.view.index.at(float(point[0]), float(point[1]))
        if ids is not None:
            row, col = ids_pixel(ids, xy, window)
            who = int(ids.individual[row, col])
            if who >= 0:
                tile = self.view.index.named(ids.tiles[int(ids.tile[row, col])])
        renderer, picker = self._picker(tile)
        if ids is None:
            mask = None if shown is None else self.view.species_mask(renderer, shown)
            hit = picker.pick_point(tile.local(point), mask, out)
        else:
            out["environment"] = picker.environment_at(*tile.local(point)[:2])
            hit = picker.describe(who, out) if who >= 0 else {**out, "hit": "seabed"}
        hit["position"] = [round(float(v), 4) for v in point]
        return {**hit, "tile": tile.name}

    def _picker(self, tile) -> tuple[object, Picker]:
        """The tile's renderer as loaded now, and a Picker over it."""
        renderer = self.view.renderer(tile)
        known = self._pickers.get(tile.name)
        if known is None or known[0] is not renderer:
            known = self._pickers[tile.name] = (
                renderer, Picker(renderer.reef, renderer.base_pass.species,
                                 tile.folder / "environment.exr"))
        return known
