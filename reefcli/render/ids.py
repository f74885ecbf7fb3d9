"""The species-ID pass: which species and which individual every pixel of a frame shows
(`reefcli render ... --ids FILE.exr`, a cryptomatte-like matte for compositing, and the
measure of what a view shows).

    ids = render_ids(renderer, camera, look)    # IdImage: species, individual, legend
    write_ids(path, ids, reef)                  # FILE.exr + FILE.json

The frame's scene drawn again with the ID variants of its programs (``ID_PASS`` in
shaders/base.glsl, tips.glsl and terrain.glsl) into a float target cleared to open water:
every surface writes its species' index in the legend and its individual's population index,
the seabed writes -1, -1. The geometry is the colour frame's (the same tessellation,
displacement, detail culling and tips), except that no batch becomes an impostor: every
pixel names its individual, out to the far plane. Indices travel as float32, exact below
2^24 individuals, which is checked.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from reefcli.errors import ReefError
from reefcli.render.camera import Camera
from reefcli.render.look import Look

SEABED = -1
OPEN_WATER = -2
NOBODY = -1
EXACT = 2**24  # float32 holds every integer below this


@dataclass
class IdImage:
    species: np.ndarray  # (H, W) int32: index into ``legend``; -1 seabed, -2 open water
    individual: np.ndarray  # (H, W) int64: row of population.npz; -1 none
    legend: list[str]  # species ids (the population's order)

    def covered(self) -> np.ndarray:
        """Pixels that show sealife."""
        return self.species >= 0


def _tip_species(renderer) -> np.ndarray:
    legend = renderer.reef.species_ids
    names = [str(n).split(":", 1)[0] for n in renderer.reef.atlas["tip_types"]]
    return np.array([legend.index(n) if n in legend else SEABED for n in names], np.float32)


def render_ids(renderer, camera: Camera, look: Look | None = None, t: float = 0.0,
               species: np.ndarray | None = None, tips: bool = True,
               terrain: bool = True) -> IdImage:
    """The IDs of ``renderer``'s frame from ``camera`` (a reefcli.render.frame.Renderer):
    ``species`` (bool per ``reef.species``) shows only those species, as in render()."""
    reef = renderer.reef
    if len(reef.pop.x) >= EXACT:
        raise ReefError(f"--ids: the ID pass holds population indices below {EXACT:,}; this "
                        f"reef has {len(reef.pop.x):,} individuals (render a part of it: "
                        f"--region, or a tile of a tiled build)")
    look = look or Look()
    ctx = renderer.ctx
    size = (camera.width, camera.height)
    target, depth = ctx.texture(size, 4, dtype="f4"), ctx.depth_texture(size)
    fbo = ctx.framebuffer([target], depth)
    try:
        fbo.use()
        ctx.viewport = (0, 0, *size)
        fbo.clear(float(OPEN_WATER), float(NOBODY), 0.0, 0.0, depth=1.0)
        renderer.block.bind(camera, t, look)
        ctx.wireframe = False
        ctx.enable_only(ctx.DEPTH_TEST | ctx.CULL_FACE)
        visible = renderer.visible_batches(camera)
        if species is not None:
            species = np.asarray(species, bool)
            visible &= species[renderer.batch_species]
        renderer.base_pass.draw(np.flatnonzero(visible), True, camera, look, None, ids=True)
        if tips and renderer.tips is not None:
            types = renderer.tip_species_mask(species) if species is not None else None
            renderer.tips.cull(camera, ranges=renderer.tip_ranges(camera, species))
            renderer.tips.draw_ids(camera, t, look, _tip_species(renderer),
                                   reef.instances["individual"], types)
        if terrain and renderer.terrain is not None:
            renderer.block.bind(camera, t, look)
            ctx.enable_only(ctx.DEPTH_TEST | ctx.CULL_FACE)
            renderer.terrain.draw(False, look.quality / Look().quality, ids=True)
        data = np.frombuffer(target.read(), np.float32).reshape(size[1], size[0], 4)[::-1]
    finally:
        from reefcli.gl.context import release_framebuffers, scratch_framebuffer

        scratch_framebuffer(ctx).use()
        release_framebuffers(ctx, fbo, target, depth)
    return IdImage(np.rint(data[..., 0]).astype(np.int32),
                   np.rint(data[..., 1]).astype(np.int64), list(reef.species_ids))


def ids_figures(ids: IdImage) -> dict:
    """What a view shows: the share of the seabed's pixels (those not open water) covered
    by sealife, the species seen, the largest species' share of the covered pixels, and the
    individuals seen."""
    life = ids.covered()
    ground = int((ids.species != OPEN_WATER).sum())
    counts = np.bincount(ids.species[life], minlength=len(ids.legend))
    seen = {ids.legend[k]: int(c) for k, c in enumerate(counts.tolist()) if c}
    return {"cover": float(life.sum() / ground) if ground else 0.0,
            "species_seen": len(seen), "pixels_by_species": seen,
            "largest_share": float(counts.max() / life.sum()) if life.any() else 0.0,
            "individuals_seen": len(np.unique(ids.individual[ids.individual >= 0]))}


def legend(ids: IdImage, reef) -> dict:
    """FILE.json: what the channels' values mean, and the population ids of the individuals
    the frame shows (ids are 63-bit: no float channel holds them)."""
    shown = np.unique(ids.individual[ids.individual >= 0])
    return {"species": {str(k): sid for k, sid in enumerate(ids.legend)},
            "special": {str(SEABED): "seabed", str(OPEN_WATER): "open water"},
            "individual": "row of the workspace's population.npz; -1: none",
            "ids": {str(int(i)): int(reef.pop.id[i]) for i in shown.tolist()},
            "size": [int(ids.species.shape[1]), int(ids.species.shape[0])]}


def write_ids(path: Path, ids: IdImage, reef) -> Path:
    """The EXR (channels ``species`` and ``individual``, float32, exact integers) and the
    legend beside it, both written atomically."""
    from reefcli.io.atomic import write_text
    from reefcli.io.exr import write_exr

    path = Path(path)
    write_exr(path, {"species": ids.species.astype(np.float32),
                     "individual": ids.individual.astype(np.float32)},
              {"reef:idPass": "species: legend index (-1 seabed, -2 open water); "
                              "individual: population row (-1 none)"})
    side = path.with_suffix(".json")
    write_text(side, json.dumps(legend(ids, reef), indent=1) + "\n")
    return side
