"""The reef's motion at one time, as the dynamics stage hands it to the renderer and to the
animation writer: plain arrays, so neither stage imports the other.

A MotionLayout is what stays put while the reef moves: which control chains move, whose
they are and which tip each one runs along; which individuals sway as a whole; which are
fish. A MotionFrame is one time of it: the chains' displacements from their rest pose, each
swaying individual's bend, each fish's place and heading.

    layout = source.layout            # a MotionSource (reefcli.dynamics.motion.ReefMotion)
    frame = source.frame(1.5)         # MotionFrame at t = 1.5 s
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np


@dataclass(frozen=True, eq=False)
class MotionLayout:
    rest: np.ndarray  # (N, 3) f64 rest positions of the moving control points
    chain_start: np.ndarray  # (c + 1,) first point of each chain
    chain_owner: np.ndarray  # (c,) population index of the chain's individual
    chain_anchor: np.ndarray  # (c,) the tip anchor (among its variant's) the chain runs
    # along; -1: a branch inside the body
    sway_individual: np.ndarray  # (M,) population indices that sway as a whole
    sway_reach: np.ndarray  # (M,) height over the base at which the bend is measured (m)
    fish_individual: np.ndarray  # (F,) population indices of the fish

    @property
    def n_points(self) -> int:
        return len(self.rest)


@dataclass(frozen=True, eq=False)
class MotionFrame:
    layout: MotionLayout
    t: float  # seconds (a whole number of the dynamics' steps)
    displacement: np.ndarray  # (N, 3) f32 control points minus their rest positions
    bend: np.ndarray  # (M, 3) f32 per swaying individual: displacement at sway_reach
    fish_position: np.ndarray  # (F, 3) f64 the fish's centres
    fish_yaw: np.ndarray  # (F,) their headings about +z (radians; the body points at +x)

    @property
    def points(self) -> np.ndarray:
        return self.layout.rest + self.displacement


class MotionSource(Protocol):
    layout: MotionLayout

    def frame(self, t: float) -> MotionFrame: ...
