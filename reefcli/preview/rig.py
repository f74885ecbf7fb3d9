"""The swim-through camera: WASD along and across the view, Q/E down and up, the mouse turns
it, the scroll wheel sets the speed (shift swims four times faster); it stays over the
seabed and under the surface and inside the reef's extent; flights to named views ease in
and out.

    rig = SwimRig.from_view(view, bed)      # bed(x, y) -> seabed z
    rig.update(dt, held_keys, (dx, dy), scroll)
    camera = rig.camera(width, height, far)
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from reefcli.render.camera import Camera

SPEED_MPS = 1.5  # swimming speed at start, metres per second
SPEED_RANGE = (0.05, 200.0)
SCROLL_FACTOR = 1.25  # speed per scroll step
SHIFT_FACTOR = 4.0
LOOK_DEG_PER_PIXEL = 0.15
BED_CLEARANCE_M = 0.15  # the eye stays this far over the seabed
SURFACE_CLEARANCE_M = 0.3  # and this far under the surface (as the named views)
FLIGHT_S = 0.6  # a jump to a named view
PITCH_LIMIT = 89.0

MOVES = {"w": (1, 0, 0), "s": (-1, 0, 0), "d": (0, 1, 0), "a": (0, -1, 0),
         "e": (0, 0, 1), "q": (0, 0, -1)}


@dataclass
class Flight:
    start: tuple
    end: tuple
    duration: float
    end_yaw_given: float  # the view's own yaw, where the flight ends
    t: float = 0.0


class SwimRig:
    def __init__(self, position, yaw: float, pitch: float, fov: float,
                 bed: Callable[[float, float], float],
                 extent: tuple[float, float, float, float] | None = None):
        self.position = [float(v) for v in position]
        self.yaw, self.pitch, self.fov = float(yaw), float(pitch), float(fov)
        self.bed, self.extent = bed, extent
        self.speed = SPEED_MPS
        self.flight: Flight | None = None
        self.moved = False  # in the last update

    @classmethod
    def from_view(cls, view: dict, bed, extent=None) -> SwimRig:
        return cls(view["position"], view["yaw"], view["pitch"], view.get("fov", 60.0), bed,
                   extent)

    def view(self) -> dict:
        """The camera as a views.json entry."""
        return {"position": [round(v, 4) for v in self.position], "yaw": round(self.yaw, 3),
                "pitch": round(self.pitch, 3), "fov": round(self.fov, 3)}

    def camera(self, width: int, height: int, far: float) -> Camera:
        return Camera(tuple(self.position), self.yaw, self.pitch, self.fov, width, height,
                      far=far)

    # -- moving ------------------------------------------------------------------------------
    def jump(self, view: dict) -> None:
        """To ``view`` at once (a script's ``view``)."""
        self.flight = None
        self.position = [float(v) for v in view["position"]]
        self.yaw, self.pitch = float(view["yaw"]), float(view["pitch"])
        self.fov = float(view.get("fov", 60.0))
        self.moved = True

    def fly_to(self, view: dict, duration: float = FLIGHT_S) -> None:
        """To ``view`` in ``duration`` seconds, eased (smoothstep), the turn the short way."""
        end_yaw = self.yaw + _wrap(float(view["yaw"]) - self.yaw)
        self.flight = Flight((*self.position, self.yaw, self.pitch, self.fov),
                             (*[float(v) for v in view["position"]], end_yaw,
                              float(view["pitch"]), float(view.get("fov", 60.0))), duration,
                             float(view["yaw"]))

    def update(self, dt: float, held: set[str], look: tuple[float, float] = (0.0, 0.0),
               scroll: float = 0.0) -> None:
        """One frame of ``dt`` seconds with these keys held, this mouse drag (pixels) and
        scroll (steps). A move or a turn ends a flight."""
        before = (*self.position, self.yaw, self.pitch, self.fov)
        if scroll:
            self.speed = min(max(self.speed * SCROLL_FACTOR ** scroll, SPEED_RANGE[0]),
                             SPEED_RANGE[1])
        steer = [0.0, 0.0, 0.0]
        for key, (f, r, u) in MOVES.items():
            if key in held:
                steer[0] += f
                steer[1] += r
                steer[2] += u
        if any(steer) or look[0] or look[1]:
            self.flight = None
        if self.flight is not None:
            self._fly(dt)
        else:
            if look[0] or look[1]:
                self.yaw = _wrap(self.yaw - look[0] * LOOK_DEG_PER_PIXEL)
                self.pitch = min(max(self.pitch - look[1] * LOOK_DEG_PER_PIXEL, -PITCH_LIMIT),
                                 PITCH_LIMIT)
            fast = SHIFT_FACTOR if held & {"left_shift", "right_shift"} else 1.0
            step = self.speed * fast * dt
            y, p = math.radians(self.yaw), math.radians(self.pitch)
            forward = (math.cos(p) * math.cos(y), math.cos(p) * math.sin(y), math.sin(p))
            right = (math.sin(y), -math.cos(y), 0.0)
            for i in range(3):
                self.position[i] += step * (steer[0] * forward[i] + steer[1] * right[i])
            self.position[2] += step * steer[2]
            if any(steer):  # a named view stays where it was put; a swim is kept inside
                self.clamp()
        self.moved = (*self.position, self.yaw, self.pitch, self.fov) != before

    def _fly(self, dt: float) -> None:
        f = self.flight
        f.t = min(f.t + dt, f.duration)
        u = f.t / f.duration if f.duration > 0 else 1.0
        s = u * u * (3.0 - 2.0 * u)
        x, y, z, yaw, pitch, fov = (a + (b - a) * s for a, b in zip(f.start, f.end,
                                                                    strict=True))
        self.position, self.yaw, self.pitch, self.fov = [x, y, z], yaw, pitch, fov
        if f.t >= f.duration:
            self.yaw = float(f.end_yaw_given)
            self.flight = None

    def clamp(self) -> None:
        """Inside the reef's extent, over the seabed, under the surface."""
        x, y, z = self.position
        if self.extent is not None:
            x0, y0, x1, y1 = self.extent
            x, y = min(max(x, x0), x1), min(max(y, y0), y1)
        low = self.bed(x, y) + BED_CLEARANCE_M
        z = max(min(z, -SURFACE_CLEARANCE_M), min(low, -SURFACE_CLEARANCE_M))
        self.position = [x, y, z]

    @property
    def depth_m(self) -> float:
        return -self.position[2]


def _wrap(deg: float) -> float:
    return (deg + 180.0) % 360.0 - 180.0
