"""The dynamics the preview plays (docs/dynamics.md): the soft parts in the square ahead of
the camera and every fish, at the session's clock. Space pauses the clock and `.` steps it;
K stills the reef (tips sway in the shader only).

The region follows the camera: once the camera comes to rest with the point it looks at
outside the inner half of the region, the region ahead of it is made anew. Its state at the
clock is then computed from t = 0 (the motion at a time never depends on the frames before
it), which takes a moment after a long session; the HUD says so.
"""

from __future__ import annotations

import math
import time


class PreviewMotion:
    def __init__(self):
        self.source = None
        self.baked = None
        self.centre: tuple[float, float] | None = None
        self.radius = 0.0
        self.step_ms = 0.0
        self.last_t = 0.0

    def frame(self, session, camera, moving: bool):
        """The MotionFrame for the session's clock, or None while the reef is still."""
        from reefcli.dynamics.motion import VIEW_RADIUS_M
        from reefcli.pipeline import motion_source

        if not session.toggles.dynamics:
            return None
        baked = session.reef.baked
        ahead = _ahead(camera, VIEW_RADIUS_M)
        if self.source is None or baked is not self.baked or (not moving and self._left(ahead)):
            self.source = motion_source(baked, camera.position, camera.yaw)
            self.baked, self.centre, self.radius = baked, ahead, VIEW_RADIUS_M
        t0 = time.perf_counter()
        frame = self.source.frame(session.clock)
        steps = max(round(abs(session.clock - self.last_t) * 60), 1)
        self.step_ms = (time.perf_counter() - t0) * 1e3 / steps
        self.last_t = session.clock
        return frame

    def _left(self, ahead) -> bool:
        dx, dy = ahead[0] - self.centre[0], ahead[1] - self.centre[1]
        return max(abs(dx), abs(dy)) > 0.5 * self.radius

    def numbers(self) -> dict | None:
        if self.source is None:
            return None
        lay = self.source.layout
        return {"control_points": lay.n_points, "fish": len(lay.fish_individual),
                "step_ms": round(self.step_ms, 3),
                "region_centre": [round(c, 3) for c in self.centre]}


def _ahead(camera, radius: float) -> tuple[float, float]:
    yaw = math.radians(camera.yaw)
    return (float(camera.position[0]) + radius * math.cos(yaw),
            float(camera.position[1]) + radius * math.sin(yaw))
