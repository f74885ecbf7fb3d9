"""reefcli's commands. Each body imports its stage only when run, so --help is instant."""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer

from reefcli.cli.animate_command import animate
from reefcli.cli.build_command import build
from reefcli.cli.guard import guarded
from reefcli.cli.options import (
    Channel,
    Initial,
    Jobs,
    Json,
    MaxIndividuals,
    PixelSize,
    Preset,
    Quiet,
    Region,
    Seed,
    Site,
    SpeciesDir,
    Steps,
    parse_region,
)
from reefcli.pipeline import motion_source, stage
from reefcli.report import Reporter

app = typer.Typer(
    name="reefcli", no_args_is_help=True, add_completion=False,
    pretty_exceptions_enable=False, rich_markup_mode=None,
    help="Offline coral-reef authoring: simulate a living reef on a depth map, decode, bake, "
         "render and package it as USD.")

# The main command first: `reefcli --help` lists the commands in this order.
app.command(name="build")(guarded(build))
app.command(name="animate")(guarded(animate))


class SchemaName(StrEnum):
    species = "species"
    site = "site"


def _version(value: bool) -> None:
    if value:
        from reefcli.cli.versions import version_text

        typer.echo(version_text())
        raise typer.Exit()


@app.callback()
def _main(version: Annotated[bool, typer.Option("--version", callback=_version,
                                                is_eager=True,
                                                help="Show the version, and those of the "
                                                     "libraries it runs on.")]
          = False) -> None:
    pass


@app.command()
@guarded
def terrain(
    out: Annotated[Path, typer.Option("-o", "--out", help="Depth map to write (.exr).",
                                      dir_okay=False)],
    preset: Annotated[Preset, typer.Option(help="Kind of reef.")] = Preset.fringing,
    size: Annotated[int, typer.Option(help="Pixels per side (16 to 8192).")] = 1024,
    pixel_size: Annotated[float, typer.Option(help="Metres per pixel.", min=0.01, max=100.0)]
    = 0.5,
    seed: Seed = 0,
    plot: Annotated[bool, typer.Option(help="Also write a shaded PNG beside the EXR.")] = False,
    quiet: Quiet = False,
    json: Json = False,
) -> None:
    """Make a plausible reef bathymetry as a depth EXR (the bundled default input)."""
    terrain = stage("terrain")
    report = Reporter(quiet, json)
    report.result(terrain.run(terrain.Args(out=out, preset=preset.value, size=size,
                                           pixel_size=pixel_size, seed=seed, plot=plot),
                              report))


@app.command()
@guarded
def simulate(
    depth: Annotated[Path, typer.Argument(help="Depth map: OpenEXR, metres below the surface.",
                                          dir_okay=False)],
    out: Annotated[Path, typer.Option("--out", "-o", help="Workspace folder to write.",
                                      file_okay=False)],
    species: SpeciesDir = None,
    site: Site = None,
    steps: Steps = 100,
    seed: Seed = 0,
    count: Annotated[int, typer.Option(help="Initial individuals, spread at random.", min=0)]
    = 10000,
    initial: Initial = None,
    channel: Channel = None,
    pixel_size: PixelSize = None,
    region: Region = None,
    max_individuals: MaxIndividuals = None,
    plot: Annotated[bool, typer.Option(help="Write PNG plots to WORK/plots/.")] = False,
    quiet: Quiet = False,
    json: Json = False,
) -> None:
    """Run the ecosystem model (waves, light, competition, aging, recruitment) into a
    workspace: population CSV, environment EXR, and a USD layer."""
    simulate = stage("simulate")
    report = Reporter(quiet, json)
    args = simulate.Args(depth=depth, out=out, species_dir=species, site=site, steps=steps,
                         seed=seed, count=count, initial=initial, channel=channel,
                         pixel_size=pixel_size, plot=plot, region=parse_region(region),
                         max_individuals=max_individuals)
    report.result(simulate.run(args, report))


@app.command()
@guarded
def decode(
    work: Annotated[Path, typer.Argument(help="Workspace folder (after simulate).",
                                         file_okay=False)],
    species: Annotated[list[str] | None, typer.Option(
        help="Decode only these species (repeatable); others keep their earlier decode.")]
    = None,
    variants: Annotated[int, typer.Option(
        help="Prototype variants per species (fewer when it has fewer individuals).", min=1)]
    = 256,
    unique: Annotated[bool, typer.Option(
        help="Give every individual its own mesh (overrides --variants).")] = False,
    unique_within: Annotated[float, typer.Option(
        help="Individuals within this many metres of a named view (WORK/views.json) get "
             "meshes of their own, so no clone stands near the eye; 0: none.", min=0,
        max=10000)] = 15.0,
    jobs: Jobs = 0,
    sheet: Annotated[bool, typer.Option(
        help="Also write a contact sheet of the species to WORK/plots/species_sheet.png.")]
    = False,
    quiet: Quiet = False,
    json: Json = False,
) -> None:
    """Decode every individual's species grammar into a watertight base mesh, control
    chains and tip anchors (the CPU rough level)."""
    decode = stage("decode")
    report = Reporter(quiet, json)
    args = decode.Args(work=work, species=species or None, variants=variants, unique=unique,
                       unique_within_m=unique_within, jobs=jobs, sheet=sheet)
    report.result(decode.run(args, report))


@app.command()
@guarded
def bake(
    work: Annotated[Path, typer.Argument(help="Workspace folder (after decode).",
                                         file_okay=False)],
    species: Annotated[list[str] | None, typer.Option(
        help="Re-bake only these species' maps and tips (repeatable); others keep their "
             "earlier bake.")] = None,
    jobs: Jobs = 0,
    plot: Annotated[bool, typer.Option(
        help="Also write PNG sheets of the maps and tips to WORK/plots/.")] = False,
    quiet: Quiet = False,
    json: Json = False,
) -> None:
    """Bake the cluster-shared detail: per species parameter and albedo maps, the tip atlas,
    every tip instance, draw batches, and a USD layer with materials and tip instancers."""
    bake = stage("bake")
    report = Reporter(quiet, json)
    report.result(bake.run(bake.Args(work=work, species=species or None, jobs=jobs, plot=plot),
                           report))


class Detail(StrEnum):
    base = "base"
    baked = "baked"


@app.command()
@guarded
def package(
    work: Annotated[Path, typer.Argument(help="Workspace folder (after bake).",
                                         file_okay=False)],
    out: Annotated[Path | None, typer.Option(
        "--out", "-o", help="Package folder to write (replaces an earlier package there).",
        file_okay=False)] = None,
    usdz: Annotated[Path | None, typer.Option(
        help="Write one .usdz file instead of a folder.", dir_okay=False)] = None,
    detail: Annotated[Detail, typer.Option(
        help="Prototype geometry: the base meshes (displaced by the material), or baked: "
             "expanded and displaced on the GPU, for tools that ignore displacement.")]
    = Detail.base,
    lod: Annotated[int, typer.Option(help="Tip atlas LOD of the tip meshes (0 = finest).",
                                     min=0)] = 0,
    level: Annotated[int, typer.Option(
        help="Tessellation level of --detail baked (each triangle becomes level^2).",
        min=1, max=64)] = 4,
    quiet: Quiet = False,
    json: Json = False,
) -> None:
    """Write a self-contained USD scene package of the reef (root .usda, .usdc layers,
    prototypes as payloads, textures inside) for Houdini, Blender, Omniverse or a game
    engine."""
    package = stage("package")
    report = Reporter(quiet, json)
    args = package.Args(work=work, out=out, usdz=usdz, detail=detail.value, lod=lod,
                        level=level)
    report.result(package.run(args, report))


@app.command()
@guarded
def validate(
    package: Annotated[Path, typer.Argument(
        help="Package folder, its root layer, or a .usdz file.")],
    quiet: Quiet = False,
    json: Json = False,
) -> None:
    """Run every UsdValidation validator of usd-core and reefcli's geometry and asset checks
    on a package; print each problem with its prim path; exit 2 when there are errors."""
    from reefcli.package.validate import validate as run_validators

    report = Reporter(quiet, json)
    problems, names = run_validators(package)
    errors = [p for p in problems if p.severity == "error"]
    if not json:
        for p in problems:
            typer.echo(p.line(), err=p.severity == "error")
    report.summary({"package": str(package), "validators": names,
                    "errors": len(errors), "warnings": len(problems) - len(errors),
                    "problems": [vars(p) for p in problems]},
                   lambda d: f"{len(d['validators'])} validators: {d['errors']} errors, "
                             f"{d['warnings']} warnings in {d['package']}")
    if errors:
        raise typer.Exit(2)


@app.command()
@guarded
def render(
    work: Annotated[Path, typer.Argument(help="Workspace folder (after bake).",
                                         file_okay=False)],
    view: Annotated[str | None, typer.Option(
        help="A named view of WORK/views.json (seabed-1, seabed-2, clownfish, floating, or "
             "your own) [default: seabed-1].")] = None,
    camera: Annotated[str | None, typer.Option(
        help="Camera as x,y,z,yaw,pitch[,fov]: metres, degrees (yaw from +x towards +y, "
             "pitch above the horizon, vertical fov).")] = None,
    size: Annotated[str, typer.Option(help="Image size, WIDTHxHEIGHT.")] = "1920x1080",
    out: Annotated[Path, typer.Option("--out", "-o", help="PNG (or with --frames, GIF) to "
                                      "write.", dir_okay=False)] = Path("frame.png"),
    stats: Annotated[Path | None, typer.Option(
        help="Also write the frame's statistics (primitives, batches, tips per LOD, "
             "impostors, CPU and GPU time) as JSON.", dir_okay=False)] = None,
    ids: Annotated[Path | None, typer.Option(
        help="Also write the species-ID pass: an EXR with the channels species (index into "
             "the legend; -1 seabed, -2 open water) and individual (population row; -1 "
             "none), and the legend as FILE.json beside it.", dir_okay=False)] = None,
    time: Annotated[float, typer.Option("--time", help="Animation time, seconds.", min=0.0)]
    = 0.0,
    frames: Annotated[int, typer.Option(
        help="Frames to render from --time on, 1/--fps apart: a .gif --out is one animated "
             "GIF, a .png --out numbered PNGs beside it (NAME-0000.png ...).")] = 1,
    fps: Annotated[float, typer.Option(help="Frames per second of --frames.")] = 12.0,
    dynamics: Annotated[bool, typer.Option(
        "--dynamics/--no-dynamics",
        help="Simulate the soft parts the camera sees and the fish from t = 0 to --time "
             "(docs/dynamics.md); off: the reef still, tips swaying in the shader.")] = True,
    no_expand: Annotated[bool, typer.Option(
        "--no-expand", help="Base meshes only: no tessellation, skin or tips.")] = False,
    wireframe: Annotated[bool, typer.Option(help="Draw triangle edges.")] = False,
    lod_colors: Annotated[bool, typer.Option(
        help="Colour by level of detail (tessellation factor, tip LOD, impostor).")] = False,
    shadows: Annotated[bool, typer.Option(
        "--shadows/--no-shadows", help="The sun's shadows, cast by the colonies near the "
        "camera (docs/render.md).")] = True,
    contact: Annotated[bool, typer.Option(
        "--contact/--no-contact", help="The dark ring where each colony meets the bed "
        "(contact occlusion).")] = True,
    quiet: Quiet = False,
    json: Json = False,
) -> None:
    """Render one frame of the reef headless (EGL) to PNG: the GPU fine level (tessellation,
    skin, tips, impostors), seabed and underwater look. A tiled workspace is read only
    where the camera sees it."""
    render = stage("render")
    report = Reporter(quiet, json)
    args = render.Args(work=work, out=out, view=view, camera=camera, size=size, stats=stats,
                       ids=ids, time=time, no_expand=no_expand, wireframe=wireframe,
                       lod_colors=lod_colors, shadows=shadows, contact=contact,
                       frames=frames, fps=fps,
                       motion=motion_source if dynamics else None)
    report.result(render.run(args, report))


@app.command()
@guarded
def preview(
    work: Annotated[Path, typer.Argument(help="Workspace folder (after bake or build).",
                                         file_okay=False)],
    view: Annotated[str | None, typer.Option(
        help="The named view to start at [default: seabed-1].")] = None,
    size: Annotated[str, typer.Option(help="Window size, WIDTHxHEIGHT.")] = "1280x720",
    fullscreen: Annotated[bool, typer.Option(help="Fill the screen.")] = False,
    watch: Annotated[bool, typer.Option(
        help="Follow edits: shaders recompile, an edited species or grammar is rebuilt "
             "(decode and bake of that species) and swapped in.")] = False,
    species: Annotated[Path | None, typer.Option(
        help="The species folder --watch follows [default: the bundled species].",
        file_okay=False)] = None,
    grammars: Annotated[Path | None, typer.Option(
        help="The grammar folder --watch follows [default: the bundled grammars].",
        file_okay=False)] = None,
    shaders: Annotated[Path | None, typer.Option(
        help="Read the GL programs from this folder (a copy of shaders/ to edit) "
             "[default: the bundled shaders].", file_okay=False)] = None,
    script: Annotated[Path | None, typer.Option(
        help="Drive the window from a file of timed actions (docs/preview.md).",
        dir_okay=False)] = None,
    unique_within: Annotated[float | None, typer.Option(
        help="Where the camera comes to rest, individuals within this many metres that "
             "share a mesh get their own, decoded in the background; 0: off [default: "
             "the workspace's decode --unique-within].", min=0.0, max=200.0)] = None,
    quiet: Quiet = False,
    json: Json = False,
) -> None:
    """Open the live swim-through window: the reef as `reefcli render` draws it, with a
    HUD, picking, toggles and (with --watch) live edits. Press H in it for the keys. A
    tiled workspace loads its tiles as the camera comes near."""
    preview = stage("preview")
    report = Reporter(quiet, json)
    args = preview.Args(work=work, view=view, size=size, fullscreen=fullscreen, watch=watch,
                        species=species, grammars=grammars, shaders=shaders, script=script,
                        unique_within_m=unique_within)
    report.result(preview.run(args, report))


@app.command()
@guarded
def sheet(
    work: Annotated[Path, typer.Argument(help="Workspace folder (after bake).",
                                         file_okay=False)],
    out: Annotated[Path, typer.Option("--out", "-o", help="PNG to write.", dir_okay=False)]
    = Path("sheet.png"),
    cell: Annotated[int, typer.Option(help="Pixels per picture.", min=64, max=2048)] = 320,
    quiet: Quiet = False,
    json: Json = False,
) -> None:
    """The paper's Fig. 12 for every species: base mesh and tips (wireframe) | with the GPU
    details (wireframe) | shaded and textured."""
    sheet = stage("sheet")
    report = Reporter(quiet, json)
    report.result(sheet.run(sheet.Args(work=work, out=out, cell=cell), report))


@app.command()
@guarded
def schema(
    name: Annotated[SchemaName, typer.Argument(help="Which file format.")],
    quiet: Quiet = False,
    json: Json = False,
) -> None:
    """Print the JSON Schema of species or site files (for editor completion and checks)."""
    import json as _json

    from reefcli.schemas import json_schema

    typer.echo(_json.dumps(json_schema(name.value), indent=2))


@app.command()
@guarded
def info(
    work: Annotated[Path, typer.Argument(help="Workspace folder.", file_okay=False)],
    quiet: Quiet = False,
    json: Json = False,
) -> None:
    """Show what has run in a workspace: stages, inputs, outputs and key figures."""
    from reefcli.formats.info import describe

    report = Reporter(quiet, json)
    data, text = describe(work)
    report.summary(data, lambda _d: text)


def _one_line_warnings() -> None:
    """Warnings as one line each, without the library's source line under them: a user
    reads "warning: overflow in multiply (reefcli/simulate/model.py:88)", not numpy's
    internals. REEFCLI_DEBUG=1 keeps Python's own format."""
    import os
    import warnings

    if os.environ.get("REEFCLI_DEBUG"):
        return

    def show(message, category, filename, lineno, file=None, line=None):
        import sys

        where = filename.split("site-packages/")[-1].split("/reefcli/")[-1]
        print(f"warning: {message} ({where}:{lineno})", file=file or sys.stderr)

    warnings.showwarning = show


def main() -> None:
    _one_line_warnings()
    app()
