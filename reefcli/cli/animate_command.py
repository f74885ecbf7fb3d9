"""`reefcli animate`: the dynamics as USD time samples (reefcli/dynamics/animate.py)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from reefcli.cli.options import Json, Quiet


def animate(
    work: Annotated[Path, typer.Argument(help="Workspace folder (after bake or build).",
                                         file_okay=False)],
    frames: Annotated[int, typer.Option(help="Frames to write.")] = 48,
    fps: Annotated[float, typer.Option(help="Frames per second.")] = 24.0,
    region: Annotated[str | None, typer.Option(
        help="Where control chains become curves: x0,y0,x1,y1 in metres, or a view's name "
             "[default: the squares every view of views.json looks at].")] = None,
    radius: Annotated[float | None, typer.Option(
        help="Half the side of a view's square, metres [default: 5].")] = None,
    quiet: Quiet = False,
    json: Json = False,
) -> None:
    """Simulate the soft parts and the fish (docs/dynamics.md) and write them into the
    workspace as USD time samples (layers/animate.usdc): fish on their instancers, control
    chains as curves in the region, whole individuals swaying elsewhere. `package` carries
    them."""
    from reefcli.pipeline import stage
    from reefcli.report import Reporter

    animate_stage = stage("animate")
    report = Reporter(quiet, json)
    args = animate_stage.Args(work=work, frames=frames, fps=fps, region=region, radius=radius)
    report.result(animate_stage.run(args, report))
