"""The steps of one frame that do not belong to one reef: clearing the scene target, the
post passes, the read-back, and the frame's stats from its scene passes. Renderer.render runs
them around its own scene passes; a tiled workspace (reefcli/render/tiled_view.py) runs the
scene passes of each tile near the camera between them.

    plan = renderer.plan(camera, look)           # before the clock: impostors baked
    begin_scene(frame)
    stats = renderer.draw_scene(frame, plan)     # once per reef drawn into the frame
    post_frame(frame, passes)
    result = finish_frame(frame, clock, stats, plan.bake_ms, read_image=True)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from reefcli.render.camera import Camera
from reefcli.render.pass_frame import FrameClock, PassFrame


@dataclass
class Frame:
    image: np.ndarray  # (H, W, 3) uint8, row 0 at the top
    stats: dict
    hdr: np.ndarray | None = None  # (H, W, 4) float32 linear radiance (keep_hdr=True)
    depth: np.ndarray | None = None  # (H, W) float32 window depth in [0, 1]


@dataclass
class ScenePlan:
    """What one renderer's scene passes draw in a frame (Renderer.plan)."""

    visible: np.ndarray  # bool per batch: in the frustum and of a shown species
    fade: np.ndarray | None  # per batch, the impostor level's share (None: no impostors)
    bake_ms: float  # impostors baked for this frame, before its clock started
    species: np.ndarray | None  # bool per species shown (None: all)
    tip_types: np.ndarray | None  # bool per tip type shown (None: all)
    expand: bool
    draw_tips: bool
    use_impostors: bool
    draw_terrain: bool


def begin_scene(frame: PassFrame) -> None:
    """The scene target cleared and bound with the frame block, for the scene passes:
    depth test and back-face culling (the meshes are closed)."""
    ctx, scene = frame.ctx, frame.targets.scene
    scene.use()
    ctx.viewport = (0, 0, frame.camera.width, frame.camera.height)
    scene.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
    frame.bind_frame()
    ctx.enable_only(ctx.DEPTH_TEST | ctx.CULL_FACE)


def post_frame(frame: PassFrame, passes) -> None:
    """The full-screen passes (open water, snow, god rays, tone map), filled, with the
    frame's block (the tip and impostor passes bound their own)."""
    frame.ctx.wireframe = False
    frame.bind_frame()
    for post in passes:
        post.draw(frame)


def finish_frame(frame: PassFrame, clock: FrameClock, stats: dict, bake_ms: float,
                 read_image: bool = True, keep_hdr: bool = False) -> Frame:
    """The frame read back (or waited for), with its times added to ``stats``."""
    ctx, camera, targets = frame.ctx, frame.camera, frame.targets
    cpu_ms = clock.ms()
    clock.stop_gpu()
    if read_image:
        image = _flipped(targets.image_fbo.read(components=3), np.uint8, 3, camera)
    else:
        ctx.finish()
        image = np.zeros((0, 0, 3), np.uint8)
    stats.update({"impostor_bake_ms": bake_ms, "frame_cpu_ms": cpu_ms,
                  "frame_wall_ms": clock.ms(), "frame_gpu_ms": clock.gpu_ms()})
    if frame.times is not None:
        stats["pass_ms"] = frame.times
    stats.update({"size": [camera.width, camera.height],
                  "renderer": ctx.info.get("GL_RENDERER", "?")})
    result = Frame(image, stats)
    if keep_hdr:
        result.hdr = _flipped(targets.hdr.read(), np.float32, 4, camera)
        result.depth = _flipped(targets.depth.read(), np.float32, None, camera)
    return result


def scene_stats(renderer, frame: PassFrame, visible: np.ndarray, drawn: np.ndarray,
                fade: np.ndarray | None, drew: dict, tip_stats: dict | None,
                impostors_drawn: int, expand: bool) -> dict:
    """One renderer's part of a frame's stats (the `--stats` JSON)."""
    prims = {name: int(q.primitives) for name, q in frame.prims.items()}
    frame.prims.clear()  # read: the next reef drawn into this frame counts its own
    camera, look = frame.camera, frame.look
    return {
        "primitives": int(sum(prims.values())),
        "primitives_by_pass": prims,
        "batches_total": len(visible),
        "batches_drawn": len(drawn),
        "batches_culled": int(len(visible) - visible.sum()),
        "batches_impostor_only": int((visible & (fade >= 1.0)).sum())
        if fade is not None else 0,
        "batches_fading": int(((fade > 0) & (fade < 1) & visible).sum())
        if fade is not None else 0,
        "batches_tessellated": drew["tessellated"],
        "batches_plain": drew["plain"],
        "base_instances_tessellated": drew.get("instances_tessellated", 0),
        "base_instances_drawn": drew["instances"],
        "base_triangles_submitted": drew["triangles"],
        "base_instances_frustum_culled": drew.get("frustum_culled", 0),
        "base_instances_detail_culled": drew.get("detail_culled", 0),
        "tip_instances_per_lod": tip_stats["per_lod"] if tip_stats else [],
        "tip_instances_culled": tip_stats["culled"] if tip_stats else 0,
        "impostors_drawn": int(impostors_drawn),
        "max_factor_bound": float(renderer.base_pass.factor_bound(drawn, camera, look).max())
        if expand and len(drawn) else 1.0,
        "expand": bool(expand),
    }


def merged_stats(parts: list[dict]) -> dict:
    """The stats of several reefs drawn into one frame (the tiles of a tiled workspace):
    counts summed, per-LOD counts summed level by level, the factor bound the largest."""
    if not parts:
        return scene_stats_empty()
    out: dict = {}
    for part in parts:
        for key, value in part.items():
            if key not in out:
                out[key] = list(value) if isinstance(value, list) else (
                    dict(value) if isinstance(value, dict) else value)
            elif key == "max_factor_bound":
                out[key] = max(out[key], value)
            elif isinstance(value, bool):
                out[key] = out[key] or value
            elif isinstance(value, int | float):
                out[key] += value
            elif isinstance(value, list):
                longer = max(len(out[key]), len(value))
                a, b = out[key] + [0] * (longer - len(out[key])), value + [0] * (
                    longer - len(value))
                out[key] = [x + y for x, y in zip(a, b, strict=True)]
            elif isinstance(value, dict):
                for k, v in value.items():
                    out[key][k] = out[key].get(k, 0) + v
    return out


def scene_stats_empty() -> dict:
    """The stats of a frame with no reef in it (open water, or every tile out of sight)."""
    return {"primitives": 0, "primitives_by_pass": {}, "batches_total": 0,
            "batches_drawn": 0, "batches_culled": 0, "batches_impostor_only": 0,
            "batches_fading": 0, "batches_tessellated": 0, "batches_plain": 0,
            "base_instances_tessellated": 0, "base_instances_drawn": 0,
            "base_triangles_submitted": 0, "base_instances_frustum_culled": 0,
            "base_instances_detail_culled": 0, "tip_instances_per_lod": [],
            "tip_instances_culled": 0, "impostors_drawn": 0, "max_factor_bound": 1.0,
            "expand": True}


def _flipped(data: bytes, dtype, components: int | None, camera: Camera) -> np.ndarray:
    """A read-back of the camera's image size with row 0 at the top."""
    shape = (camera.height, camera.width) + ((components,) if components else ())
    return np.frombuffer(data, dtype).reshape(shape)[::-1].copy()
