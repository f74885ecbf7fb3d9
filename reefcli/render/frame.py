"""One frame of the reef, pass by pass: batches culled against the frustum as units, the base
meshes expanded on the GPU (BasePass), the tips (two-pass instancing, TipPass), the seabed,
the impostors (ImpostorPass), then open water, marine snow, god rays and the tone map
(reefcli.render.post_passes). The tip and impostor passes are there when the reef has tips and
batches.

    renderer = Renderer(ctx, load_reef(work))
    frame = renderer.render(camera, time=0.0)   # frame.image (H, W, 3) u8, frame.stats

Stats (the `--stats` JSON): `primitives` (GL primitives-generated query over all geometry),
`batches_drawn`, `batches_culled`, `tip_instances_per_lod`, `impostors_drawn`,
`frame_cpu_ms`, `frame_gpu_ms` (GPU timer query, or "unavailable"), and details.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from reefcli.gl.context import scratch_framebuffer
from reefcli.gl.programs import load_program
from reefcli.render.base_pass import PLAIN_STAGES, BasePass
from reefcli.render.camera import Camera
from reefcli.render.contact import ContactOcclusion
from reefcli.render.frame_steps import (
    Frame,
    ScenePlan,
    begin_scene,
    finish_frame,
    post_frame,
    scene_stats,
)
from reefcli.render.look import Look
from reefcli.render.meshes import boxes_in_frustum
from reefcli.render.pass_frame import FrameBlock, FrameClock, FrameTargets, PassFrame, TargetCache
from reefcli.render.post_passes import GodRaysPass, SnowPass, ToneMapPass, WaterPass
from reefcli.render.scene import ReefData
from reefcli.render.shadows import ShadowPass
from reefcli.render.terrain import Terrain

SNOW_FLAKES = 6000
TIP_MIN_PIXELS = 1.0
# An impostor captures the tips of its batch at least this many texels of its supersampled
# frames long (inf: none); shorter ones would only alias, far below a pixel on screen.
IMPOSTOR_TIP_TEXELS = 0.5


class Renderer:
    def __init__(self, ctx, reef: ReefData, *, tips: bool = True, impostors: bool = True,
                 terrain: bool = True, snow_flakes: int = SNOW_FLAKES,
                 impostor_tip_texels: float = IMPOSTOR_TIP_TEXELS,
                 geometry_cache: dict | None = None, geometry_store=None, seabed=None):
        """``geometry_cache``: a dict kept by a caller that makes renderers again (the
        preview, after an edit); ``geometry_store``: a workspace's GeometryStore on disk
        (reefcli/render/geometry_store.py). Species whose base-mesh geometry is in either
        are taken from it instead of being built again. ``seabed``: the Terrain to draw
        instead of one of the reef's own depth map (a tile's, with its margin)."""
        self.ctx = ctx
        self.impostor_tip_texels = float(impostor_tip_texels)
        self.reef = reef
        self.block = FrameBlock(ctx)
        self.base_pass = BasePass(ctx, reef, geometry_cache, geometry_store)
        self.water, self.snow = WaterPass(ctx), SnowPass(ctx, snow_flakes)
        self.shadows = ShadowPass(ctx)
        self.god_rays, self.tone_map = GodRaysPass(ctx), ToneMapPass(ctx)
        self.terrain = seabed if seabed is not None else (
            Terrain(ctx, reef.depth, reef.pixel_size, shear=reef.shear,
                    wave_dir=reef.wave_dir) if terrain else None)
        self.contact = ContactOcclusion(ctx, reef) if self.terrain is not None else None
        self.base_pass.bed = self.terrain
        base = self.base_pass
        self.batch_species, self.species = base.batch_species, base.species
        self.bbox_min, self.bbox_max = base.bbox_min, base.bbox_max
        self.tips = self._tip_pass() if tips else None
        self.tip_offsets = self._tip_offsets()
        self.reach_boxes = self._impostor_boxes()
        self.capture = None
        self.impostors = self._impostor_pass() if impostors else None
        self.targets = TargetCache(ctx)
        self.motion = None  # reefcli/render/motion_gpu.py's MotionGpu while the reef moves

    def set_motion(self, frame) -> None:
        """The dynamics for the next frames (a reefcli.formats.motion.MotionFrame), or None:
        the reef at rest."""
        from reefcli.render.motion_gpu import apply_motion

        apply_motion(self, frame)

    # -- optional passes ----------------------------------------------------------------------
    def _tip_pass(self):
        reef = self.reef
        if reef.atlas is None or reef.instances is None or not len(reef.instances["scale"]):
            return None
        from reefcli.render.tips import TipPass

        colors = []
        for name in reef.atlas["tip_types"]:
            sid = str(name).split(":", 1)[0]
            look = reef.looks.get(sid)
            colors.append(look.color if look else (0.86, 0.58, 0.62))
        # Tips under a pixel across are dropped in pass 1: below the image's resolution.
        owner = np.asarray(reef.instances.get("individual", np.zeros(0)), np.int64)
        tints = reef.tints()[owner] if len(owner) == len(reef.instances["scale"]) else None
        return TipPass(self.ctx, reef.atlas, reef.instances,
                       type_colors=np.asarray(colors, np.float32), min_pixels=TIP_MIN_PIXELS,
                       tints=tints)

    def _tip_offsets(self) -> np.ndarray | None:
        """Per batch, where its tip instances start ((B + 1,), bake sorts the instances by
        batch), when every instance belongs to one."""
        toff = self.reef.batches.get("tip_offsets")
        if self.tips is None or toff is None:
            return None
        toff = np.asarray(toff, np.int64)
        if len(toff) != len(self.batch_species) + 1 or toff[-1] != self.tips.count:
            return None
        return toff

    def tip_ranges(self, camera: Camera, species: np.ndarray | None) -> list | None:
        """(first, count) runs of the tip instances of the batches whose boxes, grown by
        their tips' reach, are in the frustum (and of a shown species): the only instances
        the cull tests. None: test every instance."""
        if self.tip_offsets is None:
            return None
        inside = boxes_in_frustum(self.reach_boxes["bbox_min"], self.reach_boxes["bbox_max"],
                                  camera.frustum_planes())
        if species is not None:
            inside &= species[self.batch_species]
        edges = np.flatnonzero(np.diff(np.r_[0, inside.astype(np.int8), 0]))
        toff = self.tip_offsets
        return [(int(toff[a]), int(toff[b] - toff[a]))
                for a, b in zip(edges[::2], edges[1::2], strict=True)]

    def _impostor_pass(self):
        if not len(self.batch_species):
            return None
        from reefcli.render.impostors import ImpostorPass

        self.capture = load_program(self.ctx, "base", {"BASE_PLAIN": 1, "CAPTURE_ALBEDO": 1},
                                    stages=PLAIN_STAGES)
        return ImpostorPass(self.ctx, self.reach_boxes, self.draw_impostor_batch)

    def _impostor_boxes(self) -> dict:
        """The batch boxes grown to hold the batch's tips (a tip reaches at most its length
        plus the sway from its base), so the impostor frames, which fit the box's sphere,
        hold the tips they capture."""
        b = self.reef.batches
        lo, hi = self.bbox_min.copy(), self.bbox_max.copy()
        toff = np.asarray(b.get("tip_offsets", np.zeros(len(lo) + 1)), np.int64)
        if self.tips is not None and len(toff) == len(lo) + 1 and toff[-1] > 0:
            tips = self.reef.instances
            reach = (np.asarray(tips["scale"], np.float64) * (1.0 + self.tips.sway))[:, None]
            pos = np.asarray(tips["position"], np.float64)
            full = np.flatnonzero(np.diff(toff) > 0)
            starts = toff[full]
            # Empty batches between two others add no instances: each segment is one batch.
            lo[full] = np.minimum(lo[full], np.minimum.reduceat(pos - reach, starts))
            hi[full] = np.maximum(hi[full], np.maximum.reduceat(pos + reach, starts))
        return {"bbox_min": lo, "bbox_max": hi}

    def draw_impostor_batch(self, b: int, view_proj: np.ndarray) -> None:
        """ImpostorPass's draw_batch: batch ``b``'s base meshes and tips, unlit albedo, for
        one view of its atlas (plain triangles with the skin on the corners, tips at their
        coarsest LOD and only those at least ``impostor_tip_texels`` long: at the few pixels
        of an impostor frame finer detail would not show)."""
        import moderngl

        self.block.bind_view(view_proj, Look().plain())
        sp = self.base_pass.species_of_batch(int(b))
        if sp is None:
            return
        sp.uniforms(self.capture, True)
        sp.buffers.draw(np.array([b]), moderngl.TRIANGLES, plain=True,
                        vao=sp.buffers.vertex_array(self.capture, plain=True))
        toff = self.reef.batches.get("tip_offsets")
        if self.tips is not None and toff is not None:
            imp = self.impostors
            texel = 2.0 * float(imp.radii[b]) / (imp.tile * imp.supersample)
            self.tips.draw_range(int(toff[b]), int(toff[b + 1] - toff[b]),
                                 min_scale=self.impostor_tip_texels * texel)

    # -- the frame ----------------------------------------------------------------------------
    def bind_frame(self, camera: Camera, t: float, look: Look) -> None:
        self.block.bind(camera, t, look)

    def visible_batches(self, camera: Camera) -> np.ndarray:
        return boxes_in_frustum(self.bbox_min, self.bbox_max, camera.frustum_planes())

    def draw_base(self, batches: np.ndarray, expand: bool, camera: Camera,
                  look: Look, fade: np.ndarray | None = None) -> dict:
        """BasePass.draw: the base meshes of the given batch indices."""
        return self.base_pass.draw(batches, expand, camera, look, fade)

    def render(self, camera: Camera, t: float = 0.0, look: Look | None = None,
               expand: bool = True, keep_hdr: bool = False, base=None,
               tips: bool | None = None, profile: bool = False,
               read_image: bool = True, impostors: bool = True, terrain: bool = True,
               species: np.ndarray | None = None,
               lod_size: tuple[int, int] | None = None) -> Frame:
        """``expand=False``: base meshes only (factor 1, no displacement, no tips unless
        ``tips``). ``base``: another drawer of the base meshes (PlainReef, the benchmark's
        full geometry). ``profile``: wait for the GPU after each pass and report each pass's
        wall time (stats["pass_ms"]; slows the frame a little). ``read_image=False``: no
        read-back (frame.image empty), for viewers that show the image target themselves
        (frame_targets). ``impostors``/``terrain``: those passes on or off for this frame.
        ``species`` (bool per ``reef.species``): only those species' batches and tips.
        ``lod_size``: the image size the impostor level is chosen for (default the
        camera's): a frame drawn smaller while the camera moves keeps the still frame's
        impostors instead of baking new ones."""
        look = frame_look(look, expand)
        targets = self.targets.get((camera.width, camera.height))
        plan = self.plan(camera, look, expand, base=base, tips=tips, impostors=impostors,
                         terrain=terrain, species=species, lod_size=lod_size)
        clock = FrameClock(self.ctx)
        frame = PassFrame(self.ctx, camera, t, look, targets, self.block,
                          {} if profile else None)
        self.draw_shadows(frame)
        begin_scene(frame)
        stats = self.draw_scene(frame, plan, base)
        post_frame(frame, (self.water, self.snow, self.god_rays, self.tone_map))
        return finish_frame(frame, clock, stats, plan.bake_ms, read_image, keep_hdr)

    def plan(self, camera: Camera, look: Look, expand: bool = True, *, base=None,
             tips: bool | None = None, impostors: bool = True, terrain: bool = True,
             species: np.ndarray | None = None,
             lod_size: tuple[int, int] | None = None) -> ScenePlan:
        """What the scene passes of a frame from ``camera`` draw: the visible batches, the
        impostor fade (the impostors they need baked now, before the frame's clock)."""
        visible = self.visible_batches(camera)
        tip_types = None
        if species is not None:
            species = np.asarray(species, bool)
            visible &= species[self.batch_species]
            tip_types = self.tip_species_mask(species) if self.tips is not None else None
        use_impostors = (self.impostors is not None and expand and base is None
                         and impostors)
        lod_camera = camera if lod_size is None else camera.with_size(*lod_size)
        fade, bake_ms = (self._bake_impostors(lod_camera, visible) if use_impostors
                         else (None, 0.0))
        return ScenePlan(visible, fade, bake_ms, species, tip_types, expand,
                         self.tips is not None and (expand if tips is None else tips),
                         use_impostors, self.terrain is not None and terrain)

    def draw_shadows(self, frame: PassFrame) -> None:
        """The sun's shadow map for ``frame`` (with its Look's shadows on), before the
        scene target is bound (reefcli/render/shadows.py)."""
        if frame.look.shadows:
            with frame.timed("shadows"):
                self.shadows.draw(self, frame.camera, frame.t, frame.look)

    def draw_scene(self, frame: PassFrame, plan: ScenePlan, base=None) -> dict:
        """The scene passes of ``frame`` (base meshes, tips, seabed, impostors) into its
        bound scene target, which begin_scene cleared: a tiled workspace draws several
        renderers' scenes into one target before the post passes. Their stats."""
        ctx, camera, look = self.ctx, frame.camera, frame.look
        visible, fade = plan.visible, plan.fade
        drawn = np.flatnonzero(visible & (fade < 1.0) if fade is not None else visible)
        self.shadows.use(look)
        frame.bind_frame()
        ctx.enable_only(ctx.DEPTH_TEST | ctx.CULL_FACE)
        with frame.counted("base"):
            drew = (self.draw_base(drawn, plan.expand, camera, look, fade) if base is None
                    else base.draw_base(drawn, plan.expand, camera, look))
        # The tip and impostor passes draw plain triangles: polygon-mode lines for them.
        ctx.wireframe = look.wireframe
        if plan.draw_tips:
            self.tips.cull(camera, ranges=self.tip_ranges(camera, plan.species))
            with frame.counted("tips"):
                self.tips.draw(camera, frame.t, look, plan.tip_types)
        if plan.draw_terrain:
            self._draw_terrain(frame)
        impostors_drawn = 0
        if plan.use_impostors:
            with frame.counted("impostors"):
                impostors_drawn = self.impostors.draw(camera, frame.t, look, visible=visible,
                                                      fade=fade)
        ctx.wireframe = False
        tip_stats = self.tips.stats(plan.tip_types) if plan.draw_tips else None
        return scene_stats(self, frame, visible, drawn, fade, drew, tip_stats,
                           impostors_drawn, plan.expand)

    def frame_targets(self, size: tuple[int, int]) -> FrameTargets:
        """The targets frames of this size draw into (``image``: the tone-mapped frame,
        ``depth``: the scene's depth), kept between frames."""
        return self.targets.get(size)

    def tip_species_mask(self, species: np.ndarray) -> np.ndarray:
        """Per tip type, whether its species (the type name's "<species>:" prefix) is in
        ``species`` (bool per ``reef.species``)."""
        names = [str(n).split(":", 1)[0] for n in self.reef.atlas["tip_types"]]
        shown = {sid for sid, on in zip(self.reef.species, species, strict=True) if on}
        return np.array([n in shown for n in names], bool)

    def _bake_impostors(self, camera: Camera, visible: np.ndarray) -> tuple[np.ndarray, float]:
        """The farthest level: batches small on screen become impostors, with a dithered band
        where both are drawn. Their fade (per batch), and the ms spent baking the visible
        ones on their first use (before the frame's clock starts)."""
        fade = self.impostors.fade(camera)
        t_bake = time.perf_counter()
        self.impostors.bake(np.flatnonzero(visible & (fade > 0)))
        return fade, (time.perf_counter() - t_bake) * 1e3

    def _draw_terrain(self, frame: PassFrame) -> None:
        """The seabed after the sealife on it: its pixels under them fail the early depth
        test instead of being shaded and then overdrawn. Filled triangles (its wireframe is
        its shader's), back faces culled, with the renderer's frame block (the tips bound
        theirs)."""
        import moderngl

        ctx = self.ctx
        ctx.wireframe = False
        ctx.enable_only(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        frame.bind_frame()
        with frame.counted("terrain"):
            # The look's quality (pixels per tessellated edge) scales the seabed's too.
            self.terrain.draw(frame.look.wireframe, frame.look.quality / Look().quality,
                              contact=self.contact, contact_on=frame.look.contact)
        ctx.wireframe = frame.look.wireframe

    def gpu_bytes(self) -> dict:
        """Bytes of the reef's GPU data (compact representation)."""
        base = sum(sp.nbytes for sp in self.species)
        tips = 0
        if self.tips is not None:
            tips = sum(b.size for b in (self.tips.vbo, self.tips.ibo, self.tips.instance_buffer))
        imp = self.impostors.stats()["atlas_bytes"] if self.impostors is not None else 0
        return {"base_meshes_and_maps": int(base), "tips": int(tips), "impostor_atlas": imp,
                "terrain": int(self.terrain.nbytes) if self.terrain is not None else 0}

    def release(self) -> None:
        """Every GL object of the renderer and its passes; the programs stay in the context's
        cache (reefcli.gl.programs)."""
        scratch_framebuffer(self.ctx).use()  # none of ours (or the passes') stays bound
        self.base_pass.release()
        if self.tips is not None:
            self.tips.release()
        if self.impostors is not None:
            self.impostors.release()
        if self.terrain is not None:
            self.terrain.release()
        if self.contact is not None:
            self.contact.release()
        self.targets.release()
        for obj in (self.water, self.snow, self.god_rays, self.tone_map, self.block,
                    self.shadows):
            obj.release()


def frame_look(look: Look | None, expand: bool) -> Look:
    """The Look a frame draws with: base meshes only at factor 1 without ``expand``; no
    shadows in a wireframe frame (lines cast none)."""
    look = look or Look()
    if not expand:
        look = replace(look, max_factor=1)
    if look.wireframe and look.shadows:
        look = replace(look, shadows=False)
    return look
