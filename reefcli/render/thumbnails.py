"""Thumbnails: every named view of a baked workspace (views.json) as a small PNG, in one
process with one renderer, so the reef is loaded and uploaded once for all of them.

A thumbnail is one frame of each view, so the farthest batches are drawn as their base
meshes instead of impostors: baking an impostor atlas takes about 0.8 s a batch on llvmpipe,
which only pays off over many frames (the preview window), while drawing a far batch's
meshes costs a few milliseconds and shows the meshes themselves.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from reefcli.errors import ReefError
from reefcli.report import Reporter, Result

THUMBNAILS_DIR = "thumbnails"


@dataclass
class ThumbnailsArgs:
    work: Path
    out: Path | None = None  # folder of PNGs [default: WORK/thumbnails]
    size: str = "640x360"
    views: list[str] | None = None  # [default: every named view]


def run(args: ThumbnailsArgs, report: Reporter) -> Result:
    from reefcli.gl.context import headless_context
    from reefcli.render.frame import Renderer
    from reefcli.render.geometry_store import GeometryStore
    from reefcli.render.look import Look
    from reefcli.render.run import parse_size, visibility_m, write_png
    from reefcli.render.scene import load_reef
    from reefcli.render.views import camera_from_view, ensure_views

    width, height = parse_size(args.size)
    out = Path(args.out) if args.out is not None else Path(args.work) / THUMBNAILS_DIR
    t0 = time.perf_counter()
    reef = load_reef(args.work)
    views = ensure_views(args.work, reef)
    names = args.views or sorted(views)
    unknown = [n for n in names if n not in views]
    if unknown:
        raise ReefError(f"views {', '.join(unknown)}: not in {Path(args.work) / 'views.json'} "
                        f"(it has {', '.join(sorted(views))})")
    look = Look()
    written, frames = {}, {}
    with headless_context() as ctx:
        renderer = Renderer(ctx, reef, impostors=False,
                            geometry_store=GeometryStore.of_workspace(args.work))
        with report.progress(len(names), "thumbnails") as advance:
            for name in names:
                camera = camera_from_view(views[name], width, height, visibility_m(look))
                frame = renderer.render(camera, 0.0, look)
                if ctx.error != "GL_NO_ERROR":
                    raise ReefError(f"thumbnails: the GL driver reported {ctx.error}")
                path = out / f"{name}.png"
                write_png(path, frame.image)
                written[name] = str(path)
                frames[name] = {"primitives": frame.stats["primitives"],
                                "frame_wall_ms": frame.stats["frame_wall_ms"]}
                advance(f"thumbnail {name}")
    return Result({"folder": str(out), "size": [width, height], "views": written,
                   "frames": frames, "seconds": time.perf_counter() - t0}, summary)


def summary(data: dict) -> str:
    return (f"wrote {len(data['views'])} thumbnails ({data['size'][0]}x{data['size'][1]}) to "
            f"{data['folder']}: {', '.join(data['views'])}")
