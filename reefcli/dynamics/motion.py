"""A baked reef in motion: the soft chains of a region stepped by the XPBD solver with the
fish as their flow sources, and the fish. What `render --time`, the preview and `animate`
read.

    motion = ReefMotion(baked, region=(x0, y0, x1, y1), seed=1)
    frame = motion.frame(1.5)     # a MotionFrame (reefcli/formats/motion.py): the same for
                                  # t = 1.5 however it was reached
    frame.points                  # (N, 3) control points, world metres
    frame.bend[k]                 # individual layout.sway_individual[k]'s sway

An individual's sway (``bend``) is the mean displacement of the ends of its branch chains (a
seaweed's blades, a sea fan's twigs), at their mean height ``reach`` over its base. The
renderer bends its base mesh and its rigid tips by it (displacement ``bend * (h / reach)^2``
at height h), and `animate` turns it into an orientation where chains are not written.
Individuals whose chains are all tips (an anemone's tentacles) do not sway as a whole.
"""

from __future__ import annotations

import math

import numpy as np

from reefcli.dynamics.reef_chains import reef_chains
from reefcli.dynamics.reef_fish import FISH_GRAMMARS, reef_school
from reefcli.dynamics.solver import Solver
from reefcli.formats.motion import MotionFrame, MotionLayout

FPS = 60  # solver and fish steps per second
CHECKPOINT_S = 2.0  # a checkpoint every this many seconds: going back costs at most that
VIEW_RADIUS_M = 5.0  # half the square of soft parts simulated ahead of a camera


def reef_seed(baked) -> int:
    """The seed the reef was simulated with: the dynamics' random choices (the fish's
    wander) flow from it too."""
    return int(baked.ws.manifest()["stages"]["simulate"].get("seed", 0))


def square_region(x: float, y: float, radius: float = VIEW_RADIUS_M):
    return (x - radius, y - radius, x + radius, y + radius)


def view_region(position, yaw_deg: float, radius: float = VIEW_RADIUS_M):
    """The square of soft parts a camera sees: ``radius`` around the point that far ahead
    of it (x0, y0, x1, y1)."""
    x = float(position[0]) + radius * math.cos(math.radians(yaw_deg))
    y = float(position[1]) + radius * math.sin(math.radians(yaw_deg))
    return square_region(x, y, radius)


class ReefMotion:
    def __init__(self, baked, region=None, individuals=None, *, seed: int = 0,
                 fish: bool = True, collisions: bool = True, first_branch: bool = False):
        """``first_branch``: only each individual's first branch chain (its sway, cheaply:
        `animate` outside its region)."""
        soft = reef_chains(baked, region, individuals, first_branch=first_branch)
        self.soft = soft
        self.chains = soft.chains
        has_fish = any(dict(sp.shape).get("grammar") in FISH_GRAMMARS for sp in baked.species)
        self.school, self.fish = (reef_school(baked, seed) if fish and has_fish
                                  else (None, np.zeros(0, np.int64)))
        if self.school is not None:
            self.school.checkpoint_every = int(CHECKPOINT_S * FPS)
        self.solver = Solver(self.chains, period_s=soft.period_s, method="xpbd",
                             h=1.0 / FPS, collisions=collisions,
                             sources=self.school.sources() if self.school else None,
                             checkpoint_every=int(CHECKPOINT_S * FPS))
        self._sway_tables()
        self.layout = MotionLayout(
            rest=self.chains.rest, chain_start=self.chains.chain_start,
            chain_owner=soft.owner, chain_anchor=soft.anchor, sway_individual=self.moving,
            sway_reach=self.reach, fish_individual=self.fish)

    def _sway_tables(self) -> None:
        """Which individuals sway, and which control points are the ends of their branch
        chains (the points their bend averages)."""
        soft, c = self.soft, self.chains
        branch = np.flatnonzero(soft.anchor < 0)
        owners = soft.owner[branch]
        self.moving, group = np.unique(owners, return_inverse=True)
        self._ends = c.chain_start[branch + 1] - 1
        self._group = group
        counts = np.bincount(group, minlength=len(self.moving)).astype(np.float64)
        self._counts = np.maximum(counts, 1.0)
        self.reach = (np.bincount(group, soft.height[branch], len(self.moving))
                      / self._counts) if len(branch) else np.zeros(0)
        self.reach = np.maximum(self.reach, 1e-3)

    @property
    def n_points(self) -> int:
        return len(self.chains)

    def frame(self, t: float) -> MotionFrame:
        t = max(float(t), 0.0)
        self.solver.run_to(t)
        if self.school is not None:
            self.school.run_to(t)
        disp = (self.solver.x - self.chains.rest).astype(np.float32)
        bend = np.zeros((len(self.moving), 3), np.float32)
        if len(self.moving):
            d = disp[self._ends].astype(np.float64)
            for k in range(3):
                bend[:, k] = np.bincount(self._group, d[:, k], len(self.moving)) / self._counts
        if self.school is not None:
            fpos, fyaw = self.school.pos.copy(), fish_yaw(self.school.heading)
        else:
            fpos, fyaw = np.zeros((0, 3)), np.zeros(0)
        return MotionFrame(layout=self.layout, t=self.solver.t, displacement=disp, bend=bend,
                           fish_position=fpos, fish_yaw=fyaw)


def sway_quaternions(bend: np.ndarray, reach: np.ndarray) -> np.ndarray:
    """(M, 4) x, y, z, w turns that tip +z toward (bend + reach z): an individual's sway
    as a rigid tilt about its base, for the instancers outside the chains' region."""
    b = np.asarray(bend, np.float64)
    top = np.column_stack([b[:, 0], b[:, 1], reach + b[:, 2]])
    top /= np.maximum(np.linalg.norm(top, axis=1, keepdims=True), 1e-12)
    axis = np.column_stack([-top[:, 1], top[:, 0], np.zeros(len(top))])  # z x top
    s = np.linalg.norm(axis, axis=1)
    angle = np.arctan2(s, top[:, 2])
    axis /= np.maximum(s, 1e-12)[:, None]
    half = 0.5 * angle
    q = np.column_stack([axis * np.sin(half)[:, None], np.cos(half)])
    q[s < 1e-12] = (0.0, 0.0, 0.0, 1.0)
    return q


def fish_yaw(heading: np.ndarray) -> np.ndarray:
    """The fish's body points along +x of its frame: its yaw is its heading."""
    return np.mod(np.asarray(heading, np.float64) + math.pi, 2 * math.pi) - math.pi
