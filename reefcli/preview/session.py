"""One preview session: the window's loop. Each turn reads the input (the person's, or the
script's), applies the live loop's edits, moves the camera, renders the reef with the same
Renderer as `reefcli render` into its offscreen targets, shows the image in the window, then
the HUD and help panels over it.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from reefcli.errors import ReefError
from reefcli.preview import commands
from reefcli.preview.hud import hud_lines, hud_numbers
from reefcli.preview.keys import help_lines
from reefcli.preview.overlay import Overlay
from reefcli.preview.rig import SwimRig
from reefcli.preview.state import FrameRate, SpeciesFilter, Toggles, look_for, render_size

IDLE_WAIT_S = 0.02  # an idle window (nothing to draw anew) waits this long for input


class Session:
    def __init__(self, args, window, report, started: float | None = None):
        from reefcli.gl.programs import use_shader_dir

        self.args, self.window, self.report = args, window, report
        self.started = time.perf_counter() if started is None else started
        self.first_frame_s: float | None = None
        self.work = Path(args.work)
        self.ctx = window.ctx
        use_shader_dir(self.ctx, args.shaders)
        self.toggles = Toggles()
        self.geometry_cache: dict = {}
        self.errors: dict[str, str] = {}
        self.note: str | None = None
        self.rebuild = None
        self.own_meshes = False  # whether the reef has meshes decoded near the camera
        self.rebuilds: list[dict] = []
        self.pending_simulation = False
        self.queued: list[str] | None = None  # species edited while a rebuild ran
        self.detail = "auto"  # state.DETAIL_MODES
        self.last_stats: dict | None = None
        self.last_pick: dict | None = None
        self.last_moving = False
        self.last_camera = None
        self._signature = None  # what the last rendered frame was drawn from
        self.idle = False
        self.clock = 0.0
        self.rate = FrameRate()
        self.quit = False
        self.renderer = None
        from reefcli.preview.motion import PreviewMotion

        self.motion = PreviewMotion()
        self.load()
        self.view_name = args.view or "seabed-1"
        if self.view_name not in self.views:
            raise ReefError(f"--view {self.view_name!r}: no such view in "
                            f"{self.work / 'views.json'} (it has {', '.join(self.views)})")
        self.rig = SwimRig.from_view(self.views[self.view_name], self.bed, self.extent)
        self.overlay = Overlay(self.ctx)
        from reefcli.preview.near import NearEye

        # own meshes near the camera (reefcli/preview/near.py)
        self.near = NearEye(getattr(args, "unique_within_m", None))
        self.watcher = None
        if args.watch:
            from reefcli.preview.live import Watcher

            self.watcher = Watcher(commands.watched_folders(self))

    # -- the reef ------------------------------------------------------------------------------
    def load(self) -> None:
        """Read the workspace and put the reef on the GPU (again, after a rebuild: species
        whose geometry did not change are reused from the cache). A tiled workspace is read
        tile by tile as the camera comes near (reefcli/render/tiled_view.py)."""
        from reefcli.render.scene import load_reef
        from reefcli.render.tiles import TileIndex
        from reefcli.render.views import ensure_tiled_views, ensure_views
        from reefcli.terrain.depth import seabed_depth, seabed_z

        self.tiles = TileIndex.of_workspace(self.work)
        previous = getattr(self, "filter", None)
        if self.tiles is not None:
            self.reef = None
            self.upload()
            self.views = ensure_tiled_views(self.work, self.tiles)
            self.bed, self.extent = self.tiles.seabed_z, self.tiles.extent
            species = list(self.tiles.species)
        else:
            self.reef = reef = load_reef(self.work)
            self.own_meshes = False  # the workspace's reef, as decode left it
            self.upload()
            self.views = ensure_views(self.work, reef)
            bed = seabed_depth(reef.depth)
            size = reef.pixel_size
            self.bed = lambda x, y: float(seabed_z(bed, size, np.array([x]), np.array([y]))[0])
            rows, cols = reef.depth.shape
            self.extent = (0.0, 0.0, cols * size, rows * size)
            species = list(reef.species)
        self.filter = SpeciesFilter(species)
        if previous is not None and previous.current in species:
            self.filter.set(previous.mode, previous.current)

    def upload(self) -> None:
        """A new Renderer for the reef (its passes on the programs as they are now), and
        the picker over its meshes."""
        from reefcli.preview.pick import Picker, TiledPicker
        from reefcli.render.frame import Renderer
        from reefcli.render.geometry_store import GeometryStore

        if self.tiles is not None:
            from reefcli.render.tiled_view import TiledView

            renderer = TiledView(self.ctx, self.tiles, geometry_cache=self.geometry_cache)
        else:
            # A reef with meshes decoded near the camera is not the workspace's: its
            # geometry stays in memory, out of the workspace's cache.
            store = None if self.own_meshes else GeometryStore.of_workspace(self.work)
            renderer = Renderer(self.ctx, self.reef, geometry_cache=self.geometry_cache,
                                geometry_store=store)
        if self.renderer is not None:
            self.renderer.release()
        self.renderer = renderer
        if self.tiles is not None:
            self.picker = TiledPicker(renderer)
        else:
            self.picker = Picker(self.reef, renderer.base_pass.species,
                                 self.work / "environment.exr")

    def _motion(self, camera, moving: bool):
        """The dynamics' latest frame for this camera (None: the reef at rest), handed to
        the renderer: of the reef, or of the tile the camera is over."""
        if not self.toggles.dynamics:
            motion = self.motion.frame(self, None, camera, moving)
            return motion, (lambda: self.renderer.set_motion(None))
        if self.tiles is None:
            motion = self.motion.frame(self, self.reef.baked, camera, moving)
            return motion, (lambda: self.renderer.set_motion(motion))
        tile, r, local = self.renderer.home_tile(camera)
        motion = self.motion.frame(self, r.reef.baked, local, moving)
        return motion, (lambda: self.renderer.set_motion(motion, tile.name))

    # -- the loop ------------------------------------------------------------------------------
    def run(self, player=None) -> dict:
        import moderngl

        from reefcli.render.look import Look
        from reefcli.render.run import visibility_m

        self.far = visibility_m(Look())
        start, last = None, time.perf_counter()
        try:
            while not self.quit and not self.window.should_close:
                if self.idle:
                    self.window.wait(IDLE_WAIT_S)  # until input comes, or a little while
                else:
                    self.window.poll()
                now = time.perf_counter()
                dt, last = min(now - last, 0.25), now
                elapsed = 0.0 if start is None else now - start
                after = commands.play(self, player, elapsed) if player is not None else []
                pressed, look, scroll, clicks = self.window.input.take()
                for name in pressed:
                    commands.press(self, name)
                commands.live(self)
                self.rig.update(dt, self.window.input.held, look, scroll)
                self.own_meshes_near(self.rig.moved)
                if not self.toggles.paused:
                    self.clock += dt
                self.draw_frame(clicks, after)
                if start is None:
                    start = time.perf_counter()  # the script counts from the first frame
        except KeyboardInterrupt:
            pass
        except moderngl.Error as exc:
            self.report.warn(f"the OpenGL context was lost ({exc}); the preview ends")
        finally:
            self.close()
        return hud_numbers(self)

    def draw_frame(self, clicks, after) -> None:
        import moderngl

        window = self.window.size
        moving = self.rig.moved if self.detail == "auto" else self.detail == "interactive"
        size = render_size(window, moving)
        camera = self.rig.camera(*size, self.far)
        t = self.toggles
        mask = self.filter.mask()
        # Nothing that the image depends on changed (the clock paused, the camera still):
        # the last image is shown again and the machine stays idle.
        motion, apply_motion = self._motion(camera, moving)
        signature = (camera, window, self.clock, id(self.renderer), self.filter.describe(),
                     tuple(v for k, v in vars(t).items() if k not in ("hud", "help")),
                     id(motion))
        self.idle = signature == self._signature and not moving
        if not self.idle:
            apply_motion()
            frame = self.renderer.render(
                camera, self.clock, look_for(t, moving), expand=not t.base_only,
                tips=t.tips and not t.base_only, impostors=t.impostors, terrain=t.terrain,
                species=mask, read_image=False, lod_size=window)
            error = self.ctx.error
            if error != "GL_NO_ERROR":
                raise moderngl.Error(f"the driver reported {error} after the frame")
            self.last_stats, self.last_moving, self.last_camera = frame.stats, moving, camera
            self._signature = signature
            self.rate.tick(time.perf_counter(), frame.stats["frame_wall_ms"],
                           "moving" if moving else "full")
        targets = self.renderer.frame_targets(size)
        self.ctx.screen.use()
        self.overlay.frame(targets.image, window)
        for xy in clicks:
            self.pick(xy)
        for action in after:
            commands.after_frame(self, action)
        if self.toggles.hud:
            self.overlay.text("hud", hud_lines(hud_numbers(self)), window, "top-left")
        if self.toggles.help:
            lines = [(line, "text") for line in help_lines(list(self.views))]
            self.overlay.text("help", lines, window, "top-right")
        self.window.swap()
        if self.first_frame_s is None:
            self.first_frame_s = time.perf_counter() - self.started

    # -- what the frame shows ------------------------------------------------------------------
    def pick(self, xy) -> dict:
        """What the last frame shows at window pixel ``xy``: read from the frame's depth
        and, for a reef in one piece, its ID pass (reefcli/render/ids.py)."""
        from reefcli.preview.state import look_for

        size = (self.last_camera.width, self.last_camera.height)
        depth = self.renderer.frame_targets(size).depth.read()
        depth = np.frombuffer(depth, np.float32).reshape(size[1], size[0])[::-1]
        ids = None
        if not self.toggles.base_only:
            from reefcli.render.ids import render_ids

            draw = render_ids
            if self.tiles is not None:
                from reefcli.render.tiled_ids import render_tiled_ids as draw
            ids = draw(self.renderer, self.last_camera,
                       look_for(self.toggles, self.last_moving), self.clock,
                       species=self.filter.mask(), tips=self.toggles.tips,
                       terrain=self.toggles.terrain)
            self.ctx.screen.use()  # the ID pass bound its own target
        extra = {} if ids is None else {"ids": ids}
        self.last_pick = self.picker.pick(self.last_camera, depth, xy, self.window.size,
                                          self.filter.mask(), **extra)
        return self.last_pick

    def screenshot(self, path: Path) -> Path:
        """The window's reef image (without the HUD and help panels) as a PNG: the frame
        drawn again, as into the window, into a window-sized framebuffer of its own (the
        window's own buffer is the platform's to read)."""
        from reefcli.gl.context import release_framebuffers
        from reefcli.render.run import write_png

        w, h = self.window.size
        size = (self.last_camera.width, self.last_camera.height)
        fbo = self.ctx.simple_framebuffer((w, h), components=4)
        fbo.use()
        self.overlay.frame(self.renderer.frame_targets(size).image, (w, h))
        image = np.frombuffer(fbo.read(components=3), np.uint8).reshape(h, w, 3)[::-1]
        release_framebuffers(self.ctx, fbo)
        self.ctx.screen.use()
        write_png(path, np.ascontiguousarray(image))
        return path

    def write_stats(self, path: Path) -> None:
        from reefcli.io.atomic import write_text

        write_text(path, json.dumps(hud_numbers(self), indent=2, default=_plain) + "\n")

    def own_meshes_near(self, moving: bool) -> None:
        """Start a decode of the meshes near the camera when it rests (reefcli/preview/
        near.py), and swap the reef for the one with them once it is ready."""
        if self.tiles is not None:  # the tile the camera is over, in its frame
            tile, r, local = self.renderer.home_tile(self.rig.camera(16, 9, self.far))
            patched = self.near.take(r.reef, self.renderer.tile_cache(tile.name))
            if patched is not None:
                self.renderer.swap_reef(tile.name, patched)
                r = self.renderer.renderer(tile)
            self.near.update(r.reef, local.position, moving)
            return
        patched = self.near.take(self.reef, self.geometry_cache)
        if patched is not None:
            self.reef, self.own_meshes = patched, True
            self.upload()
        self.near.update(self.reef, self.rig.position, moving)

    def close(self) -> None:
        self.near.close()
        self.motion.close()
        if self.watcher is not None:
            self.watcher.close()
        if self.rebuild is not None:
            self.rebuild.stop()
            self.rebuild = None


def _plain(value):
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Path):
        return str(value)
    raise TypeError(f"not JSON: {type(value).__name__}")
