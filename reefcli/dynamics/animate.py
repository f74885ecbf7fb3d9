"""`reefcli animate`: the dynamics written into the workspace as USD time samples
(layers/animate.usdc, reefcli/dynamics/usd_layer.py) that DCC tools play back and `package`
carries.

Inside the region (default: the squares the named views of views.json look at) every
control chain of the soft individuals moves, with collisions and the fish as flow sources,
and is written as time-sampled curves. Elsewhere each soft individual that sways as a whole
(branch chains: seaweed, sea fans) is stepped by its first branch chain alone, and its sway
is written as its instancer orientation. Every fish's place and heading is written on its
species' instancer. Frame k is time k / fps; the state at each frame is that of the
simulation at that time (the same as `render --time`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from reefcli.errors import ReefError
from reefcli.report import Reporter, Result

MAX_FRAMES = 100_000
MAX_FPS = 240.0
MEMORY_SHARE = 0.5  # of the memory available that the samples may take


@dataclass
class AnimateArgs:
    work: Path
    frames: int = 48
    fps: float = 24.0
    region: str | None = None  # "x0,y0,x1,y1" metres, or a view's name; None: every view
    radius: float | None = None  # a view's square: half its side (default VIEW_RADIUS_M)


def parse_region(text: str, views: dict, radius: float) -> list[tuple]:
    from reefcli.dynamics.motion import view_region

    if text in views:
        v = views[text]
        return [view_region(v["position"], v["yaw"], radius)]
    try:
        x0, y0, x1, y1 = (float(p) for p in text.split(","))
    except ValueError:
        raise ReefError(f"--region {text!r}: expected x0,y0,x1,y1 in metres or the name of "
                        f"a view ({', '.join(sorted(views)) or 'views.json has none'})") from None
    if not (x1 > x0 and y1 > y0):
        raise ReefError(f"--region {text!r}: expected x0 < x1 and y0 < y1")
    return [(x0, y0, x1, y1)]


def check(args: AnimateArgs) -> None:
    if not 1 <= args.frames <= MAX_FRAMES:
        raise ReefError(f"--frames {args.frames}: expected 1 to {MAX_FRAMES:,}")
    if not 0 < args.fps <= MAX_FPS:
        raise ReefError(f"--fps {args.fps}: expected more than 0 and at most {MAX_FPS:g}")
    if args.radius is not None and not args.radius > 0:
        raise ReefError(f"--radius {args.radius}: expected metres > 0")


def run(args: AnimateArgs, report: Reporter) -> Result:
    from reefcli.dynamics.motion import VIEW_RADIUS_M, ReefMotion, reef_seed
    from reefcli.formats.baked import load_baked
    from reefcli.formats.manifest import now_iso
    from reefcli.formats.views import read_views

    check(args)
    started = now_iso()
    t0 = time.perf_counter()
    baked = load_baked(args.work, carry=False)  # it replaces layers/animate.usdc
    ws = baked.ws
    radius = VIEW_RADIUS_M if args.radius is None else float(args.radius)
    views = read_views(ws.root)
    if args.region is not None:
        regions = parse_region(args.region, views, radius)
    elif views:
        from reefcli.dynamics.motion import view_region

        regions = [view_region(v["position"], v["yaw"], radius) for v in views.values()]
    else:
        raise ReefError(f"{ws.root / 'views.json'}: no views to animate around; give "
                        f"--region x0,y0,x1,y1 (or render or preview the reef once, which "
                        f"chooses its views)")
    pop = baked.pop
    inside = np.zeros(len(pop.x), bool)
    for x0, y0, x1, y1 in regions:
        inside |= (pop.x >= x0) & (pop.x <= x1) & (pop.y >= y0) & (pop.y <= y1)
    seed = reef_seed(baked)
    near = ReefMotion(baked, individuals=np.flatnonzero(inside), seed=seed)
    far = ReefMotion(baked, individuals=np.flatnonzero(~inside), seed=seed, fish=False,
                     collisions=False, first_branch=True)
    _check_memory(args, near, far)
    setup_s = time.perf_counter() - t0
    plan = _Samples(baked, near, far, args.frames)
    step_s, steps = 0.0, 0
    with report.progress(args.frames, "animating") as advance:
        for k in range(args.frames):
            t = k / args.fps
            before = near.solver.steps
            t1 = time.perf_counter()
            plan.add(k, near.frame(t), far.frame(t))
            step_s += time.perf_counter() - t1
            steps += near.solver.steps - before  # steps of 1/60 s, the region and the rest
            advance(f"t = {t:.2f} s")
    t2 = time.perf_counter()
    from reefcli.dynamics.usd_layer import write_animate_layer
    from reefcli.formats.manifest import file_record
    from reefcli.formats.root_layer import write_root_layer
    from reefcli.version import __version__

    layer = ws.layer_path("animate")
    write_animate_layer(layer, args.frames, args.fps, plan.fish, plan.sway, plan.chains)
    write_s = time.perf_counter() - t2
    stats = {"frames": args.frames, "fps": args.fps,
             "control_points": near.n_points + far.n_points,
             "region_control_points": near.n_points, "sway_control_points": far.n_points,
             "curves": int(sum(len(c[1]) for c in plan.chains.values())),
             "swaying_individuals": len(far.layout.sway_individual),
             "fish": len(near.layout.fish_individual),
             "step_ms": step_s * 1e3 / max(steps, 1),
             "layer_bytes": layer.stat().st_size}
    timings = {"setup_s": setup_s, "simulate_s": step_s, "write_s": write_s,
               "total_s": time.perf_counter() - t0}
    entry = {"tool_version": __version__, "started": started, "finished": now_iso(),
             "inputs": {"decode": file_record(ws.path("decode.npz"), ws.root),
                        "population": file_record(ws.path("population.npz"), ws.root)},
             "parameters": {"frames": args.frames, "fps": args.fps, "region": args.region,
                            "regions": [list(r) for r in regions], "radius_m": radius},
             "seed": seed, "outputs": {"layer": ws.rel(layer)}, "stats": stats,
             "timings": timings}
    ws.record("animate", entry)
    write_root_layer(ws)
    return Result({"workspace": str(ws.root), "layer": str(layer), **stats,
                   "timings": timings}, summary)


def summary(data: dict) -> str:
    return (f"animated {data['frames']} frames at {data['fps']:g} fps into {data['layer']}: "
            f"{data['control_points']:,} control points ({data['curves']:,} curves in the "
            f"region, {data['swaying_individuals']:,} individuals swaying elsewhere), "
            f"{data['fish']:,} fish, {data['step_ms']:.1f} ms a step")


def _check_memory(args: AnimateArgs, near, far) -> None:
    """The samples are held until the layer is written: refused when they would not fit."""
    import os

    per_frame = (near.n_points * 12 + len(near.layout.fish_individual) * 20
                 + len(far.layout.sway_individual) * 32)
    need = per_frame * args.frames * 2  # the arrays, then USD's copy as it writes
    have = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_AVPHYS_PAGES") * MEMORY_SHARE
    if need > have:
        raise ReefError(f"animate: {args.frames} frames of {near.n_points:,} control points "
                        f"would take about {need / 2**30:.1f} GiB, more than the "
                        f"{have / 2**30:.1f} GiB this machine can spare; write fewer frames "
                        f"(--frames) or a smaller --region")


class _Samples:
    """The per-frame arrays of each prim, gathered frame by frame."""

    def __init__(self, baked, near, far, frames: int):
        from reefcli.io.sdf import yaw_quaternions

        self.baked, self.near, self.far = baked, near, far
        pop, sids = baked.pop, baked.species_ids
        self.yaw = {}  # sid -> (n, 4) rest orientations, decode order
        self.fish, self.sway, self.chains = {}, {}, {}
        self._fish_rows, self._sway_rows, self._chain_spans = {}, {}, {}
        index_in_species = np.zeros(len(pop.x), np.int64)
        for sid in sids:
            members = baked.individuals(sid)
            index_in_species[members] = np.arange(len(members))
            self.yaw[sid] = yaw_quaternions(pop.yaw[members])
        fish = near.layout.fish_individual
        for sid in sorted({sids[int(pop.species[i])] for i in fish.tolist()}):
            mine = np.flatnonzero(pop.species[fish] == sids.index(sid))
            n = len(baked.individuals(sid))
            rest = np.column_stack([pop.x, pop.y, baked.z])[baked.individuals(sid)]
            self._fish_rows[sid] = (mine, index_in_species[fish[mine]])
            self.fish[sid] = (np.repeat(rest[None], frames, 0),
                              np.repeat(self.yaw[sid][None], frames, 0).reshape(frames, n, 4))
        swaying = far.layout.sway_individual
        for sid in sorted({sids[int(pop.species[i])] for i in swaying.tolist()}):
            mine = np.flatnonzero(pop.species[swaying] == sids.index(sid))
            self._sway_rows[sid] = (mine, index_in_species[swaying[mine]])
            self.sway[sid] = np.repeat(self.yaw[sid][None], frames, 0)
        lay = near.layout
        owner_sid = pop.species[lay.chain_owner] if len(lay.chain_owner) else np.zeros(0)
        for s in np.unique(owner_sid).tolist():
            c = np.flatnonzero(owner_sid == s)
            c0, c1 = int(c[0]), int(c[-1]) + 1  # one species' chains are stored together
            p0, p1 = int(lay.chain_start[c0]), int(lay.chain_start[c1])
            sid = sids[int(s)]
            self._chain_spans[sid] = (p0, p1)
            self.chains[sid] = (np.zeros((frames, p1 - p0, 3), np.float32),
                                np.diff(lay.chain_start[c0:c1 + 1]),
                                pop.id[lay.chain_owner[c0:c1]])

    def add(self, k: int, near, far) -> None:
        from reefcli.dynamics.motion import sway_quaternions
        from reefcli.dynamics.usd_layer import quat_multiply
        from reefcli.io.sdf import yaw_quaternions

        for sid, (mine, rows) in self._fish_rows.items():
            self.fish[sid][0][k, rows] = near.fish_position[mine]
            self.fish[sid][1][k, rows] = yaw_quaternions(near.fish_yaw[mine])
        tilt = sway_quaternions(far.bend, self.far.layout.sway_reach)
        for sid, (mine, rows) in self._sway_rows.items():
            self.sway[sid][k, rows] = quat_multiply(tilt[mine], self.yaw[sid][rows])
        points = near.points
        for sid, (p0, p1) in self._chain_spans.items():
            self.chains[sid][0][k] = points[p0:p1]
