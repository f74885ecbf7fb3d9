"""`reefcli build`: the tool's main command (reefcli/builder/run.py does the work)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from reefcli.cli.options import (
    Channel,
    Initial,
    Jobs,
    Json,
    MaxIndividuals,
    PixelSize,
    Quiet,
    Region,
    Seed,
    Site,
    SpeciesDir,
    Steps,
    parse_region,
)


def build(
    depth: Annotated[Path | None, typer.Argument(
        help="Depth map: OpenEXR, metres below the surface [default: the bundled fringing "
             "reef, 256 m at 0.25 m].", dir_okay=False)] = None,
    species: SpeciesDir = None,
    site: Site = None,
    out: Annotated[Path, typer.Option("--out", "-o", help="Workspace folder.",
                                      file_okay=False)] = Path("reef"),
    package: Annotated[Path | None, typer.Option(
        help="Package folder to write [default: WORK/package].", file_okay=False)] = None,
    usdz: Annotated[Path | None, typer.Option(
        help="Write one .usdz file instead of a package folder.", dir_okay=False)] = None,
    grammars: Annotated[Path | None, typer.Option(
        help="Folder of .grammar files [default: the bundled grammars].", file_okay=False)]
    = None,
    jobs: Jobs = 0,
    seed: Seed = 0,
    count: Annotated[int | None, typer.Option(
        help="Initial individuals, spread at random [default: 128000 on the bundled reef, "
             "10000 on a depth map of yours].", min=0)] = None,
    steps: Steps = 100,
    initial: Initial = None,
    channel: Channel = None,
    pixel_size: PixelSize = None,
    region: Region = None,
    max_individuals: MaxIndividuals = None,
    views: Annotated[bool, typer.Option(
        "--views/--no-views", help="Write 640x360 thumbnails of the named views to "
                                   "WORK/thumbnails/.")] = True,
    force: Annotated[bool, typer.Option(
        help="Rerun every stage from scratch, keeping nothing of an earlier build.")] = False,
    until: Annotated[str | None, typer.Option(
        help="Stop after this stage (terrain, simulate, decode, bake, thumbnails) "
             "[default: build everything, up to the package].")] = None,
    tile_size: Annotated[float | None, typer.Option(
        help="Cut the map into square tiles this many metres across (at least 256), each "
             "simulated beside its neighbours and packaged as a payload of its own "
             "[default: tiles only when the capacity estimate passes 2,000,000 "
             "individuals].", min=256, max=1e6)] = None,
    scheduler: Annotated[str | None, typer.Option(
        help="Run a tiled build's tasks on a Dask cluster: local (one worker per core), "
             "local:N, or tcp://HOST:PORT (docs/cluster.md) [default: this process].")]
    = None,
    quiet: Quiet = False,
    json: Json = False,
) -> None:
    """Build a whole reef: terrain (without a depth map), simulate, decode, bake, thumbnails
    and a validated USD package, rerunning only what an edit changed."""
    from reefcli.builder.progress import BuildReporter
    from reefcli.pipeline import stage

    if package is not None and usdz is not None:
        raise typer.BadParameter("give either --package DIR or --usdz FILE, not both")
    build = stage("build")
    report = BuildReporter(quiet, json)
    args = build.Args(out=out, depth=depth, species=species, site=site, grammars=grammars,
                      package=package, usdz=usdz, jobs=jobs, seed=seed, count=count,
                      steps=steps, region=parse_region(region), pixel_size=pixel_size,
                      channel=channel, initial=initial, max_individuals=max_individuals,
                      views=views, force=force, until=until, tile_size=tile_size,
                      scheduler=scheduler)
    report.result(build.run(args, report))
