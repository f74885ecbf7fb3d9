"""The pipeline: the stages in order, and one entry that runs a reef through them.

Every stage has the same shape: a module with an ``Args`` dataclass, ``run(args, report) ->
Result`` and its ``summary(data)`` beside it. ``STAGES`` names them in the order data flows
(terrain -> simulate -> decode -> bake -> package); ``render`` and ``sheet`` read a baked
workspace and write pictures. Stage modules load only when a stage is asked for, so
importing this module costs nothing.

``Reef`` is one reef's settings for every stage; ``run_until(reef, "bake", report)`` runs
the stages it needs up to bake. The CLI, the test fixtures and the benchmarks all come in
here.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from reefcli.decode.args import DEFAULT_VARIANTS, UNIQUE_WITHIN_M
from reefcli.report import Reporter, Result

# name -> (module, Args class): the registry of stages, in the order data flows.
_MODULES = {
    "terrain": ("reefcli.terrain.command", "TerrainArgs"),
    "simulate": ("reefcli.simulate.run", "SimulateArgs"),
    "decode": ("reefcli.decode.run", "DecodeArgs"),
    "bake": ("reefcli.bake.run", "BakeArgs"),
    "package": ("reefcli.package.build", "PackageArgs"),
    "animate": ("reefcli.dynamics.animate", "AnimateArgs"),
    "thumbnails": ("reefcli.render.thumbnails", "ThumbnailsArgs"),
    "render": ("reefcli.render.run", "RenderArgs"),
    "sheet": ("reefcli.render.sheet", "SheetArgs"),
    "build": ("reefcli.builder.run", "BuildArgs"),
    "preview": ("reefcli.preview.run", "PreviewArgs"),
}
STAGES = ("terrain", "simulate", "decode", "bake", "package")


@dataclass(frozen=True)
class Stage:
    name: str
    Args: type
    run: Any  # (args, report) -> Result
    summary: Any  # (data) -> str or a rich renderable


# The workspace each stage works on (its Args field), and whether it writes there (an
# exclusive lock) or only reads (shared): reefcli/formats/lock.py.
_WORKSPACE = {"simulate": ("out", True), "decode": ("work", True), "bake": ("work", True),
              "animate": ("work", True), "thumbnails": ("work", True), "build": ("out", True),
              "render": ("work", False), "sheet": ("work", False), "package": ("work", False)}


def stage(name: str) -> Stage:
    """The stage called ``name``, its module loaded; its ``run`` holds the workspace's lock
    while it runs."""
    module_name, args_name = _MODULES[name]
    module = importlib.import_module(module_name)
    run = module.run
    if name in _WORKSPACE:
        field, exclusive = _WORKSPACE[name]

        def run(args, report, _run=module.run):
            from reefcli.formats.lock import workspace_lock

            with workspace_lock(getattr(args, field), exclusive):
                return _run(args, report)

    return Stage(name, getattr(module, args_name), run, module.summary)


def run_stage(name: str, args, report: Reporter) -> Result:
    return stage(name).run(args, report)


@dataclass
class Reef:
    """One reef's settings for every stage of ``STAGES``."""

    work: Path  # the workspace folder
    depth: Path | None = None  # a depth EXR; None: the terrain stage makes one
    preset: str = "fringing"  # terrain
    size: int = 1024
    pixel_size: float | None = None  # terrain's metres per pixel; simulate's fallback
    species: Path | None = None  # simulate: a species folder (None: the bundled set)
    site: str | None = None
    steps: int = 100
    count: int = 10000
    initial: Path | None = None
    channel: str | None = None
    seed: int = 0
    variants: int = DEFAULT_VARIANTS  # decode
    unique: bool = False
    unique_within_m: float = UNIQUE_WITHIN_M  # decode: own meshes near the named views
    # Choose the paper's views on the simulated reef before decode, as `reefcli build` does,
    # so that the individuals near them decode from their own seed. Off, decode reads the
    # views already in WORK/views.json, as the `reefcli decode` command does.
    views: bool = False
    jobs: int = 0  # decode, bake: worker processes (0: one per core)
    plot: bool = False  # simulate, bake: PNG plots; decode: the species sheet
    package: Path | None = None  # package: the folder to write (None: no package)

    @property
    def depth_path(self) -> Path:
        """The depth map simulate reads: the one given, or the terrain stage's beside WORK."""
        if self.depth is not None:
            return Path(self.depth)
        work = Path(self.work)
        return work.with_name(f"{work.name}.depth.exr")


def stage_args(reef: Reef, name: str):
    """The ``Args`` of stage ``name`` for ``reef``."""
    args = stage(name).Args
    work = Path(reef.work)
    if name == "terrain":
        return args(out=reef.depth_path, preset=reef.preset, size=reef.size,
                    pixel_size=reef.pixel_size or 0.5, seed=reef.seed, plot=reef.plot)
    if name == "simulate":
        return args(depth=reef.depth_path, out=work, species_dir=reef.species, site=reef.site,
                    steps=reef.steps, seed=reef.seed, count=reef.count, initial=reef.initial,
                    channel=reef.channel,
                    pixel_size=reef.pixel_size if reef.depth is not None else None,
                    plot=reef.plot)
    if name == "decode":
        return args(work=work, variants=reef.variants, unique=reef.unique, jobs=reef.jobs,
                    sheet=reef.plot, unique_within_m=reef.unique_within_m)
    if name == "bake":
        return args(work=work, jobs=reef.jobs, plot=reef.plot)
    if name == "package":
        return args(work=work, out=reef.package)
    raise KeyError(f"{name} is not one of the pipeline's stages {STAGES}")


def planned(reef: Reef, last: str, first: str | None = None) -> list[str]:
    """The stages ``run_until`` runs: from ``first`` (default: the first the reef needs) to
    ``last``; terrain only without a depth map, package only with a folder to write."""
    names = list(STAGES[STAGES.index(first or STAGES[0]):STAGES.index(last) + 1])
    return [n for n in names
            if not (n == "terrain" and reef.depth is not None)
            and not (n == "package" and reef.package is None)]


def run_until(reef: Reef, last: str, report: Reporter, first: str | None = None
              ) -> dict[str, Result]:
    """Run the reef through the stages of ``planned(reef, last, first)``, in order (with
    ``reef.views``, the views chosen before decode)."""
    out = {}
    for name in planned(reef, last, first):
        if name == "decode" and reef.views:
            from reefcli.render.views import ensure_simulated_views

            ensure_simulated_views(Path(reef.work))
        out[name] = run_stage(name, stage_args(reef, name), report)
    return out


def motion_source(baked, position, yaw_deg: float, radius: float | None = None):
    """The dynamics of a baked reef (reefcli.dynamics.motion.ReefMotion) that a camera at
    ``position`` looking along ``yaw_deg`` sees: the soft parts in a square of ``radius``
    metres (default the dynamics' view radius) around the point that far ahead of it,
    and every fish, seeded by the reef's seed. The render command and the preview get
    their motion here, since a stage never imports another."""
    from reefcli.dynamics.motion import VIEW_RADIUS_M, ReefMotion, reef_seed, view_region

    region = view_region(position, yaw_deg, VIEW_RADIUS_M if radius is None else radius)
    return ReefMotion(baked, region, seed=reef_seed(baked))
