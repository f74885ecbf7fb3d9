"""`reefcli render`: one frame of a baked workspace, headless (EGL), to PNG, with stats."""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from reefcli.errors import ReefError
from reefcli.io.atomic import atomic_path, write_text
from reefcli.report import Reporter, Result

MAX_SIZE = 16384
MAX_PIXELS = 8192 * 8192  # a frame's targets: HDR, depth, image and the passes' own
TARGET_BYTES_PER_PIXEL = 24
MAX_FRAMES = 10_000


@dataclass
class RenderArgs:
    work: Path
    out: Path
    view: str | None = None
    camera: str | None = None
    size: str = "1920x1080"
    stats: Path | None = None
    ids: Path | None = None  # the species-ID pass (reefcli/render/ids.py): FILE.exr + .json
    time: float = 0.0
    no_expand: bool = False
    wireframe: bool = False
    lod_colors: bool = False
    shadows: bool = True
    contact: bool = True
    frames: int = 1  # more: a clip from --time on, ``fps`` apart (out: .gif, or numbered PNGs)
    fps: float = 12.0
    # (baked workspace, camera position, yaw in degrees) -> a reefcli.formats.motion.
    # MotionSource: the dynamics of what the camera sees, at ``time`` (the CLI passes
    # reefcli.pipeline.motion_source). None: the reef still, tips swaying in the shader.
    motion: Callable | None = None


def parse_size(text: str) -> tuple[int, int]:
    parts = text.lower().split("x")
    try:
        w, h = (int(p) for p in parts)
    except ValueError:
        raise ReefError(f"--size {text!r}: expected WIDTHxHEIGHT in pixels, e.g. 1920x1080") \
            from None
    if not (1 <= w <= MAX_SIZE and 1 <= h <= MAX_SIZE):
        raise ReefError(f"--size {text!r}: width and height must be 1 to {MAX_SIZE} pixels")
    if w * h > MAX_PIXELS:
        raise ReefError(f"--size {text!r}: {w * h / 1e6:.0f} Mpx is more than the "
                        f"{MAX_PIXELS / 1e6:.0f} Mpx a frame may have (its targets would take "
                        f"{w * h * TARGET_BYTES_PER_PIXEL / 2**30:.1f} GiB); render smaller "
                        f"and tile, or scale up")
    return w, h


def visibility_m(look) -> float:
    """Where the clearest colour keeps 1/512 of an object's light (half an 8-bit step): the
    far plane, since nothing beyond it can change a pixel."""
    return float(math.log(512.0) / np.min(look.optics.beam))


def write_png(path: Path, image: np.ndarray) -> None:
    from PIL import Image

    with atomic_path(path) as tmp:
        Image.fromarray(image, mode="RGB").save(tmp, format="PNG")


def resolve_camera(args: RenderArgs, reef, width: int, height: int, far: float,
                   index=None):
    """The frame's camera: --camera, or the named view (views.json, chosen on the reef, or
    on a tiled workspace's ``index``, when missing)."""
    from reefcli.render.views import (
        camera_from_view,
        ensure_tiled_views,
        ensure_views,
        parse_camera,
    )

    def views(require=None):
        if index is not None:
            return ensure_tiled_views(args.work, index, require=require)
        return ensure_views(args.work, reef, require=require)

    if args.view and args.camera:
        raise ReefError("give either --view or --camera, not both")
    if args.camera:
        camera = parse_camera(args.camera)  # checked before views.json is touched
        views()
        return "camera", camera_from_view(camera, width, height, far)
    name = args.view or "seabed-1"
    return name, camera_from_view(views(name)[name], width, height, far)


def check(args: RenderArgs) -> None:
    if not math.isfinite(args.time) or args.time < 0:
        raise ReefError(f"--time {args.time}: expected seconds >= 0")
    if not 1 <= args.frames <= MAX_FRAMES:
        raise ReefError(f"--frames {args.frames}: expected 1 to {MAX_FRAMES:,}")
    if not (math.isfinite(args.fps) and args.fps > 0):
        raise ReefError(f"--fps {args.fps}: expected frames per second > 0")
    from reefcli.io.files import check_parents

    check_parents(args.out)
    if Path(args.out).suffix.lower() not in (".png", ".gif"):
        raise ReefError(f"--out {args.out}: expected a .png file (frames: numbered PNGs "
                        f"beside it) or a .gif (an animated GIF of the frames)")
    if args.frames == 1 and Path(args.out).suffix.lower() == ".gif":
        raise ReefError(f"--out {args.out}: a GIF needs --frames 2 or more")
    if args.ids is not None:
        check_parents(args.ids)
        if Path(args.ids).suffix.lower() != ".exr":
            raise ReefError(f"--ids {args.ids}: expected an .exr file (the legend goes "
                            f"beside it as .json)")
        if args.frames != 1:
            raise ReefError(f"--ids {args.ids}: the ID pass is of one frame; give --frames 1")
        if args.no_expand:
            raise ReefError(f"--ids {args.ids}: the ID pass is of the full frame; drop "
                            f"--no-expand")
        legend = Path(args.ids).with_suffix(".json")
        if args.stats is not None and Path(args.stats).resolve() == legend.resolve():
            raise ReefError(f"--stats {args.stats}: --ids writes its legend there; give the "
                            f"stats another name")


def frame_paths(out: Path, frames: int) -> list[Path]:
    """Where the frames go: ``out`` itself for one PNG, ``<stem>-0000.png`` ... for more."""
    out = Path(out)
    if frames == 1:
        return [out]
    return [out.with_name(f"{out.stem}-{k:04d}.png") for k in range(frames)]


def run(args: RenderArgs, report: Reporter) -> Result:
    from reefcli.gl.context import headless_context
    from reefcli.render.frame import Renderer
    from reefcli.render.geometry_store import GeometryStore
    from reefcli.render.look import Look
    from reefcli.render.scene import load_reef
    from reefcli.render.tiles import TileIndex

    check(args)
    width, height = parse_size(args.size)
    t0 = time.perf_counter()
    index = TileIndex.of_workspace(args.work)
    reef = load_reef(args.work) if index is None else None
    look = Look(lod_colors=args.lod_colors, wireframe=args.wireframe, shadows=args.shadows,
                contact=args.contact)
    name, camera = resolve_camera(args, reef, width, height, visibility_m(look), index)
    load_s = time.perf_counter() - t0
    times = [args.time + k / args.fps for k in range(args.frames)]
    images, dynamics_s = [], 0.0
    t = time.perf_counter()
    with headless_context() as ctx:
        if index is None:
            renderer = Renderer(ctx, reef, geometry_store=GeometryStore.of_workspace(args.work))
        else:
            from reefcli.render.tiled_view import TiledView

            renderer = TiledView(ctx, index)
        upload_s = time.perf_counter() - t
        source, apply = _motion(args, renderer, reef, camera, index)
        with report.progress(len(times) if len(times) > 1 else 0, "rendering") as advance:
            for when in times:
                if source is not None:
                    t1 = time.perf_counter()
                    apply(source.frame(when))  # forward from the last frame
                    dynamics_s += time.perf_counter() - t1
                frame = renderer.render(camera, when, look, expand=not args.no_expand)
                error = ctx.error
                if error != "GL_NO_ERROR":
                    raise ReefError(f"render: the GL driver reported {error}")
                images.append(frame.image)
                advance(f"t = {when:.2f} s")
        gpu_bytes = renderer.gpu_bytes()
        id_stats = None if args.ids is None else _ids(args, renderer, camera, look,
                                                       tiled=index is not None)
    outputs = _write(args, images)
    motion = None if source is None else {
        "control_points": source.layout.n_points, "fish": len(source.layout.fish_individual),
        "dynamics_s": dynamics_s}
    stats = {**frame.stats, "view": name,
             "camera": {"position": list(camera.position), "yaw": camera.yaw,
                        "pitch": camera.pitch, "fov": camera.fov, "far": camera.far},
             "time_s": args.time, "frames": args.frames, "fps": args.fps,
             "gpu_bytes": gpu_bytes, "load_s": load_s, "upload_s": upload_s,
             "dynamics": motion, **({"ids": id_stats} if id_stats is not None else {})}
    if args.stats:
        write_text(args.stats, json.dumps(stats, indent=2) + "\n")
    return Result({"out": str(args.out), "written": [str(p) for p in outputs], **stats},
                  summary)


def _ids(args: RenderArgs, renderer, camera, look, tiled: bool) -> dict:
    """The ID pass written, and what it shows (reefcli/render/ids.py, ids_figures)."""
    from reefcli.render.ids import ids_figures, render_ids, write_ids

    t = time.perf_counter()
    if tiled:  # renderer: a TiledView
        from reefcli.render.tiled_ids import render_tiled_ids

        ids = render_tiled_ids(renderer, camera, look, args.time)
        legend = write_ids(args.ids, ids, None)
    else:
        ids = render_ids(renderer, camera, look, args.time)
        legend = write_ids(args.ids, ids, renderer.reef)
    return {"file": str(args.ids), "legend": str(legend), **ids_figures(ids),
            "seconds": time.perf_counter() - t}


def _motion(args: RenderArgs, renderer, reef, camera, index):
    """The dynamics of what the camera sees (a MotionSource) and how a frame of it reaches
    the renderer; for a tiled workspace, of the tile the camera is over. (None, None): the
    reef still."""
    if args.motion is None or args.no_expand:
        return None, None
    if index is None:
        return args.motion(reef.baked, camera.position, camera.yaw), renderer.set_motion
    tile, r, local = renderer.home_tile(camera)
    return (args.motion(r.reef.baked, local.position, camera.yaw),
            lambda frame: renderer.set_motion(frame, tile.name))


def _write(args: RenderArgs, images: list[np.ndarray]) -> list[Path]:
    out = Path(args.out)
    if out.suffix.lower() == ".gif":
        from PIL import Image

        frames = [Image.fromarray(im, mode="RGB").quantize(colors=255, method=2)
                  for im in images]
        with atomic_path(out) as tmp:
            frames[0].save(tmp, format="GIF", save_all=True, append_images=frames[1:],
                           duration=round(1000 / args.fps), loop=0, optimize=False)
        return [out]
    paths = frame_paths(out, len(images))
    for path, image in zip(paths, images, strict=True):
        write_png(path, image)
    return paths


def summary(data: dict) -> str:
    gpu = data["frame_gpu_ms"]
    gpu = f"{gpu:.1f} ms" if isinstance(gpu, float) else gpu
    clip = f"{data['frames']} frames of " if data["frames"] > 1 else ""
    return (f"rendered {clip}{data['view']} ({data['size'][0]}x{data['size'][1]}) to "
            f"{data['out']}: "
            f"{data['primitives']:,} primitives, {data['batches_drawn']:,} batches drawn, "
            f"{data['batches_culled']:,} culled, frame {data['frame_wall_ms']:.0f} ms "
            f"(GPU {gpu})")
