"""Fish as agents (paper section 6: the flow sources of the soft parts). Each fish steers by a
sum of urges, clamped to its acceleration and its speed range:

- wander: a heading that drifts by deterministic noise (a hash of the seed, the fish and the
  step: the same for any thread count or frame order);
- keep off the seabed (a clearance over it) and under the surface;
- keep out of the corals' volumes (vertical cylinders: an individual's radius and height);
- keep apart from the other fish (separation), and, where its species schools (boids), swim
  with its neighbours (alignment) and towards them (cohesion);
- a hosted fish (a clown fish) keeps to its host anemone: pulled back once it strays beyond
  its home radius, free to dip into the tentacles (its host is no obstacle to it).

Fixed steps of ``dt``: the state at a time is a pure function of that time and the seed
(``School.run_to``), as the soft parts' (solver.py).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit, prange

DT = 1.0 / 60.0


@dataclass
class FishParams:
    speed: tuple[float, float] = (0.05, 0.35)  # m/s, slowest and fastest
    accel: float = 1.0  # m/s^2, the largest change of velocity
    wander: float = 1.5  # rad/s^0.5, how fast the heading drifts
    clearance: float = 0.15  # m over the seabed and from corals
    separation: float = 0.1  # m: closer fish push apart
    perception: float = 0.6  # m: the neighbours a schooling fish follows
    school: bool = False
    home_radius: float = 0.5  # m around the host (hosted fish)


@njit(cache=True)
def _noise(seed, i, step, channel):
    """A uniform number in [-1, 1) from a splitmix64 hash of its arguments."""
    z = (seed * 0x9E3779B97F4A7C15 + i * 0xBF58476D1CE4E5B9 + step * 0x94D049BB133111EB
         + channel * 0x2545F4914F6CDD1D) & 0xFFFFFFFFFFFFFFFF
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & 0xFFFFFFFFFFFFFFFF
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & 0xFFFFFFFFFFFFFFFF
    z = z ^ (z >> 31)
    return (z >> 11) * (2.0 / 9007199254740992.0) - 1.0


@njit(cache=True)
def _bed(depth, pixel, x, y):
    rows, cols = depth.shape
    c = min(max(int(x / pixel), 0), cols - 1)
    r = min(max(int(y / pixel), 0), rows - 1)
    return -depth[r, c]


@njit(cache=True)
def fish_cells(pos, cell, ny):
    """The fish sorted by the xy cell of ``cell`` metres they are in: (sorted cell keys,
    fish in that order; each cell's fish in index order), for the neighbour search. A
    sort, not a table of every cell: the reef has millions of fish-sized cells."""
    n = pos.shape[0]
    key = np.empty(n, np.int64)
    for i in range(n):
        key[i] = int(np.floor(pos[i, 0] / cell)) * ny + int(np.floor(pos[i, 1] / cell))
    order = np.argsort(key, kind="mergesort")
    return key[order], order


@njit(cache=True)
def _first_at_least(keys, k):
    lo, hi = 0, keys.shape[0]
    while lo < hi:
        mid = (lo + hi) // 2
        if keys[mid] < k:
            lo = mid + 1
        else:
            hi = mid
    return lo


@njit(parallel=True, cache=True, nogil=True)
def fish_step(pos, vel, heading, out_pos, out_vel, out_heading, seed, step, dt, depth, pixel,
              coral, cell_start, cell_items, grid_cell, grid_shape, group, host, home,
              speed_lo, speed_hi, accel, wander, clearance, separation, perception, school,
              home_radius, fish_keys, fish_order, fish_cell, fish_ny):
    """One step of every fish from (pos, vel, heading) into out_*. ``coral`` (K, 4): x, y,
    radius, top z, bucketed in a grid of ``grid_cell`` metres (CSR ``cell_start`` /
    ``cell_items``); ``host[i]``: the coral index of fish i's host (-1: none), ``home`` its
    centre. The fish themselves are bucketed in cells of ``fish_cell`` metres (fish_cells;
    at least their separation and perception), so each sees only the 3 x 3 cells round it."""
    n = pos.shape[0]
    for i in prange(n):
        h = heading[i] + wander[i] * np.sqrt(dt) * _noise(seed, i, step, 0)
        want = np.array([np.cos(h), np.sin(h), 0.2 * _noise(seed, i, step // 30, 1)])
        want *= 0.5 * (speed_lo[i] + speed_hi[i])
        steer = want - vel[i]
        # Other fish: separation for all, alignment and cohesion for schooling ones.
        centre = np.zeros(3)
        align = np.zeros(3)
        seen = 0
        fx = int(np.floor(pos[i, 0] / fish_cell))
        fy = int(np.floor(pos[i, 1] / fish_cell))
        for q in range(9):
            k = (fx + q // 3 - 1) * fish_ny + fy + q % 3 - 1
            m = _first_at_least(fish_keys, k)
            while m < n and fish_keys[m] == k:
                j = fish_order[m]
                m += 1
                if j == i:
                    continue
                d = pos[i] - pos[j]
                dist = np.sqrt(d[0] ** 2 + d[1] ** 2 + d[2] ** 2)
                if dist < separation[i] and dist > 1e-9:
                    steer += d / dist * (separation[i] - dist) / separation[i] \
                        * speed_hi[i] * 4
                if school[i] and group[j] == group[i] and dist < perception[i]:
                    centre += pos[j]
                    align += vel[j]
                    seen += 1
        if seen:
            steer += (align / seen - vel[i]) * 1.0 + (centre / seen - pos[i]) * 1.5
        # Home: a hosted fish is pulled back once beyond its home radius.
        if host[i] >= 0:
            d = home[i] - pos[i]
            dist = np.sqrt(d[0] ** 2 + d[1] ** 2 + d[2] ** 2)
            if dist > home_radius[i]:
                steer += d / dist * (dist - home_radius[i]) * 4.0 * speed_hi[i]
        # Corals: pushed out of any cylinder (grown by the clearance) it is in or heading into.
        ahead = pos[i] + vel[i] * 0.5
        gx = int(np.floor(ahead[0] / grid_cell))
        gy = int(np.floor(ahead[1] / grid_cell))
        for cx in range(gx - 1, gx + 2):
            for cy in range(gy - 1, gy + 2):
                if cx < 0 or cy < 0 or cx >= grid_shape[0] or cy >= grid_shape[1]:
                    continue
                k0 = cx * grid_shape[1] + cy
                for q in range(cell_start[k0], cell_start[k0 + 1]):
                    k = cell_items[q]
                    if k == host[i]:
                        continue
                    dx, dy = ahead[0] - coral[k, 0], ahead[1] - coral[k, 1]
                    r = coral[k, 2] + clearance[i]
                    rr = dx * dx + dy * dy
                    if rr < r * r and ahead[2] < coral[k, 3] + clearance[i]:
                        dist = np.sqrt(rr) + 1e-9
                        push = (r - dist) / r * speed_hi[i] * 6.0
                        steer[0] += dx / dist * push
                        steer[1] += dy / dist * push
                        steer[2] += 0.5 * push
        # Seabed and surface.
        floor = _bed(depth, pixel, pos[i, 0], pos[i, 1]) + clearance[i]
        if pos[i, 2] < floor + 0.2:
            steer[2] += (floor + 0.2 - pos[i, 2]) * 8.0
        if pos[i, 2] > -0.3:
            steer[2] -= (pos[i, 2] + 0.3) * 8.0
        # Clamp the acceleration and the speed, then move.
        a = np.sqrt(steer[0] ** 2 + steer[1] ** 2 + steer[2] ** 2)
        if a > accel[i]:
            steer *= accel[i] / a
        v = vel[i] + steer * dt
        s = np.sqrt(v[0] ** 2 + v[1] ** 2 + v[2] ** 2)
        if s > speed_hi[i]:
            v *= speed_hi[i] / s
        elif s < speed_lo[i]:
            v = v / max(s, 1e-9) * speed_lo[i] if s > 1e-9 else want / max(
                np.sqrt(want[0] ** 2 + want[1] ** 2 + want[2] ** 2), 1e-9) * speed_lo[i]
        p = pos[i] + v * dt
        # Never through the bed: a hard floor after the urges.
        p[2] = max(p[2], _bed(depth, pixel, p[0], p[1]) + 0.5 * clearance[i])
        out_pos[i] = p
        out_vel[i] = v
        out_heading[i] = np.arctan2(v[1], v[0]) if (v[0] != 0 or v[1] != 0) else h


def coral_grid(coral: np.ndarray, cell: float, extent: tuple[float, float]):
    """The corals (K, 4: x, y, radius, top) bucketed by the cells their circle touches."""
    nx, ny = max(1, int(np.ceil(extent[0] / cell))), max(1, int(np.ceil(extent[1] / cell)))
    cells: list[list[int]] = [[] for _ in range(nx * ny)]
    for k, (x, y, r, _top) in enumerate(coral.tolist()):
        for cx in range(max(0, int((x - r) // cell)), min(nx, int((x + r) // cell) + 1)):
            for cy in range(max(0, int((y - r) // cell)), min(ny, int((y + r) // cell) + 1)):
                cells[cx * ny + cy].append(k)
    start = np.zeros(nx * ny + 1, np.int64)
    start[1:] = np.cumsum([len(c) for c in cells])
    items = np.array([k for c in cells for k in c], np.int64)
    return start, items, np.array([nx, ny], np.int64)


class School:
    """Every fish of a reef: its state, its parameters, the world it swims in, and time in
    fixed steps of DT from t = 0 (with checkpoints)."""

    def __init__(self, pos, params: list[FishParams], depth: np.ndarray, pixel: float,
                 coral: np.ndarray, *, group=None, host=None, seed: int = 0,
                 checkpoint_every: int = 600, grid_cell: float = 2.0):
        n = len(pos)
        self.start = np.ascontiguousarray(pos, np.float64).reshape(n, 3)
        self.depth = np.ascontiguousarray(np.nan_to_num(depth, nan=0.0), np.float64)
        self.pixel = float(pixel)
        self.coral = np.ascontiguousarray(coral, np.float64).reshape(-1, 4)
        extent = (self.depth.shape[1] * pixel, self.depth.shape[0] * pixel)
        self.grid_cell = float(grid_cell)
        self.cell_start, self.cell_items, self.grid_shape = coral_grid(self.coral, grid_cell,
                                                                       extent)
        self.group = np.zeros(n, np.int64) if group is None else np.asarray(group, np.int64)
        self.host = np.full(n, -1, np.int64) if host is None else np.asarray(host, np.int64)
        self.home = self.start.copy()
        hosted = self.host >= 0
        if hosted.any():
            c = self.coral[self.host[hosted]]
            self.home[hosted] = np.stack([c[:, 0], c[:, 1], c[:, 3]], axis=1)
        self.seed = int(seed)
        cols = {name: np.array([getattr(p, name) for p in params], np.float64)
                for name in ("accel", "wander", "clearance", "separation", "perception",
                             "home_radius")}
        self.params = cols
        self.speed_lo = np.array([p.speed[0] for p in params], np.float64)
        self.speed_hi = np.array([p.speed[1] for p in params], np.float64)
        self.school = np.array([p.school for p in params], np.bool_)
        # Neighbour cells at least as wide as any fish looks (separation, perception).
        reach = np.r_[cols["separation"], cols["perception"][self.school], 0.05]
        self.fish_cell = float(reach.max())
        # Cells keyed cx * fish_ny + cy, with room for a fish beyond the reef's far edge.
        self.fish_ny = int(np.ceil(extent[1] / self.fish_cell)) + 4
        self.checkpoint_every = int(checkpoint_every)
        self.checkpoints: dict[int, tuple] = {}
        self.reset()

    def reset(self) -> None:
        n = len(self.start)
        self.pos = self.start.copy()
        gen = np.random.default_rng([self.seed, n])
        self.heading = gen.uniform(-np.pi, np.pi, n)
        self.vel = np.stack([np.cos(self.heading), np.sin(self.heading), np.zeros(n)], 1) \
            * self.speed_lo[:, None]
        self.steps = 0

    @property
    def t(self) -> float:
        return self.steps * DT

    def run_to(self, t: float) -> None:
        target = round(t / DT)
        if target < self.steps:
            known = [k for k in self.checkpoints if k <= target]
            if known:
                k = max(known)
                self.pos, self.vel, self.heading = (a.copy() for a in self.checkpoints[k])
                self.steps = k
            else:
                self.reset()
        while self.steps < target:
            self.step()

    def step(self) -> None:
        p = self.params
        out = (np.empty_like(self.pos), np.empty_like(self.vel), np.empty_like(self.heading))
        keys, order = fish_cells(self.pos, self.fish_cell, self.fish_ny)
        fish_step(self.pos, self.vel, self.heading, *out, self.seed, self.steps, DT,
                  self.depth, self.pixel, self.coral, self.cell_start, self.cell_items,
                  self.grid_cell, self.grid_shape, self.group, self.host, self.home,
                  self.speed_lo, self.speed_hi, p["accel"], p["wander"], p["clearance"],
                  p["separation"], p["perception"], self.school, p["home_radius"],
                  keys, order, self.fish_cell, self.fish_ny)
        self.pos, self.vel, self.heading = out
        self.steps += 1
        if self.checkpoint_every and self.steps % self.checkpoint_every == 0:
            self.checkpoints[self.steps] = (self.pos.copy(), self.vel.copy(),
                                            self.heading.copy())

    def sources(self, k2: float = 2e-5, radius: float = 0.15):
        """The fish as the soft parts' flow sources: a Solver's ``sources`` callable (the
        school is stepped to each time asked)."""
        def at(t: float):
            self.run_to(t)
            n = len(self.pos)
            return self.pos.copy(), np.full(n, k2), np.full(n, radius)

        return at
