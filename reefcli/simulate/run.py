"""The `reefcli simulate` command: inputs in, workspace out."""

from __future__ import annotations

import time

import numpy as np

from reefcli.ecology.environment import compute_environment, depth_profile
from reefcli.formats.lock import begin_workspace
from reefcli.formats.manifest import Workspace, check_out_dir, file_record, now_iso
from reefcli.formats.root_layer import write_root_layer
from reefcli.io import atomic
from reefcli.report import Reporter, Result
from reefcli.simulate.args import SimulateArgs, fingerprint
from reefcli.simulate.capacity import (
    check_capacity,
    check_cells,
    check_start,
    estimate_population,
    limit_for,
)
from reefcli.simulate.depth_input import read_depth
from reefcli.simulate.initial import initial_rows
from reefcli.simulate.summary import summary
from reefcli.site import resolve_site
from reefcli.species.load import load_species_dir
from reefcli.version import __version__


def run(args: SimulateArgs, report: Reporter) -> Result:
    from reefcli.simulate.initial import read_initial, seed_from_table
    from reefcli.simulate.model import Simulation
    from reefcli.terrain.depth import seabed_z

    t0 = time.perf_counter()
    started = now_iso()
    ws = check_out_dir(args.out)
    site, site_path = resolve_site(args.site)
    loaded = load_species_dir(args.species_dir)
    species = [s for _p, s in loaded]
    dm = read_depth(args.depth, args.channel, site.terrain.pixel_size_m, args.pixel_size,
                    args.region)
    depth, pixel_size, channel = dm.depth, dm.pixel_size, dm.channel
    check_cells(dm, args.depth)
    timings = {}

    t = time.perf_counter()
    env = compute_environment(depth, pixel_size, site, species)
    timings["environment_s"] = time.perf_counter() - t

    t = time.perf_counter()
    start = args.count if args.initial is None else initial_rows(args.initial)
    check_start(start, "--count" if args.initial is None else f"--initial {args.initial}",
                args.max_individuals, dm)
    estimate = estimate_population(env, species, site, args.seed, args.steps, start,
                                   limit_for(dm, args.max_individuals))
    check_capacity(estimate, args.max_individuals, dm)
    timings["estimate_s"] = time.perf_counter() - t

    sim = Simulation(env, species, site, args.seed)
    if args.initial is not None:
        seed_from_table(sim, read_initial(args.initial, sim.table.ids), args.initial)
    else:
        sim.seed_random(args.count)
    initial_count = len(sim.population)

    t = time.perf_counter()
    individual_steps = 0
    with report.progress(args.steps, "simulating") as advance:
        for _ in range(args.steps):
            stats = sim.step()
            individual_steps += stats.count
            top = np.argsort(stats.counts)[::-1][:3]
            advance(f"step {stats.step + 1}/{args.steps}: {stats.count:,} individuals; "
                    + ", ".join(f"{sim.table.ids[k]} {stats.counts[k]:,}" for k in top))
    timings["simulation_s"] = time.perf_counter() - t

    t = time.perf_counter()
    pop = sim.population.sorted_by_id()
    z = seabed_z(env.depth, pixel_size, pop.x, pop.y)
    begin_workspace(ws.root)  # the folder, its lock and a manifest before the first file
    outputs = write_outputs(ws, env, loaded, site, pop, z)
    timings["write_s"] = time.perf_counter() - t

    if args.plot:
        t = time.perf_counter()
        outputs["plots"] = write_plots(ws, env, species, sim, pop, site)
        timings["plots_s"] = time.perf_counter() - t

    ids = sim.table.ids
    per_species = species_figures(pop, ids, z, sim.wet_area_ha * 1e4)
    sim_s = timings["simulation_s"]
    stats = {
        "individuals": len(pop), "initial_individuals": initial_count, "steps": args.steps,
        "individual_steps": individual_steps,
        "individual_steps_per_s": individual_steps / sim_s if sim_s > 0 else None,
        "wet_area_m2": sim.wet_area_ha * 1e4, "map_shape": list(env.depth.shape),
        "max_overlap": sim.max_overlap(), "per_species": per_species,
        "history": history_figures(sim.history, ids),
    }
    timings["total_s"] = time.perf_counter() - t0
    inputs = {"depth": file_record(args.depth),
              "site": file_record(site_path) if site_path else None,
              "species": {sp.id: file_record(path) for path, sp in loaded},
              "initial": file_record(args.initial) if args.initial else None}
    entry = {"tool_version": __version__, "started": started, "finished": now_iso(),
             "inputs": inputs,
             "parameters": {"steps": args.steps, "count": args.count if not args.initial
                            else None, "channel": channel, "pixel_size_m": pixel_size,
                            "source_pixel_size_m": dm.source_pixel_size,
                            "region": list(args.region) if args.region else None,
                            "origin_m": list(dm.origin_m),
                            "species": ids, "site": site.model_dump(mode="json")},
             "estimate": estimate.as_dict(),
             "fingerprint": fingerprint(args),
             "seed": args.seed, "outputs": outputs, "stats": stats, "timings": timings}
    ws.record("simulate", entry)
    write_root_layer(ws)
    return Result({"workspace": str(ws.root), "root_layer": str(ws.root_layer),
                   "individuals": len(pop), "steps": args.steps, "seed": args.seed,
                   "species": {k: v["count"] for k, v in per_species.items()},
                   "outputs": outputs, "timings": timings, "estimate": estimate.as_dict(),
                   "individual_steps_per_s": stats["individual_steps_per_s"]}, summary)


def write_plots(ws: Workspace, env, species, sim, pop, site) -> list[str]:
    from reefcli.simulate import plots

    out = {
        "population": ws.path("plots", "population.png"),
        "profile": ws.path("plots", "environment_profile.png"),
        "maps": ws.path("plots", "environment_maps.png"),
        "history": ws.path("plots", "history.png"),
    }
    plots.plot_population(out["population"], env, species, pop,
                          f"{site.name}: {len(pop):,} individuals after {sim.steps_done} steps")
    finite = env.depth[np.isfinite(env.depth)]
    depths = np.linspace(0.1, max(float(finite.max()), 1.0), 400)
    plots.plot_profile(out["profile"], depth_profile(site, species, depths), species,
                       f"{site.name}: environment and growth factor against depth")
    plots.plot_environment_maps(out["maps"], env)
    if sim.history:
        plots.plot_history(out["history"], sim.history, species)
    else:
        del out["history"]
    return [ws.rel(p) for p in out.values()]


def write_outputs(ws: Workspace, env, loaded, site, pop, z) -> dict:
    """The simulate stage's files (all but the manifest entry and plots), and their names."""
    import yaml

    from reefcli.formats.environment import ENVIRONMENT_EXR, write_environment
    from reefcli.formats.population import (
        POPULATION_CSV,
        POPULATION_NPZ,
        population_csv,
        write_population,
    )
    from reefcli.simulate.usd_layer import write_simulate_layer

    species = [s for _p, s in loaded]
    ids = [s.id for s in species]
    outputs = {"layer": "layers/simulate.usdc", "population_csv": POPULATION_CSV,
               "population_npz": POPULATION_NPZ, "environment": ENVIRONMENT_EXR,
               "species": [], "site": "inputs/site.yaml"}
    write_environment(ws.path(ENVIRONMENT_EXR), env.channels(), env.pixel_size)
    atomic.write_bytes(ws.path(POPULATION_CSV), population_csv(pop, ids, z))
    write_population(ws.path(POPULATION_NPZ), pop, ids, z)
    for path, sp in loaded:
        ws.copy_input(path, "species", f"{sp.id}.yaml")
        outputs["species"].append(f"inputs/species/{sp.id}.yaml")
    atomic.write_text(ws.path("inputs", "site.yaml"),
                      yaml.safe_dump(site.model_dump(mode="json"), sort_keys=False))
    write_simulate_layer(ws.layer_path("simulate"), species, pop, z, env.depth, env.pixel_size)
    return outputs


def species_figures(pop, ids: list[str], z, wet_m2: float) -> dict:
    out = {}
    for k, sid in enumerate(ids):
        sel = pop.species == k
        out[sid] = {
            "count": int(sel.sum()),
            "cover": float(np.pi * np.sum(pop.radius[sel] ** 2) / wet_m2),
            "median_depth_m": float(np.median(-z[sel])) if sel.any() else None,
            "mean_radius_m": float(pop.radius[sel].mean()) if sel.any() else None,
        }
    return out


def history_figures(history, ids: list[str]) -> list[dict]:
    return [{"step": h.step + 1, "count": h.count, "births": h.births, "deaths": h.deaths,
             "pairs": h.pairs, "cover": float(h.cover.sum()),
             "counts": {ids[k]: int(c) for k, c in enumerate(h.counts)}} for h in history]
