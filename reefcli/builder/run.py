"""`reefcli build`: a depth map (or the bundled default terrain) and species files in, a
validated USD scene package and thumbnails out, rerunning only what changed.

The stages run in order: terrain (without a depth map), simulate, decode, bake,
thumbnails, package and its validation. Each has a key (reefcli/builder/keys.py) recorded
beside its manifest entry; a stage whose key is unchanged and whose outputs are in place is
skipped. Decode and bake then keep every species whose own inputs did not change, so an
edited species costs that species alone.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from reefcli.builder import warm
from reefcli.builder.keys import hashes, save_hashes
from reefcli.builder.progress import BuildReporter
from reefcli.errors import ReefError
from reefcli.formats.manifest import Workspace, check_out_dir, now_iso
from reefcli.pipeline import run_stage, stage
from reefcli.report import Result

# The bundled default reef: what `reefcli build` with no arguments makes.
DEFAULT_PRESET = "fringing"
DEFAULT_SIZE = 1024
DEFAULT_PIXEL = 0.25
DEFAULT_COUNT = 128_000  # the bundled reef's initial spread (the paper's count)
COUNT = 10_000  # on a depth map of the user's
THUMBNAIL_SIZE = "640x360"


@dataclass
class BuildArgs:
    out: Path = Path("reef")  # the workspace
    depth: Path | None = None  # None: the bundled terrain preset
    species: Path | None = None  # a species folder [default: the bundled set]
    site: str | None = None  # [default: the preset's site without a depth map]
    grammars: Path | None = None  # [default: the bundled grammars]
    package: Path | None = None  # the package folder [default: WORK/package]
    usdz: Path | None = None  # a .usdz file instead of a package folder
    jobs: int = 0
    seed: int = 0
    count: int | None = None  # [default: DEFAULT_COUNT on the bundled terrain, else COUNT]
    steps: int = 100
    region: tuple[float, float, float, float] | None = None
    pixel_size: float | None = None
    channel: str | None = None
    initial: Path | None = None
    max_individuals: int | None = None
    views: bool = True  # thumbnails of the named views
    force: bool = False  # rerun every stage, keep nothing
    preset: str = DEFAULT_PRESET  # the terrain without a depth map
    size: int = DEFAULT_SIZE
    terrain_pixel: float = DEFAULT_PIXEL
    until: str | None = None  # the last stage to run (None: all, up to the package)
    tile_size: float | None = None  # metres; None: tiles only when the estimate asks
    scheduler: str | None = None  # local[:N] or tcp://HOST:PORT (None: this process)


@dataclass
class _Step:
    name: str
    ran: bool = False
    seconds: float = 0.0
    species: list | None = None


def run(args: BuildArgs, report) -> Result:
    report = report if isinstance(report, BuildReporter) else _adopt(report)
    t0 = time.perf_counter()
    work = Path(args.out)
    check_out_dir(work)
    names = ["terrain"] * (args.depth is None) + ["simulate", "decode", "bake"] \
        + ["thumbnails"] * args.views + ["package"]
    if args.until is not None:
        if args.until not in names:
            raise ReefError(f"--until {args.until!r}: expected one of {', '.join(names)}")
        names = names[:names.index(args.until) + 1]
    if args.scheduler is not None:
        from reefcli.builder.cluster import parse_scheduler

        parse_scheduler(args.scheduler)
    steps: dict[str, _Step] = {}
    warming = warm.start()
    try:
        with report.build(len(names)) as starting:
            i = 0
            while i < len(names):
                name = names[i]
                if name == "simulate":
                    names = _tiled_names(args, work, names, report)
                if name == "decode":
                    warm.finish(warming)
                starting(name)
                t = time.perf_counter()
                tiled = args.tile_size is not None and name in TILED_STEPS
                steps[name] = (TILED_STEPS if tiled else STEPS)[name](args, work, report)
                steps[name].seconds = time.perf_counter() - t
                report.stage_done()
                i += 1
        from reefcli.builder.recorded import record_args

        record_args(work, args)
    finally:
        import sys

        if "reefcli.builder.tiled_stages" in sys.modules:
            sys.modules["reefcli.builder.tiled_stages"].close_runner()
        if warming is not None and warming.poll() is None:
            warming.kill()
            warming.wait()
        save_hashes(Workspace(work))
    return Result(_summary_data(args, work, steps, time.perf_counter() - t0), summary)


def _adopt(report) -> BuildReporter:
    return BuildReporter(getattr(report, "quiet", False), getattr(report, "as_json", False))


def _unchanged(ws: Workspace, name: str, key: str, force: bool, *outputs: Path) -> bool:
    """Whether stage ``name`` may be skipped: same key, and its files still the ones it
    recorded (a build killed after a stage wrote its files but before it recorded itself
    reruns that stage, rather than stopping at the next one). The check hashes through the
    build's own cache, so a build with nothing to do still reads nothing."""
    from reefcli.formats.consistency import mismatches

    entry = ws.manifest().get("stages", {}).get(name) if ws.exists() else None
    return (not force and entry is not None and entry.get("build_key") == key
            and all(Path(p).exists() for p in outputs)
            and not mismatches(ws.root, name, entry, hashes(ws).sha256))


# -- the stages ---------------------------------------------------------------------------------
def _depth(args: BuildArgs, work: Path) -> Path:
    return Path(args.depth) if args.depth is not None else work / "inputs" / "depth.exr"


def _terrain(args: BuildArgs, work: Path, report) -> _Step:
    from reefcli.builder.keys import terrain_key

    ws = Workspace(work)
    key = terrain_key(args.preset, args.size, args.terrain_pixel, args.seed)
    depth = _depth(args, work)
    step = _Step("terrain")
    if _unchanged(ws, "terrain", key, args.force, depth) and \
            ws.manifest()["stages"]["terrain"]["written"] == hashes(ws).sha256(depth):
        return step
    from reefcli.formats.lock import begin_workspace

    begin_workspace(work)  # its lock and manifest before the depth map, its first file
    terrain = stage("terrain")
    data = terrain.run(terrain.Args(out=depth, preset=args.preset, size=args.size,
                                    pixel_size=args.terrain_pixel, seed=args.seed),
                       report).data
    ws.record("terrain", {"started": now_iso(), "parameters": {
        "preset": args.preset, "size": args.size, "pixel_size_m": args.terrain_pixel},
        "seed": args.seed, "outputs": {"depth": ws.rel(depth)},
        "written": hashes(ws).sha256(depth), "build_key": key, "stats": data})
    step.ran = True
    return step


def _simulate_args(args: BuildArgs, work: Path):
    site = args.site if args.site is not None or args.depth is not None else args.preset
    count = args.count if args.count is not None else (
        DEFAULT_COUNT if args.depth is None else COUNT)
    from reefcli.simulate.args import SimulateArgs

    return SimulateArgs(
        depth=_depth(args, work), out=work, species_dir=args.species, site=site,
        steps=args.steps, seed=args.seed, count=count, initial=args.initial,
        channel=args.channel, pixel_size=args.pixel_size, region=args.region,
        max_individuals=args.max_individuals)


def _simulate(args: BuildArgs, work: Path, report) -> _Step:
    from reefcli.simulate.args import fingerprint

    ws = Workspace(work)
    sim_args = _simulate_args(args, work)
    key = fingerprint(sim_args)
    step = _Step("simulate")
    if _unchanged(ws, "simulate", key, args.force, work / "population.npz"):
        _refresh_species(ws, args.species)  # edits to later stages' sections only
        return step
    run_stage("simulate", sim_args, report)
    ws.annotate("simulate", build_key=key)
    step.ran = True
    return step


def _refresh_species(ws: Workspace, folder: Path | None) -> None:
    """The workspace's copies of the species files, brought up to date with the user's
    (simulate made them; an edit to a shape or skin section reaches decode and bake
    through them without a new simulation)."""
    from reefcli.species.load import load_species_dir

    sha = hashes(ws).sha256
    for path, sp in load_species_dir(folder):
        copy = ws.path("inputs", "species", f"{sp.id}.yaml")
        if not copy.is_file() or sha(copy) != sha(path):
            ws.copy_input(path, "species", f"{sp.id}.yaml")


def _workspace_species(ws: Workspace) -> list:
    from reefcli.species.load import load_species_dir

    return [sp for _p, sp in load_species_dir(ws.path("inputs", "species"))]


def _grammars(args: BuildArgs) -> Path:
    from reefcli.data import data_dir

    return Path(args.grammars) if args.grammars is not None else data_dir("grammars")


def _decode(args: BuildArgs, work: Path, report) -> _Step:
    from reefcli.builder.keys import decode_key
    from reefcli.decode.args import DecodeArgs
    from reefcli.render.views import ensure_simulated_views

    ws = Workspace(work)
    ensure_simulated_views(work)  # decode gives the individuals near the views their own
    grammars = _grammars(args)
    dargs = DecodeArgs(work=work, jobs=args.jobs, grammars=grammars, reuse=not args.force)
    variants = None if dargs.unique else dargs.variants
    key = decode_key(ws, _workspace_species(ws), grammars, variants, dargs.unique)
    step = _Step("decode", species=[])
    if _unchanged(ws, "decode", key, args.force, work / "decode.npz"):
        return step
    data = run_stage("decode", dargs, report).data
    ws.annotate("decode", build_key=key)
    step.ran, step.species = True, data["decoded"]
    return step


def _bake(args: BuildArgs, work: Path, report) -> _Step:
    from reefcli.builder.keys import bake_key

    ws = Workspace(work)
    key = bake_key(ws, _workspace_species(ws))
    step = _Step("bake", species=[])
    if _unchanged(ws, "bake", key, args.force, work / "bake" / "batches.npz"):
        return step
    from reefcli.bake.args import BakeArgs

    data = run_stage("bake", BakeArgs(work=work, jobs=args.jobs, reuse=not args.force),
                     report).data
    ws.annotate("bake", build_key=key)
    step.ran, step.species = True, data["baked"]
    return step


def _thumbnails(args: BuildArgs, work: Path, report) -> _Step:
    from reefcli.builder.keys import thumbnails_key
    from reefcli.data import data_dir

    ws = Workspace(work)
    key = thumbnails_key(ws, data_dir("shaders"), THUMBNAIL_SIZE)
    step = _Step("thumbnails")
    if _unchanged(ws, "thumbnails", key, args.force, work / "thumbnails"):
        return step
    thumbs = stage("thumbnails")
    data = thumbs.run(thumbs.Args(work=work, size=THUMBNAIL_SIZE), report).data
    key = thumbnails_key(ws, data_dir("shaders"), THUMBNAIL_SIZE)  # views.json may be new
    ws.record("thumbnails", {"finished": now_iso(), "outputs": {
        name: ws.rel(Path(p)) for name, p in data["views"].items()}, "build_key": key,
        "stats": data["frames"]})
    step.ran = True
    return step


def _target(args: BuildArgs, work: Path) -> Path:
    if args.usdz is not None:
        return Path(args.usdz)
    return Path(args.package) if args.package is not None else work / "package"


def _package(args: BuildArgs, work: Path, report) -> _Step:
    from reefcli.builder.keys import package_key

    ws = Workspace(work)
    target = _target(args, work)
    key = package_key(ws, target, args.usdz is not None)
    step = _Step("package")
    if _unchanged(ws, "package", key, args.force, target):
        return step

    package = stage("package")
    pargs = package.Args(work=work, out=None if args.usdz else target, usdz=args.usdz)
    data = package.run(pargs, report).data
    ws.record("package", {"finished": now_iso(), "outputs": {"package": str(target)},
                          "build_key": key, "stats": {
                              k: data[k] for k in ("bytes", "prototypes", "triangles",
                                                   "tip_instances", "individuals")},
                          "validation": validated(target)})
    step.ran = True
    return step


def _tiled_names(args: BuildArgs, work: Path, names: list[str], report) -> list[str]:
    """The stages left once simulate knows whether the map is tiled: a tiled build runs
    simulate, then each tile's decode, bake and package ("tiles"), then the package's root."""
    from reefcli.builder import tiled

    tile_m = tiled.decide(args, _simulate_args(args, work), report)
    if tile_m is None:
        if args.scheduler is not None:
            report.warn(f"--scheduler {args.scheduler}: the map is one tile (its estimate fits "
                        f"one machine), so the build runs here; give --tile-size to tile it")
        return names
    args.tile_size = tile_m
    if args.views:
        report.info("a tiled build writes no thumbnails: render a tile's views with "
                    "`reefcli render WORK/tiles/<tile> --view NAME`")
    out = [*names[:names.index("simulate")], "simulate", "tiles", "package"]
    if args.until is not None:
        last = {"decode": "tiles", "bake": "tiles", "thumbnails": "tiles"}.get(args.until,
                                                                                args.until)
        out = out[:out.index(last) + 1]
    report.set_stages(len(out))
    return out


def _simulate_or_tiles(args: BuildArgs, work: Path, report) -> _Step:
    if args.tile_size is None:
        return _simulate(args, work, report)
    from reefcli.builder import tiled_stages

    return tiled_stages.simulate(args, work, report)


def _tiles_step(args, work, report):
    from reefcli.builder import tiled_stages

    return tiled_stages.tiles(args, work, report)


def _tiled_package(args, work, report):
    from reefcli.builder import tiled_stages

    return tiled_stages.package(args, work, report)


def validated(target: Path) -> dict:
    """Validate a written package: its figures for the manifest, or the first error."""
    from reefcli.package.validate import validate

    problems, validators = validate(target)
    errors = [p for p in problems if p.severity == "error"]
    if errors:
        raise ReefError(f"{target}: the package fails validation with {len(errors)} errors; "
                        f"the first: {errors[0].line()}")
    return {"validators": len(validators), "warnings": len(problems)}


STEPS = {"terrain": _terrain, "simulate": _simulate_or_tiles, "decode": _decode, "bake": _bake,
         "thumbnails": _thumbnails, "package": _package}
TILED_STEPS = {"tiles": _tiles_step, "package": _tiled_package}


def _summary_data(args: BuildArgs, work: Path, steps: dict, seconds: float) -> dict:
    from reefcli.builder.figures import reef_figures

    ran = [s.name for s in steps.values() if s.ran]
    data = {"workspace": str(work),
            "package": str(_target(args, work)) if "package" in steps else None,
            "nothing_changed": not ran, "seconds": seconds,
            "stages": {s.name: {"ran": s.ran, "seconds": s.seconds,
                                **({"species": s.species} if s.species is not None else {})}
                       for s in steps.values()},
            **reef_figures(Workspace(work))}
    if "thumbnails" in steps:
        data["thumbnails"] = str(work / "thumbnails")
    return data


def summary(data: dict):
    from reefcli.builder.figures import summary_table

    return summary_table(data)
