"""The dynamics the preview plays (docs/dynamics.md): the soft parts in the square ahead of
the camera and every fish, chasing the session's clock. Space pauses the clock and `.` steps
it; K stills the reef (tips sway in the shader only).

A worker thread steps the dynamics (numba, outside the GIL) towards the clock, 1/60 s at a
time, and publishes the state after each step; each frame shows the latest. Every state
shown is the exact state at its own time, computed from t = 0 as `render --time` computes
it; when the machine cannot step as fast as the clock runs, the motion falls behind it
(the HUD says by how much) and catches up once the clock is paused. The square follows the
camera: once the camera comes to rest with the point it looks at outside the inner half of
the square, the worker makes the square ahead of it and steps it from t = 0 to the clock
while the old one goes on showing.
"""

from __future__ import annotations

import threading
import time

STEP_S = 1.0 / 60.0
WORKER_THREADS = 1  # numba threads of the worker
PAUSED_WAIT_S = 60.0  # the longest a paused frame waits for the dynamics to reach the clock


class PreviewMotion:
    def __init__(self):
        self._lock = threading.Condition()
        self._thread: threading.Thread | None = None
        self._stop = False
        self._target = 0.0
        self._wanted = None  # (baked, position, yaw, centre): a square to make
        self.source = None  # the ReefMotion being shown
        self.latest = None  # its latest MotionFrame
        self.baked = None
        self.centre: tuple[float, float] | None = None
        self.radius = 0.0
        self.making: str | None = None  # what the worker is doing, for the HUD
        self.step_ms = 0.0
        self.error: str | None = None

    # -- the frame's side --------------------------------------------------------------------
    def frame(self, session, baked, camera, moving: bool):
        """The latest MotionFrame of ``baked`` (the reef on screen, or the tile the camera
        is over, ``camera`` in its frame), or None while the reef is still (or before the
        first state is ready)."""
        from reefcli.dynamics.motion import VIEW_RADIUS_M

        if not session.toggles.dynamics or baked is None:
            return None
        ahead = _ahead(camera, VIEW_RADIUS_M)
        with self._lock:
            self._target = max(float(session.clock), 0.0)
            stale = baked is not self.baked
            if stale or self.centre is None or (not moving and self._left(ahead)):
                wanted = (baked, tuple(camera.position), float(camera.yaw), ahead)
                if self._wanted is None or self._wanted[0] is not baked or stale \
                        or self._left_of(self._wanted[3], ahead):
                    self._wanted = wanted
                if stale:
                    self.source = self.latest = None
                    self.baked, self.centre = baked, ahead
            self._lock.notify()
            if self._thread is None:
                self._thread = threading.Thread(target=self._run, name="reefcli-dynamics",
                                                daemon=True)
                self._thread.start()
            if session.toggles.paused:
                # A paused clock shows the state at the clock itself: scripted frames and
                # screenshots at a paused time are exact (a new square still shows when
                # it is ready).
                deadline = time.perf_counter() + PAUSED_WAIT_S
                while (self.latest is None or self.latest.t < self._target - 1e-9) \
                        and self.error is None and time.perf_counter() < deadline:
                    self._lock.wait(0.05)
            return self.latest

    def _left(self, ahead) -> bool:
        return self._left_of(self.centre, ahead)

    def _left_of(self, centre, ahead) -> bool:
        return max(abs(ahead[0] - centre[0]), abs(ahead[1] - centre[1])) > 0.5 * self.radius \
            if centre is not None and self.radius > 0 else centre is None

    def numbers(self) -> dict | None:
        with self._lock:
            if self.latest is None:
                return {"control_points": 0, "fish": 0, "time_s": None, "behind_s": None,
                        "step_ms": 0.0, "making": self.making, "error": self.error}
            lay = self.latest.layout
            return {"control_points": lay.n_points, "fish": len(lay.fish_individual),
                    "time_s": round(self.latest.t, 4),
                    "behind_s": round(max(self._target - self.latest.t, 0.0), 4),
                    "step_ms": round(self.step_ms, 3), "making": self.making,
                    "error": self.error,
                    "region_centre": [round(c, 3) for c in self.centre]}

    def close(self) -> None:
        with self._lock:
            self._stop = True
            self._lock.notify()
        if self._thread is not None:
            self._thread.join(timeout=5.0)

    # -- the worker's side --------------------------------------------------------------------
    def _run(self) -> None:
        import numba

        from reefcli.dynamics.motion import VIEW_RADIUS_M
        from reefcli.errors import ReefError
        from reefcli.pipeline import motion_source

        # One core for the dynamics (this thread's numba launches), the others for the
        # frame: on a CPU renderer both want every core, and the window comes first.
        numba.set_num_threads(max(1, min(WORKER_THREADS, numba.config.NUMBA_NUM_THREADS)))

        while True:
            with self._lock:
                while not self._stop and self._wanted is None and (
                        self.source is None or self.source.solver.t >= self._target - 1e-9):
                    self._lock.wait(0.1)
                if self._stop:
                    return
                wanted, self._wanted = self._wanted, None
                source, target = self.source, self._target
            try:
                if wanted is not None:
                    baked, position, yaw, centre = wanted
                    self.making = "the square ahead of the camera"
                    made = motion_source(baked, position, yaw)
                    while made.solver.t < self._target - 1e-9 and not self._stop:
                        made.frame(made.solver.t + STEP_S)  # catch up from t = 0
                        if self._wanted is not None:
                            break  # the camera moved on: make that square instead
                    if self._wanted is not None or self._stop:
                        continue
                    frame = made.frame(made.solver.t)
                    with self._lock:
                        if baked is self.baked:
                            self.source, self.latest = made, frame
                            self.centre, self.radius = centre, VIEW_RADIUS_M
                        self.making = None
                        self._lock.notify_all()
                    continue
                if source is None:
                    continue
                t0 = time.perf_counter()
                frame = source.frame(min(source.solver.t + STEP_S, target))
                ms = (time.perf_counter() - t0) * 1e3
                with self._lock:
                    if source is self.source:
                        self.latest = frame
                        self.step_ms = ms
                    self._lock.notify_all()
            except ReefError as exc:
                with self._lock:
                    self.error, self.making = str(exc), None
                    self.source = None
                    self._lock.notify_all()


def _ahead(camera, radius: float) -> tuple[float, float]:
    """The centre of the square a camera sees (reefcli.dynamics.motion.view_region)."""
    from reefcli.dynamics.motion import view_region

    x0, y0, x1, y1 = view_region(camera.position, camera.yaw, radius)
    return (0.5 * (x0 + x1), 0.5 * (y0 + y1))
