"""`reefcli preview WORK`: open the window and run the session until it is closed.

Everything the session needs is checked before the window opens: the workspace, the size,
the script (file:line errors), the folders, and that there is a display at all (without one
the command says so and points to `reefcli render`, exit 2).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from reefcli.errors import ReefError
from reefcli.report import Reporter, Result

DEFAULT_SIZE = "1280x720"


@dataclass
class PreviewArgs:
    work: Path
    view: str | None = None
    size: str = DEFAULT_SIZE
    fullscreen: bool = False
    watch: bool = False
    species: Path | None = None  # the folder --watch follows [default: the bundled species]
    grammars: Path | None = None
    shaders: Path | None = None  # programs read from here [default: the bundled shaders]
    script: Path | None = None
    unique_within_m: float | None = None  # own meshes near the camera (None: the decode's)


def check(args: PreviewArgs) -> tuple[tuple[int, int], list]:
    from reefcli.preview.keys import known_keys
    from reefcli.preview.script import parse_script
    from reefcli.render.run import parse_size

    size = parse_size(args.size)
    work = Path(args.work)
    from reefcli.render.tiles import TileIndex

    tiles = TileIndex.of_workspace(work)
    if tiles is not None:
        if args.watch:
            raise ReefError(f"--watch: {work} is a tiled workspace, which `reefcli build` "
                            f"rebuilds tile by tile; preview one tile's workspace, "
                            f"{work}/tiles/<tile>, to edit it live")
        missing = [t.name for t in tiles.tiles if not (t.folder / "bake" / "batches.npz")
                   .is_file()]
        if missing:
            raise ReefError(f"{work}: tile {missing[0]} of this tiled workspace is not baked "
                            f"({len(missing)} of {len(tiles)} tiles); run `reefcli build "
                            f"--out {work}` again")
    elif not (work / "bake" / "batches.npz").is_file():
        raise ReefError(f"{work}: not a baked workspace (no bake/batches.npz); run "
                        f"`reefcli build --out {work}` first")
    for name in ("species", "grammars", "shaders"):
        folder = getattr(args, name)
        if folder is not None and not Path(folder).is_dir():
            raise ReefError(f"--{name} {folder}: no such folder")
    if args.shaders is not None and not any(Path(args.shaders).glob("*.glsl")):
        raise ReefError(f"--shaders {args.shaders}: no .glsl programs in it (copy the "
                        f"bundled shaders/ folder and edit the copy)")
    actions = parse_script(args.script, known_keys()) if args.script is not None else []
    return size, actions


def run(args: PreviewArgs, report: Reporter) -> Result:
    from reefcli.preview.script import ScriptPlayer
    from reefcli.preview.window import NoDisplay, Window, display_problem

    size, actions = check(args)
    problem = display_problem()
    if problem:
        raise NoDisplay(f"{problem}: the preview needs a window; `reefcli render "
                        f"{args.work} --view NAME` writes stills without one")
    t0 = time.perf_counter()
    try:
        window = Window.open(size, args.fullscreen, f"reefcli preview: {args.work}")
    except NoDisplay as exc:
        raise NoDisplay(f"{exc}: the preview needs a window; `reefcli render {args.work} "
                        f"--view NAME` writes stills without one") from None
    session = None
    try:
        from reefcli.preview.session import Session

        session = Session(args, window, report, started=t0)
        data = session.run(ScriptPlayer(actions) if actions else None)
    except KeyboardInterrupt:  # Ctrl+C while the reef loads: the window closes, exit 0
        if session is not None:
            session.close()
        data = {"frames": 0, "first_frame_s": None, "interrupted": True}
    finally:
        window.close()
    data["mean_fps"] = session.rate.mean_fps if session is not None else 0.0
    return Result(data, summary)


def summary(data: dict) -> str:
    first = data.get("first_frame_s")
    first = f"first frame after {first:.1f} s, " if first is not None else ""
    return (f"preview closed after {data['frames']:,} frames ({first}"
            f"{data['mean_fps']:.1f} fps on average)")
