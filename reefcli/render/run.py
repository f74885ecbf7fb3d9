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


@dataclass
class RenderArgs:
    work: Path
    out: Path
    view: str | None = None
    camera: str | None = None
    size: str = "1920x1080"
    stats: Path | None = None
    time: float = 0.0
    no_expand: bool = False
    wireframe: bool = False
    lod_colors: bool = False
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
    return w, h


def visibility_m(look) -> float:
    """Where the clearest colour keeps 1/512 of an object's light (half an 8-bit step): the
    far plane, since nothing beyond it can change a pixel."""
    return float(math.log(512.0) / np.min(look.optics.beam))


def write_png(path: Path, image: np.ndarray) -> None:
    from PIL import Image

    with atomic_path(path) as tmp:
        Image.fromarray(image, mode="RGB").save(tmp, format="PNG")


def resolve_camera(args: RenderArgs, reef, width: int, height: int, far: float):
    from reefcli.render.views import camera_from_view, ensure_views, parse_camera

    if args.view and args.camera:
        raise ReefError("give either --view or --camera, not both")
    views = ensure_views(args.work, reef)
    if args.camera:
        return "camera", camera_from_view(parse_camera(args.camera), width, height, far)
    name = args.view or "seabed-1"
    if name not in views:
        raise ReefError(f"--view {name!r}: no such view in {args.work / 'views.json'} (it has "
                        f"{', '.join(sorted(views))})")
    return name, camera_from_view(views[name], width, height, far)


def run(args: RenderArgs, report: Reporter) -> Result:
    from reefcli.gl.context import headless_context
    from reefcli.render.frame import Renderer
    from reefcli.render.geometry_store import GeometryStore
    from reefcli.render.look import Look
    from reefcli.render.scene import load_reef

    if not math.isfinite(args.time) or args.time < 0:
        raise ReefError(f"--time {args.time}: expected seconds >= 0")
    width, height = parse_size(args.size)
    t0 = time.perf_counter()
    reef = load_reef(args.work)
    look = Look(lod_colors=args.lod_colors, wireframe=args.wireframe)
    name, camera = resolve_camera(args, reef, width, height, visibility_m(look))
    load_s = time.perf_counter() - t0
    t = time.perf_counter()
    motion = {}
    if args.motion is not None and not args.no_expand:
        t = time.perf_counter()
        source = args.motion(reef.baked, camera.position, camera.yaw)
        frame_motion = source.frame(args.time)
        motion = {"control_points": source.layout.n_points,
                  "fish": len(source.layout.fish_individual),
                  "dynamics_s": time.perf_counter() - t}
    t = time.perf_counter()
    with headless_context() as ctx:
        renderer = Renderer(ctx, reef, geometry_store=GeometryStore.of_workspace(args.work))
        if motion:
            renderer.set_motion(frame_motion)
        upload_s = time.perf_counter() - t
        frame = renderer.render(camera, args.time, look, expand=not args.no_expand)
        error = ctx.error
        if error != "GL_NO_ERROR":
            raise ReefError(f"render: the GL driver reported {error}")
        gpu_bytes = renderer.gpu_bytes()
    write_png(args.out, frame.image)
    stats = {**frame.stats, "view": name,
             "camera": {"position": list(camera.position), "yaw": camera.yaw,
                        "pitch": camera.pitch, "fov": camera.fov, "far": camera.far},
             "time_s": args.time, "gpu_bytes": gpu_bytes,
             "load_s": load_s, "upload_s": upload_s, "dynamics": motion or None}
    if args.stats:
        write_text(args.stats, json.dumps(stats, indent=2) + "\n")
    return Result({"out": str(args.out), **stats}, summary)


def summary(data: dict) -> str:
    gpu = data["frame_gpu_ms"]
    gpu = f"{gpu:.1f} ms" if isinstance(gpu, float) else gpu
    return (f"rendered {data['view']} ({data['size'][0]}x{data['size'][1]}) to {data['out']}: "
            f"{data['primitives']:,} primitives, {data['batches_drawn']:,} batches drawn, "
            f"{data['batches_culled']:,} culled, frame {data['frame_wall_ms']:.0f} ms "
            f"(GPU {gpu})")
