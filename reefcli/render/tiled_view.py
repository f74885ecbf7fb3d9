"""A tiled workspace drawn as one reef: each frame draws the tiles near the camera
(TileIndex.near), each by a Renderer of its own in the tile's own frame, into one scene target,
then the post passes once over the whole image.

    view = TiledView(ctx, TileIndex.of_workspace(work))
    frame = view.render(camera, t, look)     # loads the tiles in sight, keeps a few more

A tile is read from its workspace and put on the GPU the first time a frame needs it; at most
``keep`` tiles stay loaded (the least recently drawn go first), so memory is bounded by the
tile size, not by the reef. Each tile's camera is the frame's camera moved into the tile's
frame, and its Look carries the tile's corner as ``origin``, so the seabed's grain and the
caustics run on across the borders; the seabed of each tile reaches one cell into its
neighbours (TileIndex.seabed_crop), so it has no crack there.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import replace

import numpy as np

from reefcli.render.camera import Camera
from reefcli.render.frame_steps import Frame, begin_scene, finish_frame, merged_stats, post_frame
from reefcli.render.look import Look
from reefcli.render.pass_frame import FrameBlock, FrameClock, FrameTargets, PassFrame, TargetCache
from reefcli.render.post_passes import GodRaysPass, SnowPass, ToneMapPass, WaterPass
from reefcli.render.tiles import TileIndex, TileInfo

KEEP_TILES = 9  # a camera near a tile's corner sees four; the ring around them stays loaded


def tile_camera(camera: Camera, tile: TileInfo) -> Camera:
    x, y, z = camera.position
    return replace(camera, position=(x - tile.box[0], y - tile.box[1], z))


class TiledView:
    def __init__(self, ctx, index: TileIndex, *, keep: int = KEEP_TILES,
                 geometry_cache: dict | None = None, **renderer_options):
        self.ctx = ctx
        self.index = index
        self.keep = max(int(keep), 1)
        self.geometry_cache = geometry_cache
        self.options = renderer_options
        self.loaded: OrderedDict[str, object] = OrderedDict()  # name -> Renderer
        self.loads = 0  # tiles read from disk and uploaded so far
        self.block = FrameBlock(ctx)
        self.posts = (WaterPass(ctx), SnowPass(ctx, renderer_options.get("snow_flakes", 6000)),
                      GodRaysPass(ctx), ToneMapPass(ctx))
        self.targets = TargetCache(ctx)
        self.home: str | None = None  # the tile that has the dynamics (set_motion)

    # -- tiles ----------------------------------------------------------------------------------
    def renderer(self, tile: TileInfo):
        """The tile's Renderer, loaded now if it is not (and the least recently used one
        released when more than ``keep`` would stay)."""
        if tile.name in self.loaded:
            self.loaded.move_to_end(tile.name)
            return self.loaded[tile.name]
        from reefcli.errors import ReefError
        from reefcli.render.geometry_store import GeometryStore
        from reefcli.render.scene import load_reef

        if not (tile.folder / "bake" / "batches.npz").is_file():
            raise ReefError(f"{tile.folder}: tile {tile.name} is not baked; run `reefcli "
                            f"build` again to finish the tiled workspace")
        renderer = self._renderer(tile, load_reef(tile.folder),
                                  GeometryStore.of_workspace(tile.folder))
        self.loaded[tile.name] = renderer
        self.loads += 1
        while len(self.loaded) > self.keep:
            name, old = self.loaded.popitem(last=False)
            if name == self.home:
                self.home = None
            old.release()
        return renderer

    def swap_reef(self, name: str, reef) -> None:
        """Draw the loaded tile ``name`` from ``reef`` instead (the preview's own meshes near
        the camera: reefcli/preview/near.py); its geometry stays out of the tile's cache on
        disk. A tile no longer loaded is left alone."""
        if name not in self.loaded:
            return
        old = self.loaded[name]
        self.loaded[name] = self._renderer(self.index.named(name), reef, None)
        if self.home == name:
            self.home = None  # its motion was the old reef's
        old.release()

    def _renderer(self, tile: TileInfo, reef, store):
        from reefcli.render.frame import Renderer
        from reefcli.render.terrain import Terrain

        depth, corner, rows, cols = self.index.seabed_crop(tile)
        shear = None
        if reef.shear is not None:  # the tile's own cells, its edge repeated in the margin
            (c0, r0), (h, w) = corner, depth.shape
            s = reef.shear
            shear = np.pad(s, ((r0, h - r0 - s.shape[0]), (c0, w - c0 - s.shape[1])), "edge")
        seabed = Terrain(self.ctx, depth, reef.pixel_size, corner_cells=corner,
                         patch_rows=rows, patch_cols=cols, shear=shear,
                         wave_dir=reef.wave_dir)
        return Renderer(self.ctx, reef, geometry_cache=self.tile_cache(tile.name),
                        geometry_store=store,
                        seabed=seabed, **self.options)

    def tile_cache(self, name: str) -> dict | None:
        """The in-memory geometry cache of tile ``name`` (None without one)."""
        if self.geometry_cache is None:
            return None
        return self.geometry_cache.setdefault(name, {})

    def home_tile(self, camera: Camera) -> tuple[TileInfo, object, Camera]:
        """The tile under the camera, its renderer and the camera in its frame: what the
        dynamics of a tiled reef move (the tile the eye is over)."""
        tile = self.index.at(camera.position[0], camera.position[1])
        return tile, self.renderer(tile), tile_camera(camera, tile)

    def set_motion(self, frame, tile: str | None = None) -> None:
        """The dynamics of the home tile (``tile``; None: the reef at rest everywhere)."""
        for name, r in self.loaded.items():
            if name != tile and r.motion is not None:
                r.set_motion(None)
        self.home = tile
        if tile is not None and tile in self.loaded:
            self.loaded[tile].set_motion(frame)

    # -- the frame ------------------------------------------------------------------------------
    def render(self, camera: Camera, t: float = 0.0, look: Look | None = None,
               expand: bool = True, keep_hdr: bool = False, tips: bool | None = None,
               profile: bool = False, read_image: bool = True, impostors: bool = True,
               terrain: bool = True, species: np.ndarray | None = None,
               lod_size: tuple[int, int] | None = None) -> Frame:
        """As Renderer.render, over the tiles near the camera; ``species`` is a bool per
        ``index.species``. Stats gain ``tiles``: those drawn, loaded, read from disk so far,
        and the reef's count."""
        from reefcli.render.frame import frame_look

        look = frame_look(look, expand)
        targets = self.targets.get((camera.width, camera.height))
        near = self.index.near(camera)
        drawn = []
        for tile in near:
            r = self.renderer(tile)
            cam = tile_camera(camera, tile)
            tile_look = replace(look, origin=tile.corner)
            mask = None if species is None else self.species_mask(r, species)
            plan = r.plan(cam, tile_look, expand, tips=tips, impostors=impostors,
                          terrain=terrain, species=mask, lod_size=lod_size)
            drawn.append((tile, r, cam, tile_look, plan))
        clock = FrameClock(self.ctx)
        frame = PassFrame(self.ctx, camera, t, look, targets, self.block,
                          {} if profile else None)
        tile_frames = [PassFrame(self.ctx, cam, t, tile_look, targets, r.block, frame.times)
                       for _tile, r, cam, tile_look, _plan in drawn]
        for (_tile, r, *_rest), part in zip(drawn, tile_frames, strict=True):
            r.draw_shadows(part)  # each tile's casters, in its own frame
        begin_scene(frame)
        parts = []
        for (_tile, r, _cam, _look, plan), part in zip(drawn, tile_frames, strict=True):
            parts.append(r.draw_scene(part, plan))
        post_frame(frame, self.posts)
        stats = merged_stats(parts)
        stats["expand"] = bool(expand)
        stats["tiles"] = {"drawn": [d[0].name for d in drawn], "loaded": list(self.loaded),
                          "read": self.loads, "total": len(self.index)}
        bake_ms = sum(d[4].bake_ms for d in drawn)
        return finish_frame(frame, clock, stats, bake_ms, read_image, keep_hdr)

    def species_mask(self, renderer, species: np.ndarray) -> np.ndarray:
        """A bool per the reef's species (``index.species``) as one per a tile's."""
        shown = {sid for sid, on in zip(self.index.species, species, strict=True) if on}
        return np.array([sid in shown for sid in renderer.reef.species], bool)

    def frame_targets(self, size: tuple[int, int]) -> FrameTargets:
        return self.targets.get(size)

    def gpu_bytes(self) -> dict:
        """The loaded tiles' GPU data, summed."""
        out: dict[str, int] = {}
        for r in self.loaded.values():
            for k, v in r.gpu_bytes().items():
                out[k] = out.get(k, 0) + int(v)
        return out

    def release(self) -> None:
        from reefcli.gl.context import scratch_framebuffer

        scratch_framebuffer(self.ctx).use()
        for r in self.loaded.values():
            r.release()
        self.loaded.clear()
        self.targets.release()
        for obj in (*self.posts, self.block):
            obj.release()
