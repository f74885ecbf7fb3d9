"""The soft branches' step (reefcli/dynamics): time per substep for 10k, 100k and 1M control
points, forces and integration (in parallel over chains) and the collisions inside each
individual (one pass of the spatial hash), on this machine's cores; and one position-based
(XPBD) step of a whole 1/60 s frame, without collisions. Target: 100k points per step in
<= 5 ms."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from registry import case

POINTS_PER_CHAIN = 5
CHAINS_PER_INDIVIDUAL = 40  # an anemone's tentacles, a sea fan's twigs


def _chains(points: int):
    from reefcli.dynamics.solver import ChainSet, fit_contact

    gen = np.random.default_rng(1)
    n_chains = points // POINTS_PER_CHAIN
    individuals = max(1, n_chains // CHAINS_PER_INDIVIDUAL)
    centre = gen.uniform(0, 200, (individuals, 2))
    owner = np.sort(np.arange(n_chains) % individuals)  # an individual's chains together
    base = np.hstack([centre[owner] + gen.normal(0, 0.08, (n_chains, 2)),
                      np.zeros((n_chains, 1))])
    k = np.arange(POINTS_PER_CHAIN)[None, :, None]
    lean = gen.normal(0, 0.004, (n_chains, 1, 3)) * [1, 1, 0]
    pts = base[:, None, :] + k * (np.array([0, 0, 0.02]) + lean)
    chains = ChainSet.from_chains(list(pts), cluster=owner, contact=0.006,
                                  surge_amp=(0.2, 0.05, 0.0),
                                  surge_phase=gen.uniform(0, 6.3, n_chains))
    fit_contact(chains)  # as reef_chains does: no contacts in the rest pose
    return chains


def _time_steps(points: int, steps: int) -> dict:
    from reefcli.dynamics import kernels
    from reefcli.dynamics.solver import COLLISION_ITERATIONS, Solver

    chains = _chains(points)
    solver = Solver(chains, period_s=10.0, collisions=False)
    solver.advance(200)  # compiled (numba's cache), warm, and swaying
    c = chains
    src = np.array([[100.0, 100.0, 0.1]])
    k2, radius = np.array([2e-5]), np.array([0.3])
    forces, contacts = [], []
    for _ in range(steps):
        t0 = time.perf_counter()
        kernels.step(solver.x, solver.v, c.rest, c.chain_start, c.k1, c.kb, c.k3, c.mass,
                     c.buoyancy, c.length, solver.current, c.surge_amp, c.surge_phase,
                     solver.omega, solver.t, src, k2, radius, c.contact, solver.h)
        t1 = time.perf_counter()
        kernels.collide(solver.x, solver.v, c.cluster_start, c.chain_of, c.pinned,
                        c.contact, COLLISION_ITERATIONS)
        t2 = time.perf_counter()
        solver.steps += 1
        forces.append(t1 - t0)
        contacts.append(t2 - t1)
    xpbd = Solver(chains, period_s=10.0, collisions=False, method="xpbd")
    xpbd.advance(3)
    frames = []
    for _ in range(steps):
        t0 = time.perf_counter()
        xpbd.advance(1)
        frames.append(time.perf_counter() - t0)
    return {"forces_ms": round(1e3 * float(np.median(forces)), 3),
            "collisions_ms": round(1e3 * float(np.median(contacts)), 3),
            "step_ms": round(1e3 * float(np.median(np.add(forces, contacts))), 3),
            "xpbd_frame_ms": round(1e3 * float(np.median(frames)), 3)}


@case
def dynamics_step(quick: bool) -> dict:
    """Median over 20 substeps (quick: 10k and 100k points, 5 substeps)."""
    import numba

    sizes = (10_000, 100_000) if quick else (10_000, 100_000, 1_000_000)
    out = {"threads": numba.get_num_threads()}
    for n in sizes:
        for key, value in _time_steps(n, 5 if quick else 20).items():
            out[f"{n // 1000}k_{key}"] = value
    return out


@case
def dynamics_reef(quick: bool) -> dict:
    """The bundled 128k reef in motion ($REEFCLI_BENCH_WORK, or built here; quick: a small
    reef): per paper view, the control points in the square it sees (what `render --time`
    and the preview simulate), and one frame of 1/60 s: the XPBD step with collisions,
    and the 615 fish; then `animate`'s default run (48 frames at 24 fps, every view)."""
    import shutil
    import tempfile

    from reefs import baked_workspace, scale

    from reefcli.dynamics.animate import AnimateArgs, run
    from reefcli.formats.baked import load_baked
    from reefcli.formats.views import read_views
    from reefcli.pipeline import motion_source
    from reefcli.report import Reporter

    tmp = tempfile.mkdtemp(prefix="bench-dynamics-")
    work = baked_workspace(tmp, scale("128k", quick))
    baked = load_baked(work)
    views = read_views(work)
    if not views:
        from reefcli.render.scene import load_reef
        from reefcli.render.views import ensure_views

        views = ensure_views(work, load_reef(work))
    out = {}
    for name in ("seabed-1", "seabed-2", "clownfish", "floating"):
        v = views[name]
        source = motion_source(baked, v["position"], v["yaw"])
        source.frame(2 / 60)  # compiled and swaying
        frames = []
        for k in range(3, 3 + (5 if quick else 20)):
            t0 = time.perf_counter()
            source.frame(k / 60)  # the chains, with the fish stepped as their sources
            frames.append(time.perf_counter() - t0)
        out[f"{name}_points"] = source.n_points
        out[f"{name}_frame_ms"] = round(1e3 * float(np.median(frames)), 2)
    school = source.school
    school.step()
    t0 = time.perf_counter()
    for _ in range(60):
        school.step()
    out["fish"] = len(school.pos)
    out["fish_step_ms"] = round(1e3 * (time.perf_counter() - t0) / 60, 3)
    copy = Path(tmp) / "animated"  # animate writes into a workspace: a copy of it
    shutil.copytree(work, copy, ignore=shutil.ignore_patterns("package", "cache"))
    t = time.perf_counter()
    result = run(AnimateArgs(work=copy, frames=12 if quick else 48, fps=24.0),
                 Reporter(quiet=True))
    out["animate_s"] = round(time.perf_counter() - t, 2)
    out["animate_points"] = result.data["control_points"]
    out["animate_step_ms"] = round(result.data["step_ms"], 2)
    out["animate_layer_mb"] = round(result.data["layer_bytes"] / 1e6, 1)
    shutil.rmtree(tmp, ignore_errors=True)
    return out
