"""GL queries around a frame's passes: the frame's GPU timer where the driver has one, and per
pass the primitives generated and, in a profiled frame, the wall time to glFinish."""

from __future__ import annotations

import time


def optional_query(ctx, **kind):
    try:
        return ctx.query(**kind)
    except Exception:  # a driver without timer queries: reported as unavailable
        return None


class timed:
    """With ``times`` (a profiled frame), the wall time of the draws inside to glFinish in
    ``times[name]`` (ms); without, nothing."""

    def __init__(self, ctx, times: dict | None, name: str):
        self.ctx, self.times, self.name = ctx, times, name

    def __enter__(self):
        if self.times is not None:
            self.ctx.finish()
            self.t = time.perf_counter()

    def __exit__(self, *exc):
        if self.times is not None:
            self.ctx.finish()
            self.times[self.name] = (time.perf_counter() - self.t) * 1e3


class counted:
    """A primitives-generated query around the draws inside, kept in ``into[name]``; read
    after the frame (reading at once would stall the pipeline). With ``times``, the pass is
    timed as well (``timed``)."""

    def __init__(self, ctx, into: dict, name: str, times: dict | None = None):
        self.timer = timed(ctx, times, name)
        self.q = ctx.query(primitives=True)
        into[name] = self.q

    def __enter__(self):
        self.timer.__enter__()
        self.q.mglo.begin()

    def __exit__(self, *exc):
        self.q.mglo.end()
        self.timer.__exit__(*exc)
