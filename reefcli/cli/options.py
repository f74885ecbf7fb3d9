"""Options several commands share, declared once."""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer

from reefcli.data import bundled_site_names
from reefcli.terrain.presets import preset_names

Quiet = Annotated[bool, typer.Option("--quiet", "-q", help="Print nothing but errors.")]
Json = Annotated[bool, typer.Option("--json", help="Print a JSON summary on stdout.")]
# Seeds go into numpy's SeedSequence with the individual's id, and into int64 fields of the
# manifest and the files; 2^63 and over would wrap or overflow there.
Seed = Annotated[int, typer.Option(help="Seed of every random choice.", min=0, max=2**63 - 1)]
Jobs = Annotated[int, typer.Option(help="Worker processes [default: one per core].", min=0)]
SpeciesDir = Annotated[Path | None, typer.Option(
    help="Folder of species .yaml files [default: the bundled set].", file_okay=False)]
Site = Annotated[str | None, typer.Option(
    help=f"Site file (.yaml) or a bundled site name ({', '.join(bundled_site_names())}) "
         "[default: built-in defaults].")]
Steps = Annotated[int, typer.Option(help="Growth steps to run.", min=0, max=100000)]
Initial = Annotated[Path | None, typer.Option(
    help="CSV of initial individuals (x,y,species[,radius][,age]) instead of --count.",
    dir_okay=False)]
Channel = Annotated[str | None, typer.Option(
    help="EXR channel holding depth [default: depth, Z, Y or R].")]
PixelSize = Annotated[float | None, typer.Option(
    help="Metres per pixel: the map's, when neither its EXR header nor the site file says; "
         "otherwise the map is resampled to it.")]
Region = Annotated[str | None, typer.Option(
    help="Crop the depth map to X0,Y0,X1,Y1 (metres in the map's frame: x east, y north "
         "from its south-west corner).")]
MaxIndividuals = Annotated[int | None, typer.Option(
    help="Refuse to simulate when the population is estimated to grow past this [default: "
         "what fits in half of this machine's memory].", min=1)]

Preset = StrEnum("Preset", {name: name for name in preset_names()})


def parse_region(text: str | None):
    """--region, parsed where it enters (an error names the option)."""
    if text is None:
        return None
    from reefcli.simulate.depth_input import parse_region

    return parse_region(text)
